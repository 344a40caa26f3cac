#pragma once
// Opening what a glTF names (internal): the one place where a URI from a file becomes a file
// descriptor. Everything that reads a resource (the loader's buffers, the writer's images, the
// manifest's hashes) goes through ReadRoots::open, so the boundary is enforced here and nowhere else.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "retime/boundary.hpp"
#include "retime/document.hpp"

namespace retime {

// An open regular file, read-only; closed on destruction.
class OpenedFile {
public:
    OpenedFile() = default;
    OpenedFile(int fd, std::uint64_t size, dev_t dev, ino_t ino, std::filesystem::path path)
        : fd_(fd), size_(size), dev_(dev), ino_(ino), path_(std::move(path)) {}
    OpenedFile(OpenedFile&& o) noexcept { *this = std::move(o); }
    OpenedFile& operator=(OpenedFile&& o) noexcept;
    OpenedFile(const OpenedFile&) = delete;
    OpenedFile& operator=(const OpenedFile&) = delete;
    ~OpenedFile();

    int fd() const { return fd_; }
    std::uint64_t size() const { return size_; }
    bool sameFileAs(const OpenedFile& o) const { return dev_ == o.dev_ && ino_ == o.ino_; }
    const std::filesystem::path& path() const { return path_; }  // as resolved, for messages
    int release();                                               // the descriptor, which the caller now owns
    // Reads the whole file in chunks, calling f(data, n) for each; throws InputError on a read error or
    // when the file shrinks under the run.
    template <class F>
    void stream(F&& f) const;
    void readAt(std::uint64_t offset, void* to, std::size_t n) const;

private:
    int fd_ = -1;
    std::uint64_t size_ = 0;
    dev_t dev_ = 0;
    ino_t ino_ = 0;
    std::filesystem::path path_;
};

template <class F>
void OpenedFile::stream(F&& f) const {
    static constexpr std::size_t kChunk = 1 << 16;
    std::vector<std::uint8_t> buf(std::size_t(std::min<std::uint64_t>(size_, kChunk)));
    for (std::uint64_t at = 0; at < size_;) {
        const std::size_t n = std::size_t(std::min<std::uint64_t>(size_ - at, kChunk));
        readAt(at, buf.data(), n);
        f(buf.data(), n);
        at += n;
    }
}

// A path the user named (an input, a table, a file in an output folder): opened only when it is a
// regular file outside /proc and /sys, without blocking on a FIFO and without opening a device.
// `noFollow`: a symlink at the last component is refused (files the tool itself wrote).
OpenedFile openRegularFile(const std::filesystem::path& path, bool noFollow = false);

// Whether two opened files hold the same bytes: the one byte comparison of the run (an image already at its
// destination, two images one destination is claimed for). Throws InputError on a read error.
bool sameBytes(const OpenedFile& a, const OpenedFile& b);

// A buffer or image that names a file by URI (not a data: URI).
struct ResourceRef {
    bool buffer = true;  // else an image
    std::size_t index = 0;
    std::string uri;
    std::string where() const { return (buffer ? "buffers[" : "images[") + std::to_string(index) + "]"; }
};
// Every buffer, then every image, whose uri is not a data: URI: the one list of the files a glTF reads
// besides itself (remote URIs included; see isRemoteUri).
std::vector<ResourceRef> uriResources(const Json& json);

// True for a URI with a scheme other than file: (http:, https:, ...), which the tool never fetches.
bool isRemoteUri(const std::string& uri);

// The folders one referring file's resources may come from: its own folder and the allowed roots,
// each resolved to its real path once.
class ReadRoots {
public:
    // Throws InputError when the referring folder or an allowed root cannot be resolved.
    ReadRoots(const std::filesystem::path& referringDir, const ReadBoundary& boundary);

    const std::filesystem::path& base() const { return base_; }
    std::uint64_t maxBytes() const { return maxBytes_; }
    // The absolute, lexically normal path a local URI names: percent-encoding and file: URIs decoded,
    // relative references resolved against base(). Throws InputError for what names no local file.
    std::filesystem::path target(const std::string& uri) const;
    // Opens the file a local URI names: only inside a root (also after symlinks), only a regular file,
    // at most maxBytes(). Throws InputError naming `what`, the URI and the roots.
    OpenedFile open(const std::string& uri, const std::string& what) const;
    // True when the URI names a file inside a root that does not exist there (no such file or folder on
    // the way, in every root that lexically holds it): the one answer that lets a writer keep a missing
    // image's URI. False for anything else, which open() answers: a file that is there, a URI outside the
    // roots (nothing is looked up for those, so a URI cannot probe beyond them), a symlink leading out
    // (the kernel's RESOLVE_BENEATH stops at it before what lies behind it is looked up), a URI that
    // names no local file.
    bool missing(const std::string& uri) const;
    bool strict() const { return strict_; }  // ReadBoundary::strict
    std::string describeRoots() const;

private:
    std::filesystem::path base_;
    std::vector<std::filesystem::path> roots_;  // base_ first
    std::uint64_t maxBytes_;
    bool strict_ = false;
};

}  // namespace retime
