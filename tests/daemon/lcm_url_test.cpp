// cplslamd's LCM URL: its own default (4 MiB receive buffer), LCM_DEFAULT_URL
// honoured, and the warning condition for a udpm URL without a buffer size.
#include <gtest/gtest.h>

#include "daemon/lcm_transport.h"

namespace cplslam::daemon {
namespace {

TEST(LcmUrl, ExplicitUrlWins) {
  EXPECT_EQ(LcmTransport::effective_url("memq://", "udpm://239.255.76.67:7667?ttl=1"), "memq://");
}

TEST(LcmUrl, EnvironmentThenOwnDefault) {
  EXPECT_EQ(LcmTransport::effective_url("", "file:///tmp/x.lcmlog?mode=w"),
            "file:///tmp/x.lcmlog?mode=w");
  EXPECT_EQ(LcmTransport::effective_url("", nullptr), LcmTransport::kDefaultUrl);
  EXPECT_EQ(LcmTransport::effective_url("", ""), LcmTransport::kDefaultUrl);
}

TEST(LcmUrl, DefaultIsHostLocalWithLargeReceiveBuffer) {
  const std::string url = LcmTransport::kDefaultUrl;
  EXPECT_NE(url.find("ttl=0"), std::string::npos);
  EXPECT_NE(url.find("recv_buf_size=4194304"), std::string::npos);
  EXPECT_FALSE(LcmTransport::udpm_without_receive_buffer(url));
}

TEST(LcmUrl, WarnsOnlyForUdpmWithoutBufferSize) {
  EXPECT_TRUE(LcmTransport::udpm_without_receive_buffer("udpm://239.255.76.67:7667?ttl=0"));
  EXPECT_TRUE(LcmTransport::udpm_without_receive_buffer("udpm://239.255.76.67:7667"));
  EXPECT_FALSE(LcmTransport::udpm_without_receive_buffer("memq://"));
  EXPECT_FALSE(LcmTransport::udpm_without_receive_buffer("file:///tmp/a.lcmlog"));
  EXPECT_FALSE(
      LcmTransport::udpm_without_receive_buffer("udpm://239.255.76.67:7667?recv_buf_size=1000000"));
}

TEST(LcmUrl, ReceiveQueueFarAboveLcmsDefault) {
  EXPECT_GE(LcmTransport::kReceiveQueueCapacity, 10000);
}

}  // namespace
}  // namespace cplslam::daemon
