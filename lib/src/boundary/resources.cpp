#include "boundary/resources.hpp"

#include <fcntl.h>
#include <linux/magic.h>
#include <linux/openat2.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "retime/error.hpp"
#include "boundary/uri.hpp"

namespace retime {

namespace fs = std::filesystem;

OpenedFile& OpenedFile::operator=(OpenedFile&& o) noexcept {
    if (this != &o) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = o.fd_, size_ = o.size_, dev_ = o.dev_, ino_ = o.ino_, path_ = std::move(o.path_);
        o.fd_ = -1;
    }
    return *this;
}

OpenedFile::~OpenedFile() {
    if (fd_ >= 0) ::close(fd_);
}

int OpenedFile::release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
}

void OpenedFile::readAt(std::uint64_t offset, void* to, std::size_t n) const {
    auto* out = static_cast<std::uint8_t*>(to);
    std::size_t done = 0;
    while (done < n) {
        const ssize_t r = ::pread(fd_, out + done, n - done, off_t(offset + done));
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) throw InputError(path_.string() + ": cannot read: " + std::strerror(errno));
        if (r == 0)
            throw InputError(path_.string() + ": input changed while being read (it ended before byte " +
                             std::to_string(offset + n) + ")");
        done += std::size_t(r);
    }
}

namespace {

// Pseudo-file systems whose "regular files" are kernel interfaces (/proc/self/mem, /sys/...): reading
// them is never what a glTF means, and some never end.
bool isPseudoFileSystem(int fd) {
    struct statfs s;
    if (::fstatfs(fd, &s) != 0) return false;
    switch (static_cast<unsigned long>(s.f_type)) {
        case PROC_SUPER_MAGIC:
        case SYSFS_MAGIC:
        case DEBUGFS_MAGIC:
        case TRACEFS_MAGIC:
        case SECURITYFS_MAGIC:
        case CGROUP_SUPER_MAGIC:
        case CGROUP2_SUPER_MAGIC:
        case DEVPTS_SUPER_MAGIC:
        case BPF_FS_MAGIC:
        case EFIVARFS_MAGIC:
        case PSTOREFS_MAGIC:
        case 0x62656570 /* configfs */:
        case 0x65735543 /* fusectl */: return true;
        default: return false;
    }
}

// Why a file of this mode is not read, or "" for a regular file.
std::string notRegular(mode_t mode) {
    if (S_ISREG(mode)) return "";
    if (S_ISDIR(mode)) return "is a directory";
    if (S_ISFIFO(mode)) return "is a FIFO, not a regular file";
    if (S_ISCHR(mode) || S_ISBLK(mode)) return "is a device, not a regular file";
    if (S_ISSOCK(mode)) return "is a socket, not a regular file";
    if (S_ISLNK(mode)) return "is a symlink";
    return "is not a regular file";
}

struct Fd {
    int fd = -1;
    explicit Fd(int f = -1) : fd(f) {}
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
    int release() {
        const int f = fd;
        fd = -1;
        return f;
    }
};

// The checks shared by every open: `probe` (an O_PATH descriptor, which opens nothing) is looked at
// first, so that a FIFO is never opened and a device never sees an open; then the file is opened for
// reading by `reopen` and must still be the same regular file.
template <class Reopen>
OpenedFile openChecked(int probe, const fs::path& path, std::uint64_t maxBytes, Reopen&& reopen) {
    struct stat st;
    if (::fstat(probe, &st) != 0) throw InputError(std::string("cannot read: ") + std::strerror(errno));
    if (std::string why = notRegular(st.st_mode); !why.empty()) throw InputError(why);
    if (isPseudoFileSystem(probe)) throw InputError("is a kernel pseudo-file (/proc, /sys), not a regular file");
    if (std::uint64_t(st.st_size) > maxBytes)
        throw InputError("is " + std::to_string(st.st_size) + " bytes, more than the " + std::to_string(maxBytes) +
                         " bytes a resource may have");
    Fd fd(reopen());
    if (fd.fd < 0) throw InputError(std::string("cannot open: ") + std::strerror(errno));
    struct stat again;
    if (::fstat(fd.fd, &again) != 0) throw InputError(std::string("cannot read: ") + std::strerror(errno));
    if (again.st_dev != st.st_dev || again.st_ino != st.st_ino || !S_ISREG(again.st_mode))
        throw InputError("changed while being opened");
    // Regular files ignore O_NONBLOCK for reads; cleared anyway so nothing downstream sees it.
    ::fcntl(fd.fd, F_SETFL, ::fcntl(fd.fd, F_GETFL) & ~O_NONBLOCK);
    return OpenedFile(fd.release(), std::uint64_t(again.st_size), again.st_dev, again.st_ino, path);
}

constexpr int kReadFlags = O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY;

long openat2Beneath(int root, const char* rel, int flags) {
    struct open_how how;
    std::memset(&how, 0, sizeof how);
    how.flags = std::uint64_t(flags);
    how.resolve = RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS;
    return ::syscall(SYS_openat2, root, rel, &how, sizeof how);
}

// Without openat2 (kernels before 5.6, or a seccomp filter that denies it): one component at a time
// with O_NOFOLLOW, so any symlink on the way is refused rather than followed out of the root.
long openBeneathByComponents(int root, const fs::path& rel, int flags) {
    Fd dir(::fcntl(root, F_DUPFD_CLOEXEC, 0));
    if (dir.fd < 0) return -1;
    std::vector<std::string> parts;
    for (const fs::path& p : rel) parts.push_back(p.string());
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
        if (parts[i] == "..") return errno = EXDEV, -1;
        Fd next(::openat(dir.fd, parts[i].c_str(), O_PATH | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
        if (next.fd < 0) {
            if (errno == ENOTDIR || errno == ELOOP) {
                struct stat st;
                if (::fstatat(dir.fd, parts[i].c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(st.st_mode))
                    errno = ELOOP;
            }
            return -1;
        }
        std::swap(dir.fd, next.fd);
    }
    if (parts.empty() || parts.back() == "..") return errno = EXDEV, -1;
    struct stat st;
    if (::fstatat(dir.fd, parts.back().c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(st.st_mode))
        return errno = ELOOP, -1;
    return ::openat(dir.fd, parts.back().c_str(), flags | O_NOFOLLOW);
}

bool openat2Missing() {
    // RETIME_RESOLVE_FALLBACK=1 makes the tests exercise the component-by-component path too.
    static const bool forced = [] {
        const char* v = std::getenv("RETIME_RESOLVE_FALLBACK");
        return v && *v == '1';
    }();
    return forced;
}

long openBeneath(int root, const fs::path& rel, int flags) {
    if (!openat2Missing()) {
        const long fd = openat2Beneath(root, rel.c_str(), flags);
        if (fd >= 0 || (errno != ENOSYS && errno != EPERM && errno != E2BIG)) return fd;
    }
    return openBeneathByComponents(root, rel, flags);
}

bool hasScheme(const std::string& uri, std::size_t* colon) {
    // RFC 3986: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":" before any '/', '?' or '#'.
    if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
    for (std::size_t i = 1; i < uri.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(uri[i]);
        if (c == ':') return *colon = i, true;
        if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return false;
    }
    return false;
}

bool isFileScheme(const std::string& uri, std::size_t colon) {
    if (colon != 4) return false;
    std::string s = uri.substr(0, 4);
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s == "file";
}

}  // namespace

bool sameBytes(const OpenedFile& a, const OpenedFile& b) {
    if (a.sameFileAs(b)) return true;
    if (a.size() != b.size()) return false;
    std::vector<std::uint8_t> chunk(1 << 16);
    std::uint64_t at = 0;
    bool same = true;
    a.stream([&](const std::uint8_t* p, std::size_t n) {
        if (!same) return;
        b.readAt(at, chunk.data(), n);
        same = std::memcmp(p, chunk.data(), n) == 0;
        at += n;
    });
    return same;
}

OpenedFile openRegularFile(const fs::path& path, bool noFollow) {
    const int follow = noFollow ? O_NOFOLLOW : 0;
    Fd probe(::open(path.c_str(), O_PATH | O_CLOEXEC | follow));
    if (probe.fd < 0) {
        if (errno == ENOENT || errno == ENOTDIR) throw InputError("no such file");
        throw InputError(std::string("cannot open: ") + std::strerror(errno));
    }
    return openChecked(probe.fd, path, UINT64_MAX, [&] { return ::open(path.c_str(), kReadFlags | follow); });
}

std::vector<ResourceRef> uriResources(const Json& json) {
    std::vector<ResourceRef> out;
    for (const bool buffer : {true, false}) {
        auto it = json.find(buffer ? "buffers" : "images");
        if (it == json.end() || !it->is_array()) continue;
        for (std::size_t i = 0; i < it->size(); ++i) {
            const Json& e = (*it)[i];
            if (!e.is_object()) continue;
            auto u = e.find("uri");
            if (u == e.end() || !u->is_string()) continue;
            const std::string& uri = u->get_ref<const std::string&>();
            if (!isDataUri(uri)) out.push_back({buffer, i, uri});
        }
    }
    return out;
}

bool isRemoteUri(const std::string& uri) {
    std::size_t colon = 0;
    if (hasScheme(uri, &colon)) return !isFileScheme(uri, colon);
    return uri.rfind("//", 0) == 0;  // a network-path reference: another host
}

ReadRoots::ReadRoots(const fs::path& referringDir, const ReadBoundary& boundary)
    : maxBytes_(boundary.maxResourceBytes), strict_(boundary.strict) {
    auto resolve = [](const fs::path& dir, const char* what) {
        std::error_code ec;
        fs::path real = fs::canonical(dir.empty() ? fs::path(".") : dir, ec);
        if (ec) throw InputError(std::string("cannot resolve ") + what + " " + dir.string() + ": " + ec.message());
        return real;
    };
    base_ = resolve(referringDir, "the folder");
    roots_.push_back(base_);
    for (const fs::path& r : boundary.allowRoots) roots_.push_back(resolve(r, "the allowed root"));
}

std::string ReadRoots::describeRoots() const {
    std::string s;
    for (const fs::path& r : roots_) s += (s.empty() ? "" : ", ") + r.string();
    return s;
}

fs::path ReadRoots::target(const std::string& uri) const {
    std::size_t colon = 0;
    std::string path;
    if (hasScheme(uri, &colon)) {
        if (!isFileScheme(uri, colon)) throw InputError("'" + literalText(uri) + "' is not a local file");
        std::string rest = uri.substr(colon + 1);
        if (rest.rfind("//", 0) == 0) {
            const std::size_t slash = rest.find('/', 2);
            const std::string host = rest.substr(2, slash == std::string::npos ? std::string::npos : slash - 2);
            if (!host.empty() && host != "localhost")
                throw InputError("'" + literalText(uri) + "' names a file on another host");
            rest = slash == std::string::npos ? "" : rest.substr(slash);
        }
        path = decodeUri(rest);
        if (path.empty() || path[0] != '/')
            throw InputError("'" + literalText(uri) + "' is a file: URI without an absolute path");
    } else {
        if (uri.rfind("//", 0) == 0) throw InputError("'" + literalText(uri) + "' names another host");
        path = decodeUri(uri);
    }
    if (path.find('\0') != std::string::npos) throw InputError("'" + literalText(uri) + "' holds a NUL byte");
    if (path.empty()) throw InputError("the uri is empty");
    const fs::path p(path);
    return (p.is_absolute() ? p : base_ / p).lexically_normal();
}

bool ReadRoots::missing(const std::string& uri) const {
    fs::path t;
    try {
        t = target(uri);
    } catch (const InputError&) {
        return false;
    }
    bool inside = false;
    for (const fs::path& root : roots_) {
        const fs::path rel = t.lexically_relative(root);
        if (rel.empty() || *rel.begin() == ".." || rel == ".") continue;
        inside = true;
        Fd rootFd(::open(root.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC));
        if (rootFd.fd < 0) return false;
        // O_PATH: a FIFO or device found here is not opened (open() refuses it, as always).
        Fd probe(int(openBeneath(rootFd.fd, rel, O_PATH | O_CLOEXEC)));
        if (probe.fd >= 0 || (errno != ENOENT && errno != ENOTDIR)) return false;
    }
    return inside;
}

OpenedFile ReadRoots::open(const std::string& uri, const std::string& what) const {
    fs::path t;
    try {
        t = target(uri);
    } catch (const InputError& e) {
        throw InputError(what + " uri " + e.what());
    }
    const std::string named = what + " uri '" + literalText(uri) + "'";
    int lastErrno = EXDEV;
    bool inside = false;
    for (const fs::path& root : roots_) {
        const fs::path rel = t.lexically_relative(root);
        if (rel.empty() || *rel.begin() == "..") continue;
        inside = true;
        if (rel == ".") throw InputError(named + " names a folder, not a file");
        Fd rootFd(::open(root.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC));
        if (rootFd.fd < 0) throw InputError("cannot open the folder " + root.string() + ": " + std::strerror(errno));
        Fd probe(int(openBeneath(rootFd.fd, rel, O_PATH | O_CLOEXEC)));
        if (probe.fd < 0) {
            lastErrno = errno;
            continue;  // another root may hold it (a symlink from one allowed folder into another)
        }
        try {
            return openChecked(probe.fd, t, maxBytes_, [&] { return int(openBeneath(rootFd.fd, rel, kReadFlags)); });
        } catch (const InputError& e) {
            throw InputError(named + " (" + literalText(t.string()) + ") " + e.what());
        }
    }
    if (!inside)
        throw InputError(named + " names " + literalText(t.string()) + ", outside the folders this run may read (" +
                         describeRoots() + ")");
    if (lastErrno == ENOENT || lastErrno == ENOTDIR)
        throw InputError(std::string("missing ") + (what.rfind("buffers", 0) == 0 ? "buffer" : "image") + " file '" +
                         literalText(uri) + "' (" + what + ")");
    if (lastErrno == EXDEV)
        throw InputError(named + " leads through a symlink outside the folders this run may read (" + describeRoots() +
                         ")");
    if (lastErrno == ELOOP)
        throw InputError(named + " goes through a symlink that cannot be confined to the folders this run may read (" +
                         describeRoots() + "): a /proc magic link, a loop, or a link on a system without openat2");
    throw InputError(named + " (" + t.string() + ") cannot be opened: " + std::strerror(lastErrno));
}

}  // namespace retime
