// One helper thread for the whole process, on which a factorization runs
// half of its rows (SubtreePartition) while the calling thread runs the
// other half. It watches for work for 200 us after a job, then sleeps
// (throughout a solve it keeps watching: HelperWatch). If it
// is busy (a factorization on another thread has it), or disabled, the
// caller runs both halves itself; and if it has not begun its half by the
// time the caller is done with its own (no core was free for it), the caller
// takes that half back too.
#pragma once

#include <cstddef>
#include <functional>

namespace cplslam {

// Runs `other` on the helper thread and `own` on the calling thread at the
// same time and returns once both are done (or runs `own`, then `other`, on
// the calling thread: see above). Each runs exactly once. An exception thrown by either is rethrown
// here once both are done (the first one's, if both throw).
void run_beside(const std::function<void()>& other, const std::function<void()>& own);

// While one exists (on any thread), the helper keeps watching for the next
// job instead of sleeping kWatch (200 us) after its last: a solve's
// factorizations and substitutions come up to ~2 ms apart, and a helper
// woken for one begins it late (M3500 streamed by time_incremental: a
// quarter of the halves 24 us to 0.3 ms late; with a watch, p90 2 us). A helper that is asleep, or was never started,
// stays so until run_beside has a job for it: a solve too small to split
// costs nothing. Nests; cheap to create.
class HelperWatch {
 public:
  HelperWatch();
  ~HelperWatch();
  HelperWatch(const HelperWatch&) = delete;
  HelperWatch& operator=(const HelperWatch&) = delete;
};

// How many times the helper has gone to sleep since the process started,
// and how many HelperWatch objects were created (a solve creates one).
std::size_t helper_sleeps();
std::size_t helper_watches_begun();

// Whether run_beside uses the helper thread: unless the environment says
// CPLSLAM_THREADS=1 (read once) or set_second_thread(false) was called.
bool second_thread_enabled();
void set_second_thread(bool enabled);

}  // namespace cplslam
