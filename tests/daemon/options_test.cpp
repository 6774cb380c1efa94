#include "daemon/options.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace cplslam::daemon {
namespace {

TEST(CommandLine, DefaultsAreDocumented) {
  const CommandLine cl = parse_command_line({});
  EXPECT_FALSE(cl.help);
  EXPECT_EQ(cl.options.lcm_url, "");
  EXPECT_EQ(cl.options.channels.pose, "CPLSLAM_POSE");
  EXPECT_EQ(cl.options.channels.landmark, "CPLSLAM_LANDMARK");
  EXPECT_EQ(cl.options.channels.batch, "CPLSLAM_BATCH");
  EXPECT_EQ(cl.options.channels.map, "CPLSLAM_MAP");
  EXPECT_EQ(cl.options.channels.status, "CPLSLAM_STATUS");
  EXPECT_EQ(cl.options.log_path, "");
  EXPECT_DOUBLE_EQ(cl.options.status_period, 1.0);
  EXPECT_DOUBLE_EQ(cl.options.refine_idle_s, 0.2);
  EXPECT_DOUBLE_EQ(cl.options.spin_after_update_s, 3e-3);
  EXPECT_DOUBLE_EQ(cl.options.solver.reorder_fill_growth, 0.1);
  EXPECT_DOUBLE_EQ(cl.options.solver.dissection_flops_per_node, 1000);
  EXPECT_FALSE(cl.options.prepare_in_background);
  EXPECT_TRUE(cl.options.check_exactness);
  EXPECT_EQ(cl.options.solver_threads, 0);
  const std::string help = usage();
  for (const char* s : {"CPLSLAM_POSE", "CPLSLAM_LANDMARK", "CPLSLAM_BATCH", "CPLSLAM_MAP",
                        "CPLSLAM_STATUS", "LCM_DEFAULT_URL", "--lcm-url", "--log",
                        "--status-period", "--refine-idle-ms", "--spin-us", "(default 3000)", "--prepare",
                        "--reorder-fill-growth", "(default 0.1)", "--dissection-flops-per-node", "(default 1000)",
                        "--threads", "CPLSLAM_THREADS", "--exactness-check on|off", "SIGTERM"}) {
    EXPECT_NE(help.find(s), std::string::npos) << s;
  }
}

TEST(CommandLine, ParsesEveryFlag) {
  const CommandLine cl = parse_command_line(
      {"--lcm-url", "memq://", "--pose-channel", "P", "--landmark-channel=L", "--batch-channel",
       "B", "--map-channel", "M", "--status-channel", "S", "--log", "/tmp/x.jsonl",
       "--status-period", "0.25", "--refine-idle-ms", "50", "--spin-us", "250", "--prepare", "background", "--reorder-fill-growth", "0.3",
       "--dissection-flops-per-node", "0", "--threads", "1", "--r0", "3", "--max-rank=5", "--exactness-check", "off"});
  EXPECT_EQ(cl.options.lcm_url, "memq://");
  EXPECT_EQ(cl.options.channels.pose, "P");
  EXPECT_EQ(cl.options.channels.landmark, "L");
  EXPECT_EQ(cl.options.channels.batch, "B");
  EXPECT_EQ(cl.options.channels.map, "M");
  EXPECT_EQ(cl.options.channels.status, "S");
  EXPECT_EQ(cl.options.log_path, "/tmp/x.jsonl");
  EXPECT_DOUBLE_EQ(cl.options.status_period, 0.25);
  EXPECT_DOUBLE_EQ(cl.options.refine_idle_s, 0.05);
  EXPECT_DOUBLE_EQ(parse_command_line({"--refine-idle-ms", "-1"}).options.refine_idle_s, -1);
  EXPECT_DOUBLE_EQ(cl.options.spin_after_update_s, 250e-6);
  EXPECT_DOUBLE_EQ(parse_command_line({"--spin-us", "0"}).options.spin_after_update_s, 0);
  EXPECT_TRUE(cl.options.prepare_in_background);
  EXPECT_FALSE(parse_command_line({"--prepare=idle"}).options.prepare_in_background);
  EXPECT_FALSE(cl.options.check_exactness);
  EXPECT_TRUE(parse_command_line({"--exactness-check=on"}).options.check_exactness);
  EXPECT_DOUBLE_EQ(cl.options.solver.reorder_fill_growth, 0.3);
  EXPECT_DOUBLE_EQ(cl.options.solver.dissection_flops_per_node, 0);
  EXPECT_EQ(cl.options.solver_threads, 1);
  EXPECT_EQ(cl.options.solver.r0, 3);
  EXPECT_EQ(cl.options.solver.max_rank, 5);
  EXPECT_TRUE(parse_command_line({"--help"}).help);
  EXPECT_TRUE(parse_command_line({"-h"}).help);
}

TEST(CommandLine, BadInputIsAClearError) {
  auto message = [](std::vector<std::string> args) {
    try {
      parse_command_line(args);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({"--bogus"}), "unknown option '--bogus' (see --help)");
  EXPECT_EQ(message({"--log"}), "--log: missing value");
  EXPECT_EQ(message({"--status-period", "fast"}), "--status-period: expected a number, got 'fast'");
  EXPECT_EQ(message({"--status-period", "-1"}), "--status-period: must be >= 0");
  EXPECT_EQ(message({"--refine-idle-ms", "-5"}), "--refine-idle-ms: must be >= 0, or -1 for never");
  EXPECT_EQ(message({"--spin-us", "-1"}), "--spin-us: must be in [0, 1000000]");
  EXPECT_EQ(message({"--prepare", "later"}), "--prepare: must be 'idle' or 'background', not 'later'");
  EXPECT_EQ(message({"--exactness-check", "yes"}), "--exactness-check: must be 'on' or 'off', not 'yes'");
  EXPECT_EQ(message({"--reorder-fill-growth", "0"}), "--reorder-fill-growth: must be in (0, 1000]");
  EXPECT_EQ(message({"--dissection-flops-per-node", "-1"}), "--dissection-flops-per-node: must be >= 0");
  EXPECT_EQ(message({"--dissection-flops-per-node", "inf"}),
            "--dissection-flops-per-node: expected a number, got 'inf'");
  EXPECT_EQ(message({"--r0", "2x"}), "--r0: expected an integer, got '2x'");
  EXPECT_EQ(message({"--threads", "4"}), "--threads: must be 1 or 2");
  EXPECT_EQ(message({"--map-channel="}), "--map-channel: channel name must not be empty");
  EXPECT_EQ(message({"--r0", "4", "--max-rank", "3"}), "--max-rank (3) must be >= --r0 (4)");
}

}  // namespace
}  // namespace cplslam::daemon
