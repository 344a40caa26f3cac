#pragma once
// Internal: called by every worker thread before its work (see memory.hpp); a no-op unless
// preferHugePages() was called.
namespace retime {
void adviseThreadHeap();
}
