#pragma once
// A glTF file as the writer patches it: the source JSON with its key order, and the bytes of each buffer.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace retime {

using Json = nlohmann::ordered_json;

// Read-only bytes of one buffer: owned, or borrowed from something `owner` keeps alive (the mapped
// input file), so loading a large GLB copies none of its data.
class Bytes {
public:
    Bytes() = default;
    explicit Bytes(std::vector<std::uint8_t> v) {
        auto owned = std::make_shared<std::vector<std::uint8_t>>(std::move(v));
        data_ = owned->data();
        size_ = owned->size();
        owner_ = std::move(owned);
    }
    // `file`: the bytes are a mapping of that open file (kept open by `owner`) from `fileOffset` on.
    Bytes(std::shared_ptr<const void> owner, const std::uint8_t* data, std::size_t size, int file = -1,
          std::uint64_t fileOffset = 0)
        : owner_(std::move(owner)), data_(data), size_(size), file_(file), fileOffset_(fileOffset) {}

    // Pieces at their offsets in `size` bytes, zeros between, each kept alive by `owner`: the encoder's
    // new animation buffer, made of the tracks' own arrays, which the writer writes as they are.
    struct Piece {
        std::size_t offset;
        const std::uint8_t* data;
        std::size_t size;
    };
    Bytes(std::shared_ptr<const void> owner, std::vector<Piece> pieces, std::size_t size);

    // Pieced bytes are joined into one block the first time something asks for them whole (the report
    // page decoding an output in memory); the writer takes them as runs instead.
    const std::uint8_t* data() const { return pieces_ ? joined() : data_; }
    std::size_t size() const { return size_; }
    const std::uint8_t* begin() const { return data(); }
    const std::uint8_t* end() const { return data() + size_; }

    // [offset, offset + length), which must lie inside, as the runs of bytes it is made of, in order:
    // `at` from the range's start; the zeros between pieces are left out. One run for bytes in one block.
    struct Run {
        std::size_t at;
        const std::uint8_t* data;
        std::size_t size;
    };
    std::vector<Run> runs(std::size_t offset, std::size_t length) const;

    // Copies [offset, offset + length), which must lie inside, to `to`. Large ranges of a mapped file are
    // read with pread: the kernel copies them from its page cache, so the process never maps those pages
    // nor holds them (on virtual machines that trap page-table updates, a mapped page's first touch costs
    // more than copying it). Throws InputError when the file has shrunk under the run.
    void copy(std::size_t offset, std::size_t length, void* to) const { copy(offset, length, to, false); }
    // The same, through pread at any length: for bytes read a second time a window at a time, whose pages
    // should stay out of the process as the first read kept them.
    void reread(std::size_t offset, std::size_t length, void* to) const { copy(offset, length, to, true); }

private:
    void copy(std::size_t offset, std::size_t length, void* to, bool alwaysPread) const;
    struct Pieces;
    const std::uint8_t* joined() const;

    std::shared_ptr<const Pieces> pieces_;
    std::shared_ptr<const void> owner_;
    const std::uint8_t* data_ = nullptr;
    std::size_t size_ = 0;
    int file_ = -1;
    std::uint64_t fileOffset_ = 0;
};

class ReadRoots;  // where its resources may be read from (internal)

struct Document {
    Json json;
    std::vector<Bytes> buffers;  // one per json["buffers"] entry, resolved (GLB chunk, file, data:)
    // Per buffer, why it has no bytes (a GLB placeholder without uri, a remote http: URI); empty when it
    // has them. Such a buffer is fine until something reads a bufferView in it.
    std::vector<std::string> bufferUnavailable;
    // Per buffer, whether its bytes were decoded from EXT_/KHR_meshopt_compression views rather than read
    // (a fallback buffer without data): readable like any other, never written out.
    std::vector<bool> bufferDecoded;
    std::filesystem::path source;   // the file as named ("-" for standard input); empty when built
    std::filesystem::path baseDir;  // where relative URIs resolve: the file's folder, resolved
    std::shared_ptr<const ReadRoots> roots;
};

}  // namespace retime
