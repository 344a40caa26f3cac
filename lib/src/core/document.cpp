// The bytes of a document's buffers (document.hpp): owned, borrowed from a mapping, or pieced together
// from the encoder's arrays; read by memcpy, or for large ranges of a mapped file by pread.
#include "retime/document.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "retime/error.hpp"

namespace retime {

// Below a few pages the mapping is cheaper than a system call.
constexpr std::size_t kPreadFrom = 16384;

struct Bytes::Pieces {
    std::vector<Piece> list;
    mutable std::once_flag once;
    mutable std::vector<std::uint8_t> whole;
};

Bytes::Bytes(std::shared_ptr<const void> owner, std::vector<Piece> pieces, std::size_t size)
    : owner_(std::move(owner)), size_(size) {
    std::size_t end = 0;
    for (const Piece& p : pieces) {
        if (p.offset < end || p.size > size || p.offset > size - p.size)
            throw std::logic_error("Bytes: pieces overlap or lie outside");
        end = p.offset + p.size;
    }
    auto held = std::make_shared<Pieces>();
    held->list = std::move(pieces);
    pieces_ = std::move(held);
}

const std::uint8_t* Bytes::joined() const {
    const Pieces& p = *pieces_;
    std::call_once(p.once, [&] {
        p.whole.assign(size_, 0);
        for (const Piece& piece : p.list) std::memcpy(p.whole.data() + piece.offset, piece.data, piece.size);
    });
    return p.whole.data();
}

std::vector<Bytes::Run> Bytes::runs(std::size_t offset, std::size_t length) const {
    if (offset > size_ || length > size_ - offset) throw std::logic_error("Bytes::runs outside the bytes");
    if (!pieces_) return {Run{0, data_ + offset, length}};
    std::vector<Run> out;
    const std::vector<Piece>& list = pieces_->list;
    auto it = std::upper_bound(list.begin(), list.end(), offset,
                               [](std::size_t o, const Piece& p) { return o < p.offset + p.size; });
    for (; it != list.end() && it->offset < offset + length; ++it) {
        const std::size_t from = std::max(offset, it->offset), to = std::min(offset + length, it->offset + it->size);
        if (from < to) out.push_back(Run{from - offset, it->data + (from - it->offset), to - from});
    }
    return out;
}

void Bytes::copy(std::size_t offset, std::size_t length, void* to, bool alwaysPread) const {
    if (offset > size_ || length > size_ - offset) throw std::logic_error("Bytes::copy outside the bytes");
    if (file_ < 0 || (length < kPreadFrom && !alwaysPread)) {
        if (length) std::memcpy(to, data() + offset, length);
        return;
    }
    auto* out = static_cast<std::uint8_t*>(to);
    std::size_t done = 0;
    while (done < length) {
        const ssize_t n = ::pread(file_, out + done, length - done, off_t(fileOffset_ + offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw InputError(std::string("cannot read: ") + std::strerror(errno));
        if (n == 0)
            throw InputError("input changed while being read (it ended before byte " +
                             std::to_string(fileOffset_ + offset + length) + ")");
        done += std::size_t(n);
    }
}

}  // namespace retime
