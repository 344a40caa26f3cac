// The boundary's public writes (boundary.hpp): a whole file old-or-new through an OutputSet, or a stream
// written where a name stands for one; and whether two names mean one file.
#include "retime/boundary.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "retime/error.hpp"
#include "retime/impl/fd_stream.hpp"
#include "boundary/output_files.hpp"

namespace retime {

namespace fs = std::filesystem;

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
