#include "retime/impl/memory.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstdint>
#include <cstdlib>

#include "core/memory_internal.hpp"

namespace retime {

namespace {

std::atomic<bool> preferred{false};
// Set on a worker thread whose malloc arena is its own: one marked heap of kThreadHeap, which a large
// buffer could overflow into unmarked ones.
thread_local bool ownArena = false;
std::uintptr_t mainHeapEnd = 0;
constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
// glibc gives each extra malloc arena one heap of this size, aligned to it (64-bit builds).
constexpr std::uintptr_t kThreadHeap = std::uintptr_t(64) << 20;
// Larger allocations get mappings of their own, which nothing marks.
constexpr int kMmapThreshold = 32 << 20;

}  // namespace

void preferHugePages() {
    // Huge pages fill only where a 2 MiB range lies inside the writable part of a heap, so heaps must
    // grow in big steps (address space, not memory: nothing is touched): 64 MiB per growth, and the
    // main arena's first growth from here 1 GiB, marked at once. Thread arenas are marked by their
    // threads (adviseThreadHeap).
    const std::size_t first = std::size_t(1) << 30, later = std::size_t(64) << 20;
    if (!mallopt(M_TRIM_THRESHOLD, INT_MAX) || !mallopt(M_MMAP_THRESHOLD, kMmapThreshold) ||
        !mallopt(M_TOP_PAD, int(first)))
        return;
    // More than the heap's top holds, so that the heap grows now.
    void* block = std::malloc(std::size_t(4) << 20);
    mallopt(M_TOP_PAD, int(later));
    if (!block) return;
    const auto from = (reinterpret_cast<std::uintptr_t>(block) + kHuge - 1) & ~(kHuge - 1);
    mainHeapEnd = reinterpret_cast<std::uintptr_t>(sbrk(0));
    if (mainHeapEnd > from) madvise(reinterpret_cast<void*>(from), mainHeapEnd - from, MADV_HUGEPAGE);
    std::free(block);
    preferred = true;
}

void adviseThreadHeap() {
    thread_local bool done = false;
    if (done || !preferred) return;
    done = true;
    void* probe = std::malloc(1);
    if (!probe) return;
    const auto at = reinterpret_cast<std::uintptr_t>(probe);
    // A worker on the main arena was covered above; one on its own arena: that arena's heap. Should
    // glibc lay heaps out otherwise, the advice lands on nothing or on other anonymous memory, harmless.
    ownArena = at >= mainHeapEnd;
    if (ownArena) madvise(reinterpret_cast<void*>(at & ~(kThreadHeap - 1)), kThreadHeap, MADV_HUGEPAGE);
    std::free(probe);
}

bool heapServesHugePages(std::size_t size) {
    return preferred.load(std::memory_order_relaxed) &&
           size < (ownArena ? std::size_t(kThreadHeap / 8) : std::size_t(kMmapThreshold));
}

}  // namespace retime
