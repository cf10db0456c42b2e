// glibc's allocator tuned for stabnet's programs (the command line and the
// benchmarks; called once at the start of main).
//
// Why: Eigen allocates the packing buffers of every matrix product above
// 128 KiB on the heap, per call. Levenberg-Marquardt's rank update of a
// 512-row Jacobian chunk needs about 330 KiB, dozens of times per epoch.
// With glibc's defaults (a dynamic mmap threshold, and the top of the heap
// returned to the kernel once 128 KiB are free) each such buffer came as
// fresh, zero-filled pages: a third of the identifier's training time was
// the kernel's page faults, and an epoch took 1.3-1.5x as long
// (docs/PERFORMANCE.md, "Identifier training beside scikit-learn").
// Fixed thresholds keep freed memory in the process for reuse; blocks of
// 16 MiB and more are still mapped and unmapped on their own, and at most
// 64 MiB of free heap is kept.
#pragma once

#include <malloc.h>

namespace stabnet::common {

inline void keepFreedHeapForReuse() {
    mallopt(M_MMAP_THRESHOLD, 16 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 64 * 1024 * 1024);
}

}  // namespace stabnet::common
