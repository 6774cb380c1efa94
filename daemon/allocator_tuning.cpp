#include "daemon/allocator_tuning.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace cplslam::daemon {

void keep_freed_memory_mapped() {
#if defined(__GLIBC__)
  constexpr int kThreshold = 256 * 1024 * 1024;  // far above any buffer of a solve
  mallopt(M_MMAP_THRESHOLD, kThreshold);          // large blocks from the heap, not mmap
  mallopt(M_TRIM_THRESHOLD, kThreshold);          // do not give the heap top back
#endif
}

}  // namespace cplslam::daemon
