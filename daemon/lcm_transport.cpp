#include "daemon/lcm_transport.h"

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/gap_report_t.hpp>
#include <cplslam/status_t.hpp>

namespace cplslam::daemon {

std::string LcmTransport::effective_url(const std::string& url, const char* lcm_default_url) {
  if (!url.empty()) return url;
  if (lcm_default_url != nullptr && *lcm_default_url != '\0') return lcm_default_url;
  return kDefaultUrl;
}

bool LcmTransport::udpm_without_receive_buffer(const std::string& url) {
  return url.rfind("udpm://", 0) == 0 && url.find("recv_buf_size=") == std::string::npos;
}

LcmTransport::LcmTransport(const std::string& url, Channels channels)
    : url_(effective_url(url, std::getenv("LCM_DEFAULT_URL"))), channels_(std::move(channels)) {
  owned_ = std::make_unique<lcm::LCM>(url_);
  lcm_ = owned_.get();
  if (!lcm_->good()) throw std::runtime_error("cannot initialise LCM with URL '" + url_ + "'");
  out_ = lcm_;
  if (url_.rfind("udpm://", 0) == 0) {
    sender_ = std::make_unique<lcm::LCM>(url_);
    if (!sender_->good()) throw std::runtime_error("cannot initialise LCM (sender) with URL '" + url_ + "'");
    out_ = sender_.get();
  }
  if (udpm_without_receive_buffer(url_)) {
    std::cerr << "cplslamd: warning: LCM URL '" << url_
              << "' sets no recv_buf_size: the kernel's default socket buffer (~208 kB) "
                 "drops bursts of measurements (resent only from gap reports); add e.g. "
                 "&recv_buf_size=4194304 (capped by net.core.rmem_max)\n";
  }
}

LcmTransport::LcmTransport(lcm::LCM& shared, Channels channels)
    : lcm_(&shared), out_(&shared), channels_(std::move(channels)) {
  if (!lcm_->good()) throw std::runtime_error("the shared LCM instance is not usable");
}

LcmTransport::~LcmTransport() { stop(); }

namespace {

// LCM treats a subscription's channel as a regular expression; ours are plain names.
std::string regex_escape(const std::string& name) {
  static const std::string special = R"(\^$.|?*+()[]{})";
  std::string out;
  for (const char c : name) {
    if (special.find(c) != std::string::npos) out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

void LcmTransport::on_pose(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  handler_(MessageKind::kPose, rbuf->data, rbuf->data_size, channel);
}
void LcmTransport::on_landmark(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  handler_(MessageKind::kLandmark, rbuf->data, rbuf->data_size, channel);
}
void LcmTransport::on_batch(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  handler_(MessageKind::kBatch, rbuf->data, rbuf->data_size, channel);
}

void LcmTransport::start(Handler handler) {
  if (running_) return;
  handler_ = std::move(handler);
  // Raw subscriptions: the bytes reach the validator, so undecodable ones are counted.
  using Method = void (LcmTransport::*)(const lcm::ReceiveBuffer*, const std::string&);
  const std::pair<const std::string*, Method> inputs[] = {
      {&channels_.pose, &LcmTransport::on_pose},
      {&channels_.landmark, &LcmTransport::on_landmark},
      {&channels_.batch, &LcmTransport::on_batch}};
  for (const auto& [channel, method] : inputs) {
    lcm::Subscription* sub = lcm_->subscribe(regex_escape(*channel), method, this);
    if (sub == nullptr) throw std::runtime_error("cannot subscribe to LCM channel " + *channel);
    // LCM's UDP provider reads every datagram on its own thread and queues it
    // for handle(), but by default drops it when 30 messages of the
    // subscription are already waiting: a burst of a few ms while this
    // thread is not scheduled lost most of a fast stream. Our handler only
    // decodes, validates and enqueues (microseconds), so the queue drains
    // as fast as it fills; the bound only stops a pathological flood.
    if (sub->setQueueCapacity(kReceiveQueueCapacity) != 0) {
      throw std::runtime_error("cannot set the LCM receive queue capacity of " + *channel);
    }
    subscriptions_.push_back(sub);
  }
  // LCM's UDP provider opens its receive socket lazily, on the first
  // getFileno()/handle(). Open it now, so that once start() returns (and the
  // first heartbeat goes out) nothing sent to us is lost for want of a socket.
  if (lcm_->getFileno() < 0) throw std::runtime_error("cannot open the LCM receive socket");
  running_ = true;
  receiver_ = std::thread(&LcmTransport::receive_loop, this);
}

void LcmTransport::receive_loop() {
  long errors = 0;
  while (running_) {
    // A short timeout, so stop() is noticed promptly.
    if (lcm_->handleTimeout(50) < 0) {
      if (errors++ == 0) std::cerr << "cplslamd: LCM receive error; retrying\n";
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  if (errors > 1) std::cerr << "cplslamd: " << errors << " LCM receive errors in total\n";
}

void LcmTransport::stop() {
  running_ = false;
  if (receiver_.joinable()) receiver_.join();
  for (lcm::Subscription* sub : subscriptions_) lcm_->unsubscribe(sub);
  subscriptions_.clear();
}

void LcmTransport::publish(const certified_map_t& map) {
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (out_->publish(channels_.map, &map) != 0) {
    std::cerr << "cplslamd: failed to publish certified_map_t on " << channels_.map << '\n';
  }
}

void LcmTransport::publish(const status_t& status) {
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (out_->publish(channels_.status, &status) != 0) {
    std::cerr << "cplslamd: failed to publish status_t on " << channels_.status << '\n';
  }
}

void LcmTransport::publish(const gap_report_t& gaps) {
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (out_->publish(channels_.gaps, &gaps) != 0) {
    std::cerr << "cplslamd: failed to publish gap_report_t on " << channels_.gaps << '\n';
  }
}

}  // namespace cplslam::daemon
