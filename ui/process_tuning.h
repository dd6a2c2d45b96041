// Process-wide settings the GUI needs to stay responsive while a replay runs beside it.
#pragma once

namespace perch::ui {

// Keeps freed memory in the allocator instead of returning it to the kernel at once, and serves
// blocks up to 32 MB from the heap rather than from fresh mappings. Measured by
// replay_window_test's TheGuiThreadNeverStallsDuringAReplay on a 2-core machine with software
// OpenGL: the longest GUI-thread stall during a replay was 100-250 ms with glibc's defaults and
// 60-90 ms with this. The likely reason: every change of the process's mappings takes its
// memory-map lock for writing while the pipeline thread keeps faulting pages in, so the GUI
// thread's per-frame image buffers waited. Call first thing in main().
void TuneAllocatorForResponsiveness();

}  // namespace perch::ui
