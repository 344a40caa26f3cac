#pragma once
// Large byte buffers (internal): anonymous memory asking the kernel for transparent huge pages, because
// on machines where a page fault is expensive, faulting in a 30 MB input 4 KiB at a time costs more
// than reading it. Small buffers come from the heap, and so do large ones where the heap already asks for
// huge pages (preferHugePages): there the memory a run freed earlier (a parse, a check) is used again,
// which a fresh mapping never is.
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>
#include <utility>

#include "core/memory_internal.hpp"

namespace retime {

class PageBuffer {
public:
    PageBuffer() = default;
    explicit PageBuffer(std::size_t size) : size_(size) {
        if (size >= kHuge && !heapServesHugePages(size)) {
            const std::size_t mapped = (size + kHuge - 1) / kHuge * kHuge;
            void* p = ::mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (p == MAP_FAILED) throw std::bad_alloc();
            ::madvise(p, mapped, MADV_HUGEPAGE);
            data_ = static_cast<std::uint8_t*>(p);
            mapped_ = mapped;
        } else if (size) {
            data_ = static_cast<std::uint8_t*>(std::malloc(size));
            if (!data_) throw std::bad_alloc();
        }
    }
    PageBuffer(const PageBuffer&) = delete;
    PageBuffer& operator=(const PageBuffer&) = delete;
    PageBuffer(PageBuffer&& o) noexcept : data_(o.data_), size_(o.size_), mapped_(o.mapped_) {
        o.data_ = nullptr, o.mapped_ = 0;
    }
    PageBuffer& operator=(PageBuffer&& o) noexcept {
        std::swap(data_, o.data_), std::swap(size_, o.size_), std::swap(mapped_, o.mapped_);
        return *this;
    }
    ~PageBuffer() {
        if (mapped_) ::munmap(data_, mapped_);
        else std::free(data_);
    }
    std::uint8_t* data() const { return data_; }
    std::size_t size() const { return size_; }

private:
    static constexpr std::size_t kHuge = std::size_t(2) << 20;
    std::uint8_t* data_ = nullptr;
    std::size_t size_ = 0, mapped_ = 0;
};

}  // namespace retime
