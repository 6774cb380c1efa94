// libFuzzer target: any bytes as an incoming LCM message. The first byte
// picks the channel's type (pose, landmark, batch); one validator lives
// across inputs, as in the daemon, so the duplicate filter is exercised too.
// decode_and_validate must never throw or crash; every rejection must carry
// a reason and a message, and every accepted measurement a journal payload
// that decodes again as one accepted measurement.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "daemon/message_validator.h"

namespace {

cplslam::daemon::MessageValidator& validator() {
  static cplslam::daemon::MessageValidator v;
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cplslam::daemon;
  if (size == 0) return 0;
  const MessageKind kinds[] = {MessageKind::kPose, MessageKind::kLandmark, MessageKind::kBatch};
  const MessageKind kind = kinds[data[0] % 3];
  if (validator().num_remembered() > 100000) validator() = MessageValidator();
  const ValidationResult r =
      validator().decode_and_validate(kind, data + 1, size - 1, Clock::now());
  for (const Rejection& rej : r.rejected) {
    if (rej.message.empty()) std::abort();
    if (static_cast<std::size_t>(rej.reason) >= kNumRejectReasons) std::abort();
  }
  for (const MeasurementRecord& rec : r.accepted) {
    MessageKind wire_kind = MessageKind::kBatch;
    if (!measurement_kind(rec.wire.data(), rec.wire.size(), &wire_kind)) std::abort();
    MessageValidator fresh;
    const ValidationResult again =
        fresh.decode_and_validate(wire_kind, rec.wire.data(), rec.wire.size(), Clock::now());
    if (again.accepted.size() != 1 || !again.rejected.empty()) std::abort();
  }
  return 0;
}
