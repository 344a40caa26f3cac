// The boundary's public writes (boundary.hpp): a stream onto a descriptor that keeps the errno of its first
// failed write; a whole file old-or-new through an OutputSet, or a stream written where a name stands for
// one; and whether two names mean one file.
#include "retime/boundary.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>

#include "retime/error.hpp"
#include "boundary/output_files.hpp"

namespace retime {

namespace fs = std::filesystem;

FdStreamBuf::FdStreamBuf(int fd, std::size_t bufferSize) : fd_(fd), buf_(bufferSize) {
    setp(buf_.data(), buf_.data() + buf_.size());
}

FdStreamBuf::int_type FdStreamBuf::overflow(int_type c) {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) *pptr() = char(c), pbump(1);
    return traits_type::not_eof(c);
}

std::streamsize FdStreamBuf::xsputn(const char* s, std::streamsize n) {
    if (n < epptr() - pptr()) {
        std::memcpy(pptr(), s, std::size_t(n));
        pbump(int(n));
        return n;
    }
    if (!drain() || !writeAll(s, std::size_t(n))) return 0;
    return n;
}

int FdStreamBuf::sync() { return drain() ? 0 : -1; }

bool FdStreamBuf::drain() {
    const std::size_t n = std::size_t(pptr() - pbase());
    setp(buf_.data(), buf_.data() + buf_.size());
    return writeAll(buf_.data(), n);
}

// Each few megabytes written are sent to writeback at once, so the device writes while the rest is
// copied and the fsync that ends an output file waits for less (here: a 110 MB file's fsync 55 ms to
// 42 ms, a 7 MB one's 4.6 ms to 3.7 ms). Only a hint: the fsync still decides, and where there is no
// writeback to start (a pipe, a file system without it) the call fails and changes nothing.
constexpr std::size_t kWritebackStep = std::size_t(4) << 20;

void FdStreamBuf::wrote(std::size_t n) {
    written_ += std::uint64_t(n);
    if (written_ - writingBack_ >= kWritebackStep) {
        ::sync_file_range(fd_, off64_t(writingBack_), off64_t(written_ - writingBack_), SYNC_FILE_RANGE_WRITE);
        writingBack_ = written_;
    }
}

bool FdStreamBuf::writeAll(const char* p, std::size_t n) {
    if (error_) return false;
    while (n) {
        const ssize_t w = ::write(fd_, p, std::min(n, kWritebackStep));
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return error_ = w < 0 ? errno : EIO, false;
        p += w, n -= std::size_t(w);
        wrote(std::size_t(w));
    }
    return true;
}

bool FdStreamBuf::putRuns(const std::vector<Run>& runs) {
    if (!drain()) return false;
    constexpr std::size_t kBatch = 1024;  // IOV_MAX on Linux
    std::vector<iovec> batch;
    for (std::size_t first = 0; first < runs.size(); first += kBatch) {
        batch.clear();
        std::size_t bytes = 0;
        for (std::size_t i = first; i < std::min(runs.size(), first + kBatch); ++i)
            if (runs[i].size) batch.push_back({const_cast<void*>(runs[i].data), runs[i].size}), bytes += runs[i].size;
        // A short write (a signal, a nearly full disk) resumes where it stopped.
        iovec* at = batch.data();
        std::size_t left = batch.size();
        while (bytes) {
            const ssize_t w = ::writev(fd_, at, int(left));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) return error_ = w < 0 ? errno : EIO, false;
            bytes -= std::size_t(w);
            wrote(std::size_t(w));
            for (std::size_t done = std::size_t(w); done;) {
                const std::size_t k = std::min(done, at->iov_len);
                at->iov_base = static_cast<char*>(at->iov_base) + k, at->iov_len -= k, done -= k;
                if (at->iov_len == 0) ++at, --left;
            }
        }
    }
    return true;
}

bool samePath(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

namespace {

// Writes all of `data` to a descriptor, through EINTR and short writes.
void writeAll(int fd, const void* data, std::size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd, p, size);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw OutputError(std::string("write failed: ") + std::strerror(errno));
        p += n, size -= std::size_t(n);
    }
}

// A name that leads through a descriptor's name (/proc/self/fd/1, /proc/PID/fd/N, /dev/fd/N, /dev/stdout,
// /dev/stderr) on its way along symlinks: it means an open stream, even where that is a regular file.
bool namesADescriptor(fs::path path) {
    auto isDescriptorName = [](const std::string& s) {
        return (s.rfind("/proc/", 0) == 0 && s.find("/fd/") != std::string::npos) || s.rfind("/dev/fd/", 0) == 0 ||
               s == "/dev/stdout" || s == "/dev/stderr";
    };
    for (int hop = 0; hop < 40; ++hop) {
        if (isDescriptorName(path.lexically_normal().string())) return true;
        std::error_code ec;
        if (!fs::is_symlink(fs::symlink_status(path, ec))) return false;
        const fs::path target = fs::read_symlink(path, ec);
        if (ec) return false;
        path = target.is_absolute() ? target : path.parent_path() / target;
    }
    return false;
}

}  // namespace

std::optional<struct stat> streamTarget(const fs::path& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) return std::nullopt;  // a new name (or a dangling symlink: replaced)
    if (S_ISREG(st.st_mode) && !namesADescriptor(path)) return std::nullopt;
    return st;
}

Fd openStream(const fs::path& path, const struct stat& st) {
    if (S_ISDIR(st.st_mode)) throw OutputError("is a directory; give a file name");
    if (S_ISSOCK(st.st_mode))
        throw OutputError("is a socket, which cannot be written as a file; give a file name or '-'");
    if (S_ISBLK(st.st_mode)) throw OutputError("is a block device, which the tool never writes; give a file name");
    // A FIFO opens without waiting for a reader (ENXIO then), and the writes block as usual after.
    // A regular file reached through a descriptor's name (standard output redirected to a file) is
    // appended to, as writes to that descriptor would be.
    const int flags = O_WRONLY | O_NOCTTY | O_CLOEXEC | (S_ISFIFO(st.st_mode) ? O_NONBLOCK : 0) |
                      (S_ISREG(st.st_mode) ? O_APPEND : 0);
    Fd fd(::open(path.c_str(), flags));
    if (fd.fd < 0)
        throw OutputError(errno == ENXIO ? std::string("is a FIFO that nothing reads; start its reader first")
                                         : std::string("cannot open for writing: ") + std::strerror(errno));
    if (S_ISFIFO(st.st_mode)) ::fcntl(fd.fd, F_SETFL, ::fcntl(fd.fd, F_GETFL) & ~O_NONBLOCK);
    return fd;
}

void writeStream(const fs::path& path, const struct stat& st, const void* data, std::size_t size) {
    Fd fd = openStream(path, st);
    writeAll(fd.fd, data, size);
}

namespace {

// Flushes a stream onto `buf`; throws OutputError with the first write's errno.
void flushStream(std::ostream& out, const FdStreamBuf& buf) {
    out.flush();
    const int e = buf.error() ? buf.error() : out ? 0 : EIO;
    if (e) throw OutputError(std::string("write failed: ") + std::strerror(e));
}

}  // namespace

void writeFileAtomically(const fs::path& path, const void* data, std::size_t size) {
    try {
        if (path == "-") {
            writeAll(STDOUT_FILENO, data, size);
            return;
        }
        if (const auto st = streamTarget(path)) {
            writeStream(path, *st, data, size);
            return;
        }
        std::error_code ec;
        if (!path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
        OutputSet set;
        set.write(path, data, size);
        set.commit(path);
    } catch (const OutputError& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    } catch (const fs::filesystem_error& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    }
}

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
    try {
        const std::optional<struct stat> st = path == "-" ? std::nullopt : streamTarget(path);
        if (path == "-" || st) {
            const Fd fd = st ? openStream(path, *st) : Fd();
            FdStreamBuf buf(st ? fd.fd : STDOUT_FILENO);
            std::ostream out(&buf);
            write(out);
            flushStream(out, buf);
            return;
        }
        std::error_code ec;
        if (!path.parent_path().empty()) fs::create_directories(path.parent_path(), ec);
        OutputSet set;
        std::ostream& out = set.create(path);
        write(out);
        set.finish(out);
        set.commit(path);
    } catch (const OutputError& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    } catch (const fs::filesystem_error& e) {
        throw Error(ExitCode::OutputFailed, path.string(), e.what());
    }
}

}  // namespace retime
