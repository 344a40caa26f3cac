#pragma once
// Process-wide memory policy for programs whose runs decode big files (the command line calls it first
// thing; a library user decides for themselves).
namespace retime {

// Asks for transparent huge pages on the malloc heap, the main thread's and each worker thread's: on
// virtual machines a 4 KiB page fault is costly, and decoding a big file faults in tens of megabytes.
// The heap is also never trimmed during the run (its peak is what counts anyway), and the library's large
// buffers then come from it rather than from mappings of their own, so memory freed earlier is reused.
// Each step that the system refuses is skipped; the program runs the same either way, only slower.
void preferHugePages();

}  // namespace retime
