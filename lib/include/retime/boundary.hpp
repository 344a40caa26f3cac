#pragma once
// The run's file-system boundary. Reads: a crafted asset must not make the tool read outside the folders
// the run was given, nor read anything but regular files: a resource URI is resolved against the
// referring file's folder and opened beneath one of the read roots (that folder, plus any the caller
// allows), with symlinks followed only where the kernel keeps them beneath the root. Writes: files
// appear whole or not at all (writeDocument in gltf_write.hpp, and writeFileAtomically below), and a stream
// onto a descriptor keeps the cause of a failed write (FdStreamBuf).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace retime {

struct ReadBoundary {
    // Folders besides the referring file's own that resources may be read from (layouts such as
    // "../textures/"). Each is resolved (symlinks and all) when the document is read.
    std::vector<std::filesystem::path> allowRoots;
    // A resource (buffer or image file) larger than this is refused before it is read.
    std::uint64_t maxResourceBytes = std::uint64_t(2) << 30;
    // An image whose file is missing (a URI inside the roots naming no file) is an error (BadInput) where
    // the writer needs its bytes or its place, instead of a warning with the URI kept as written. Only
    // images: a missing buffer file is always an error (the data it holds cannot be read or written).
    bool strict = false;
};

// True when both name the same file (or would, for paths not created yet).
bool samePath(const std::filesystem::path& a, const std::filesystem::path& b);

// Any file, with the same temporary-then-rename guarantee (reports, manifests) as writeDocument gives
// (gltf_write.hpp). A name that exists and is no regular file (a character device, a FIFO, or a symlink
// to one, or to /proc/self/fd/N) is a stream: opened and written, never replaced; "-" is standard output.
// Directories, sockets and block devices are refused. Throws Error(ExitCode::OutputFailed, naming the path).
void writeFileAtomically(const std::filesystem::path& path, const void* data, std::size_t size);
// The same for output made as it is written (a table of millions of rows), never held whole: `write`
// writes it to the stream it is given (a temporary, renamed into place once it returns).
void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove this process's temporaries, then die by
// the signal as before. For programs (the CLI); a library user with its own handlers may skip it.
void installTempFileCleanup();

// A std::streambuf onto a file descriptor that keeps the errno of the first failed write, so that a
// full disk or a closed pipe is reported with its cause (an ostream only knows that it failed).
class FdStreamBuf : public std::streambuf {
public:
    explicit FdStreamBuf(int fd, std::size_t bufferSize = 1 << 16);
    int error() const { return error_; }  // 0, or the errno of the first failure

    // Runs of bytes (a buffer's pieces), after what is buffered: handed to the kernel a thousand at a
    // time (writev), not copied through the buffer. False once a write has failed.
    struct Run {
        const void* data;
        std::size_t size;
    };
    bool putRuns(const std::vector<Run>& runs);

protected:
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;
    int sync() override;

private:
    bool drain();
    bool writeAll(const char* p, std::size_t n);
    void wrote(std::size_t n);
    int fd_;
    std::vector<char> buf_;
    int error_ = 0;
    std::uint64_t written_ = 0, writingBack_ = 0;  // bytes written; the first not yet sent to writeback
};

}  // namespace retime
