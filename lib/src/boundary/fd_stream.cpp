// Standard output and streamed output files through a buffer that keeps the errno of the first failed
// write (fd_stream.hpp).
#include "retime/impl/fd_stream.hpp"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace retime {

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

}  // namespace retime
