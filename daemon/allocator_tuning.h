// Keeps freed heap memory in the process instead of returning it to the
// kernel after every solve. With glibc's defaults each warm-started solve
// maps its large buffers afresh (factors, workspaces, the map message) and
// page-faults them in again: streaming intel pose by pose (core/bench
// time_incremental) took 27 096 minor faults, 1 500 with this tuning. Peak memory is unchanged (it is the
// largest solve's); the resident size simply no longer shrinks in between.
#pragma once

namespace cplslam::daemon {

// Call once at start-up, before any thread is started.
void keep_freed_memory_mapped();

}  // namespace cplslam::daemon
