#pragma once
// Internal (see memory.hpp).
#include <cstddef>

namespace retime {

// Called by every worker thread before its work; a no-op unless preferHugePages() was called.
void adviseThreadHeap();

// Whether malloc serves `size` bytes from a heap marked for huge pages: preferHugePages() took effect
// and the size is below the heap's mmap threshold (on a worker thread with its own arena, well inside
// that arena's one marked heap).
bool heapServesHugePages(std::size_t size);

}  // namespace retime
