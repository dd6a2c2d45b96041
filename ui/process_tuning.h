// Process-wide settings the GUI needs to stay responsive while a replay runs beside it.
#pragma once

namespace perch::ui {

// Keeps freed memory in the allocator instead of returning it to the kernel at once (and serves
// blocks up to 32 MB from the heap, not from fresh mappings). Every mapping change takes the
// process's memory-map lock for writing; with the pipeline thread faulting in pages all the time
// (on this VM's paravirtual MMU a fault is slow), the GUI thread's image buffers waited for that
// lock: stalls of 100-250 ms during a replay, 75-85 ms with this (measured by
// replay_window_test's TheGuiThreadNeverStallsDuringAReplay). Call first thing in main().
void TuneAllocatorForResponsiveness();

}  // namespace perch::ui
