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

  // Own LCM instance; "" means LCM's default (LCM_DEFAULT_URL, else UDP
  // multicast). Throws std::runtime_error if LCM cannot be initialised.
  LcmTransport(const std::string& url, Channels channels);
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

  std::unique_ptr<lcm::LCM> owned_;
  lcm::LCM* lcm_ = nullptr;
  Channels channels_;
  Handler handler_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::thread receiver_;
  std::atomic<bool> running_{false};
  std::mutex publish_mutex_;
};

}  // namespace cplslam::daemon
