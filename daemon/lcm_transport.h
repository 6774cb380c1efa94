// All of cplslamd's LCM wiring: the LCM instance (own or shared), the
// subscriptions, the receive thread and publishing. Incoming messages are
// handed over as raw bytes (decoding is the validator's job).
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/channels.h"
#include "daemon/message_validator.h"

namespace lcm {
class LCM;
class Subscription;
struct ReceiveBuffer;
}  // namespace lcm

namespace cplslam {
class certified_map_t;
class status_t;
class gap_report_t;
}  // namespace cplslam

namespace cplslam::daemon {

class LcmTransport {
 public:
  // Called on the receive thread for every message on an input channel.
  using Handler = std::function<void(MessageKind kind, const void* data, std::size_t size,
                                     const std::string& channel)>;

  // Own LCM instance from effective_url(url, $LCM_DEFAULT_URL); warns on
  // stderr about a udpm URL without recv_buf_size. Throws std::runtime_error
  // if LCM cannot be initialised.
  LcmTransport(const std::string& url, Channels channels);

  // UDP multicast on this host only, with a 4 MiB socket receive buffer (the
  // kernel caps it at net.core.rmem_max): the ~208 kB default overflows
  // within a few thousand back-to-back measurements.
  static constexpr const char* kDefaultUrl =
      "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  // Messages per input subscription that LCM queues between its receive
  // thread and ours before it drops (LCM's default is 30).
  static constexpr int kReceiveQueueCapacity = 100000;
  // `url` if not empty, else `lcm_default_url` (the environment's
  // LCM_DEFAULT_URL) if set and not empty, else kDefaultUrl.
  static std::string effective_url(const std::string& url, const char* lcm_default_url);
  static bool udpm_without_receive_buffer(const std::string& url);
  // The URL in use ("" for a shared instance).
  const std::string& url() const { return url_; }
  // Shared instance (e.g. memq:// in tests, whose messages stay inside one
  // instance). The caller keeps it alive; the receive thread calls its
  // handle(), so other subscribers of it are called on that thread too.
  LcmTransport(lcm::LCM& shared, Channels channels);
  ~LcmTransport();
  LcmTransport(const LcmTransport&) = delete;
  LcmTransport& operator=(const LcmTransport&) = delete;

  // Subscribes the input channels and starts the receive thread.
  void start(Handler handler);
  // Stops the receive thread and unsubscribes. Idempotent.
  void stop();

  // Thread-safe.
  void publish(const certified_map_t& map);
  void publish(const status_t& status);
  void publish(const gap_report_t& gaps);

  const Channels& channels() const { return channels_; }

 private:
  void receive_loop();
  void on_pose(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_landmark(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_batch(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  std::string url_;
  std::unique_ptr<lcm::LCM> owned_;
  lcm::LCM* lcm_ = nullptr;
  // Maps, status and gap reports go out through a second, send-only udpm
  // instance: it never opens a receive socket, so the daemon does not read
  // back its own maps (a 30 kB datagram per update for 1000 poses, and a
  // wake-up of LCM's receive thread just when the front-end needs the CPU).
  // For other providers (memq://, file://) the one instance does both.
  std::unique_ptr<lcm::LCM> sender_;
  lcm::LCM* out_ = nullptr;
  Channels channels_;
  Handler handler_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::thread receiver_;
  std::atomic<bool> running_{false};
  std::mutex publish_mutex_;
};

}  // namespace cplslam::daemon
