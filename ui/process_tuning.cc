#include "ui/process_tuning.h"

#include <malloc.h>

namespace perch::ui {

void TuneAllocatorForResponsiveness() {
  constexpr int kMmapThresholdBytes = 32 << 20;   // glibc's upper limit on 64-bit systems
  constexpr int kTrimThresholdBytes = 256 << 20;  // free memory kept before the heap shrinks
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
}

}  // namespace perch::ui
