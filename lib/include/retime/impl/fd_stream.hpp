#pragma once
// A std::streambuf onto a file descriptor that keeps the errno of the first failed write, so that a
// full disk or a closed pipe is reported with its cause (an ostream only knows that it failed).
#include <cstdint>
#include <streambuf>
#include <vector>

namespace retime {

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
