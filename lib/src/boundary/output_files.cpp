#include "boundary/output_files.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <streambuf>

#define XXH_INLINE_ALL
#include <xxhash.h>

#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/boundary.hpp"
#include "core/json_parse.hpp"
#include "boundary/resources.hpp"
#include "boundary/uri.hpp"

namespace retime {

namespace fs = std::filesystem;

namespace {

// Paths a signal handler may read: fixed storage, no allocation, only atomics, so that the handler can
// use them with async-signal-safe calls alone. A table that finds no free slot still works; only a
// signal then goes without that path.
template <int N>
struct PathSlots {
    char paths[N][PATH_MAX];
    std::atomic<int> state[N];  // 0 free, 1 being filled, 2 holds a path

    // `alsoFill(slot)` stores whatever else belongs to the slot before it is published.
    int claim(const fs::path& p, const std::function<void(int)>& alsoFill = {}) {
        const std::string s = p.string();
        if (s.size() >= PATH_MAX) return -1;
        for (int i = 0; i < N; ++i) {
            int expected = 0;
            if (state[i].compare_exchange_strong(expected, 1)) {
                std::memcpy(paths[i], s.c_str(), s.size() + 1);
                if (alsoFill) alsoFill(i);
                state[i].store(2);
                return i;
            }
        }
        return -1;
    }
    void release(int slot) {
        if (slot >= 0) state[slot].store(0);
    }
    // Calls f(path) for each held path; async-signal-safe when f is.
    template <class F>
    void forEach(F&& f) {
        for (int i = 0; i < N; ++i)
            if (state[i].load() == 2) f(static_cast<const char*>(paths[i]));
    }
    // The first held slot, or -1; its path, or null.
    int firstSlot() {
        for (int i = 0; i < N; ++i)
            if (state[i].load() == 2) return i;
        return -1;
    }
    const char* first() {
        const int i = firstSlot();
        return i < 0 ? nullptr : paths[i];
    }
};

// Mapped inputs, named when SIGBUS says one was truncated under us. Each holds the path as given (for
// messages the library builds, which are escaped where they are printed) and the same path escaped for a
// terminal (escapeForTerminal), which the handler writes as it is: it reaches stderr without passing
// printError, and may not allocate, so the escaped text is made when the input is registered.
struct InputSlots {
    static constexpr int N = 64;
    // escapeForTerminal writes at most 4 characters per byte ("\xNN"; "\u{NNNN}" stands for 2 or 3 bytes).
    static constexpr std::size_t kShownMax = 4 * PATH_MAX;
    PathSlots<N> paths;
    char shown[N][kShownMax];

    int claim(const fs::path& p) {
        const std::string escaped = escapeForTerminal(p.string());
        if (escaped.size() >= kShownMax) return -1;
        // The escaped text goes in before the slot is published; a slot that fails to claim leaves no trace.
        const int slot = paths.claim(p, [&](int i) { std::memcpy(shown[i], escaped.c_str(), escaped.size() + 1); });
        return slot;
    }
    void release(int slot) { paths.release(slot); }
    const char* firstPath() { return paths.first(); }
    // The escaped name of the first held input, or null; async-signal-safe.
    const char* firstShown() {
        const int i = paths.firstSlot();
        return i < 0 ? nullptr : shown[i];
    }
};

// Live temporaries (removed on a signal; the next run cleans up after a SIGKILL), and mapped inputs.
PathSlots<256> gTemporaries;
InputSlots gInputs;

void writeAll(const char* s) {
    std::size_t n = std::strlen(s);
    while (n) {
        const ssize_t w = ::write(STDERR_FILENO, s, n);
        if (w <= 0) return;
        s += w, n -= std::size_t(w);
    }
}

extern "C" void inputVanished(int) {
    // Async-signal-safe only: fixed buffers, write(2), unlink(2), _exit(2).
    const char* name = gInputs.firstShown();
    writeAll("gltf-retime: error: ");
    writeAll(name ? name : "an input file");
    writeAll(": input changed while being read (the file shrank while it was mapped)\n");
    gTemporaries.forEach([](const char* p) { ::unlink(p); });
    ::_exit(4);
}

extern "C" void removeTemporariesAndDie(int sig) {
    gTemporaries.forEach([](const char* p) { ::unlink(p); });
    ::signal(sig, SIG_DFL);
    ::raise(sig);
}

const std::string kTag = ".gltf-retime-";
const char kMarkerHeader[] = "gltf-retime pending removals\n";

std::string randomHex() {
    std::uint64_t r = 0;
    std::size_t got = 0;
    while (got < sizeof r) {
        const ssize_t n = ::getrandom(reinterpret_cast<char*>(&r) + got, sizeof r - got, 0);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw OutputError(std::string("cannot draw a random name: ") + std::strerror(errno));
        got += std::size_t(n);
    }
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(r));
    return b;
}

std::string temporaryName(const std::string& destinationName) {
    std::string base = destinationName;
    if (base.size() > 180) base.resize(180);  // stay under NAME_MAX with the tag added
    return "." + base + kTag + std::to_string(::getpid()) + "-" + randomHex() + ".tmp";
}

// True when a process holds the advisory lock every temporary carries while it is written (OutputSet
// keeps it until the set is done), in this PID namespace or another (a container writing into the same
// folder), or on another NFS client (Linux emulates flock with the server's byte-range locks there).
// A temporary that cannot be opened to ask counts as held.
bool temporaryHeld(int dirFd, const std::string& name) {
    const int fd = ::openat(dirFd, name.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) return errno != ENOENT;
    const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
    ::close(fd);
    return held;
}

// The pid in a temporary's name, or 0 when the name is not one of ours.
long temporaryPid(const std::string& name) {
    if (!isToolTemporaryName(name)) return 0;
    const std::size_t tag = name.rfind(kTag);
    long pid = 0;
    for (std::size_t i = tag + kTag.size(); name[i] != '-'; ++i) pid = pid * 10 + (name[i] - '0');
    return pid;
}

bool isHex(const std::string& s, std::size_t from, std::size_t n) {
    if (s.size() < from + n) return false;
    for (std::size_t i = from; i < from + n; ++i)
        if (!std::isdigit(static_cast<unsigned char>(s[i])) && (s[i] < 'a' || s[i] > 'f')) return false;
    return true;
}

struct FdStream : std::ostream {
    explicit FdStream(int fd) : std::ostream(nullptr), buf(fd) { rdbuf(&buf); }
    FdStreamBuf buf;
};

// The folder `dir` opened for openat/renameat/fsync/flock.
int openDir(const fs::path& dir) {
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) throw OutputError("cannot open folder " + dir.string() + ": " + std::strerror(errno));
    return fd;
}

// `rel` below the folder `base`, made where missing, each component entered without following a
// symlink.
int openDirBeneath(const fs::path& base, const fs::path& rel) {
    Fd dir(openDir(base));
    for (const fs::path& part : rel) {
        const std::string name = part.string();
        if (name.empty() || name == ".") continue;
        if (name == "..") throw OutputError("'" + rel.string() + "' would climb out of " + base.string());
        if (::mkdirat(dir.fd, name.c_str(), 0777) != 0 && errno != EEXIST)
            throw OutputError("cannot make folder " + (base / rel).string() + ": " + std::strerror(errno));
        Fd next(::openat(dir.fd, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
        if (next.fd < 0)
            throw OutputError("'" + name + "' in " + (base / rel).string() +
                              (errno == ELOOP || errno == ENOTDIR
                                   ? " is a symlink or not a folder; the tool does not write through it"
                                   : std::string(": ") + std::strerror(errno)));
        std::swap(dir.fd, next.fd);
    }
    const int fd = dir.fd;
    dir.fd = -1;
    return fd;
}

// An exclusive flock(2) on a folder, held for the lifetime of the object.
class FolderLock {
public:
    explicit FolderLock(int dirFd, const fs::path& dir) {
        fd_ = ::openat(dirFd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (fd_ < 0) throw OutputError("cannot open folder " + dir.string() + ": " + std::strerror(errno));
        while (::flock(fd_, LOCK_EX) != 0) {
            if (errno == EINTR) continue;
            const int e = errno;
            ::close(fd_);
            throw OutputError("cannot lock folder " + dir.string() + ": " + std::strerror(e));
        }
    }
    ~FolderLock() { ::close(fd_); }  // closing releases the lock

private:
    int fd_ = -1;
};

// --- what may be removed ------------------------------------------------------------------------

std::string lowerExtension(const std::string& name) {
    const auto dot = name.rfind('.');
    std::string ext = dot == std::string::npos ? "" : name.substr(dot);
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

// True when the file `name` in the folder is a regular file whose XXH3-64 is the hex its name carries:
// a buffer the tool wrote, unchanged since.
bool contentMatchesName(int dirFd, const std::string& name) {
    Fd fd(::openat(dirFd, name.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
    if (fd.fd < 0) return false;
    struct stat st;
    if (::fstat(fd.fd, &st) != 0 || !S_ISREG(st.st_mode)) return false;
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    std::vector<char> buf(1 << 16);
    for (;;) {
        const ssize_t n = ::read(fd.fd, buf.data(), buf.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return false;
        if (n == 0) break;
        XXH3_64bits_update(&state, buf.data(), std::size_t(n));
    }
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(XXH3_64bits_digest(&state)));
    return name.compare(name.size() - 20, 16, hex) == 0;
}

// Every name a glTF in the folder could mean: each string anywhere in its JSON, as it is and
// percent-decoded, with its last path component. Conservative on purpose: a file any glTF might refer
// to stays. A glTF that cannot be read or parsed protects every candidate its bytes mention.
struct FolderReferences {
    std::set<std::string> names;
    std::vector<std::string> unparsed;  // raw bytes of glTFs that did not parse

    bool protects(const std::string& name) const {
        if (names.count(name)) return true;
        const std::string encoded = encodeUri(name);
        for (const std::string& text : unparsed)
            if (text.find(name) != std::string::npos || text.find(encoded) != std::string::npos) return true;
        return false;
    }
};

void addStrings(const Json& root, std::set<std::string>& names) {
    std::vector<const Json*> stack{&root};
    while (!stack.empty()) {
        const Json* j = stack.back();
        stack.pop_back();
        if (j->is_string()) {
            for (const std::string& s :
                 {j->get_ref<const std::string&>(), decodeUri(j->get_ref<const std::string&>())}) {
                names.insert(s);
                names.insert(fs::path(s).filename().string());
            }
        } else if (j->is_structured()) {
            if (j->is_object())
                for (auto& [k, v] : j->items()) stack.push_back(&v);
            else
                for (const Json& v : *j) stack.push_back(&v);
        }
    }
}

FolderReferences referencesIn(int dirFd) {
    FolderReferences refs;
    Fd listFd(::openat(dirFd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    DIR* d = listFd.fd >= 0 ? ::fdopendir(listFd.fd) : nullptr;
    if (!d) {
        refs.unparsed.push_back(std::string());  // unreadable folder: protect nothing less than all
        refs.names.insert("");
        return refs;
    }
    listFd.fd = -1;
    while (dirent* e = ::readdir(d)) {
        const std::string name = e->d_name;
        const std::string ext = lowerExtension(name);
        if (ext != ".gltf" && ext != ".glb" && ext != ".vrm" && ext != ".vrma") continue;
        Fd fd(::openat(::dirfd(d), name.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
        struct stat st;
        if (fd.fd < 0 || ::fstat(fd.fd, &st) != 0 || !S_ISREG(st.st_mode)) continue;
        std::string text;
        auto readRange = [&](std::uint64_t at, std::uint64_t n) {
            std::string s(std::size_t(n), '\0');
            std::size_t done = 0;
            while (done < n) {
                const ssize_t r = ::pread(fd.fd, s.data() + done, n - done, off_t(at + done));
                if (r < 0 && errno == EINTR) continue;
                if (r <= 0) break;
                done += std::size_t(r);
            }
            s.resize(done);
            return s;
        };
        const std::string head = readRange(0, 20);
        if (head.size() >= 20 && head.compare(0, 4, "glTF") == 0) {
            std::uint32_t len;
            std::memcpy(&len, head.data() + 12, 4);
            text = readRange(20, std::min<std::uint64_t>(len, std::uint64_t(st.st_size)));
        } else {
            text = readRange(0, std::uint64_t(st.st_size));
        }
        try {
            addStrings(parseJson(text), refs.names);
        } catch (const std::exception&) {
            refs.unparsed.push_back(std::move(text));
        }
    }
    ::closedir(d);
    return refs;
}

// Removes the candidates that are the tool's own buffer files and that no glTF in the folder names.
void removeUnreferenced(int dirFd, const std::vector<std::string>& candidates) {
    std::vector<std::string> left;
    for (const std::string& n : candidates)
        if (isToolBufferName(n) && std::find(left.begin(), left.end(), n) == left.end()) left.push_back(n);
    if (left.empty()) return;
    const FolderReferences refs = referencesIn(dirFd);
    for (const std::string& n : left)
        if (!refs.protects(n) && contentMatchesName(dirFd, n)) ::unlinkat(dirFd, n.c_str(), 0);
}

std::vector<std::string> markerNames(int dirFd, const std::string& marker) {
    std::vector<std::string> names;
    Fd fd(::openat(dirFd, marker.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
    struct stat st;
    if (fd.fd < 0 || ::fstat(fd.fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size > (1 << 20)) return names;
    std::string text(std::size_t(st.st_size), '\0');
    if (::pread(fd.fd, text.data(), text.size(), 0) != ssize_t(text.size())) return names;
    if (text.rfind(kMarkerHeader, 0) != 0) return names;
    std::size_t at = std::strlen(kMarkerHeader);
    while (at < text.size()) {
        std::size_t end = text.find('\n', at);
        if (end == std::string::npos) end = text.size();
        const std::string line = text.substr(at, end - at);
        if (!line.empty() && line.find('/') == std::string::npos) names.push_back(line);
        at = end + 1;
    }
    return names;
}

// Process-wide bookkeeping, under one mutex: folders already swept (and what they held then), and the
// removals waiting for the end of a DeferredRemovals.
struct Bookkeeping {
    std::mutex m;
    std::map<std::string, std::map<std::string, std::vector<std::string>>> toolBuffers;  // folder -> stem -> names
    int deferring = 0;
    struct Waiting {
        std::vector<std::string> candidates, markers;
    };
    std::map<std::string, Waiting> waiting;  // folder -> what to remove there
};

Bookkeeping& books() {
    static Bookkeeping* b = new Bookkeeping;  // never destroyed: used until exit from any thread
    return *b;
}

std::string folderKey(const fs::path& dir) {
    std::error_code ec;
    fs::path abs = fs::absolute(dir.empty() ? fs::path(".") : dir, ec);
    return (ec ? dir : abs).lexically_normal().string();
}

// Either removes now (under the folder lock the caller holds) or leaves it to the DeferredRemovals.
void removeOrDefer(int dirFd, const fs::path& dir, std::vector<std::string> candidates, const std::string& marker) {
    {
        std::lock_guard<std::mutex> g(books().m);
        if (books().deferring) {
            Bookkeeping::Waiting& w = books().waiting[folderKey(dir)];
            w.candidates.insert(w.candidates.end(), candidates.begin(), candidates.end());
            if (!marker.empty()) w.markers.push_back(marker);
            return;
        }
    }
    removeUnreferenced(dirFd, candidates);
    if (!marker.empty()) ::unlinkat(dirFd, marker.c_str(), 0);
}

// Once per folder and process: leftover temporaries of dead processes go (their markers' removals
// under the rule), and the tool's buffer files there are noted by stem.
void sweepOnce(int dirFd, const fs::path& dir) {
    const std::string key = folderKey(dir);
    {
        std::lock_guard<std::mutex> g(books().m);
        if (books().toolBuffers.count(key)) return;
        books().toolBuffers[key];
    }
    Fd listFd(::openat(dirFd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    DIR* d = listFd.fd >= 0 ? ::fdopendir(listFd.fd) : nullptr;
    if (!d) return;
    listFd.fd = -1;
    std::map<std::string, std::vector<std::string>> byStem;
    std::vector<std::string> stale;
    while (dirent* e = ::readdir(d)) {
        const std::string name = e->d_name;
        if (isToolBufferName(name)) byStem[name.substr(0, name.size() - 21)].push_back(name);
        const long pid = temporaryPid(name);
        if (pid <= 0 || pid == ::getpid()) continue;
        if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // that process may still be writing
        if (temporaryHeld(dirFd, name)) continue;                    // so is one that holds its lock
        stale.push_back(name);
    }
    ::closedir(d);
    {
        std::lock_guard<std::mutex> g(books().m);
        books().toolBuffers[key] = std::move(byStem);
    }
    for (const std::string& name : stale) {
        struct stat st;
        if (::fstatat(dirFd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode)) continue;
        const std::vector<std::string> names = markerNames(dirFd, name);
        if (!names.empty()) removeOrDefer(dirFd, dir, names, name);
        else ::unlinkat(dirFd, name.c_str(), 0);
    }
}

}  // namespace

bool isToolTemporaryName(const std::string& name) {
    // "." NAME ".gltf-retime-" PID "-" 16 hex ".tmp"
    if (name.size() < 1 + kTag.size() + 1 + 1 + 16 + 4 || name[0] != '.' ||
        name.compare(name.size() - 4, 4, ".tmp") != 0)
        return false;
    const std::size_t tag = name.rfind(kTag);
    if (tag == std::string::npos || tag == 0) return false;
    std::size_t i = tag + kTag.size(), digits = 0;
    while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i, ++digits;
    return digits >= 1 && digits <= 9 && i < name.size() && name[i] == '-' && i + 1 + 16 + 4 == name.size() &&
           isHex(name, i + 1, 16);
}

bool isToolBufferName(const std::string& name, const std::string& stem) {
    if (name.size() < 22 || name.compare(name.size() - 4, 4, ".bin") != 0 || name[name.size() - 21] != '.')
        return false;
    if (!isHex(name, name.size() - 20, 16)) return false;
    return stem.empty() ? true : name.size() == stem.size() + 21 && name.compare(0, stem.size(), stem) == 0;
}

std::string toolBufferName(const std::string& stem, std::uint64_t hash) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
    return stem + "." + hex + ".bin";
}

std::vector<std::string> toolBufferNamesIn(const fs::path& dir, const std::string& stem) {
    const std::string key = folderKey(dir);
    {
        std::lock_guard<std::mutex> g(books().m);
        auto it = books().toolBuffers.find(key);
        if (it != books().toolBuffers.end()) {
            auto s = it->second.find(stem);
            return s == it->second.end() ? std::vector<std::string>{} : s->second;
        }
    }
    Fd dirFd(openDir(dir));
    sweepOnce(dirFd.fd, dir);
    std::lock_guard<std::mutex> g(books().m);
    auto& stems = books().toolBuffers[key];
    auto s = stems.find(stem);
    return s == stems.end() ? std::vector<std::string>{} : s->second;
}

DeferredRemovals::DeferredRemovals() {
    std::lock_guard<std::mutex> g(books().m);
    ++books().deferring;
}

DeferredRemovals::~DeferredRemovals() {
    std::map<std::string, Bookkeeping::Waiting> waiting;
    {
        std::lock_guard<std::mutex> g(books().m);
        if (--books().deferring) return;
        waiting.swap(books().waiting);
    }
    for (auto& [dir, w] : waiting) {
        try {
            Fd dirFd(openDir(dir));
            FolderLock lock(dirFd.fd, dir);
            removeUnreferenced(dirFd.fd, w.candidates);
            for (const std::string& m : w.markers) ::unlinkat(dirFd.fd, m.c_str(), 0);
        } catch (const std::exception&) {
            // The folder went away or cannot be locked: its markers stay for the next run there.
        }
    }
}

void installTempFileCleanup() {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = removeTemporariesAndDie;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &sa, nullptr);
    sa.sa_handler = inputVanished;
    ::sigaction(SIGBUS, &sa, nullptr);
}

int watchInput(const fs::path& input) { return gInputs.claim(input); }

void unwatchInput(int slot) { gInputs.release(slot); }

std::string watchedInput() {
    const char* name = gInputs.firstPath();
    return name ? name : "";
}

std::size_t removeStaleTemporaries(const fs::path& dir) {
    Fd dirFd(openDir(dir));
    std::size_t removed = 0;
    DIR* d = ::fdopendir(::openat(dirFd.fd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (!d) return 0;
    std::vector<std::string> stale;
    while (dirent* e = ::readdir(d)) {
        const long pid = temporaryPid(e->d_name);
        if (pid > 0 && pid != ::getpid() && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH &&
            !temporaryHeld(dirFd.fd, e->d_name))
            stale.push_back(e->d_name);
    }
    ::closedir(d);
    FolderLock lock(dirFd.fd, dir);
    for (const std::string& name : stale) {
        struct stat st;
        if (::fstatat(dirFd.fd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode)) continue;
        const std::vector<std::string> names = markerNames(dirFd.fd, name);
        if (!names.empty()) removeUnreferenced(dirFd.fd, names);
        if (::unlinkat(dirFd.fd, name.c_str(), 0) == 0) ++removed;
    }
    return removed;
}

// --- the set ----------------------------------------------------------------------------------------

struct OutputSet::Pending {
    fs::path destination, dir;
    std::string name, temp;
    Fd dirFd, fd;
    Fd lock;  // the temporary's advisory lock, held from its creation until the set is done (temporaryHeld)
    int slot = -1;
    std::unique_ptr<FdStream> stream;

    ~Pending() {
        if (slot >= 0) gTemporaries.release(slot);
    }
};

OutputSet::OutputSet() = default;

OutputSet::~OutputSet() {
    for (auto& p : pending_) {
        p->stream.reset();
        if (p->fd.fd >= 0) ::close(p->fd.fd), p->fd.fd = -1;
        ::unlinkat(p->dirFd.fd, p->temp.c_str(), 0);
    }
}

std::ostream& OutputSet::create(const fs::path& destination, const fs::path* beneath) {
    auto p = std::make_unique<Pending>();
    p->destination = destination;
    p->dir = destination.parent_path();
    p->name = destination.filename().string();
    if (p->name.empty() || p->name == "." || p->name == "..")
        throw OutputError("'" + destination.string() + "' names no file");
    if (beneath) {
        const fs::path rel = p->dir.lexically_normal().lexically_relative(beneath->lexically_normal());
        if (rel.empty() || *rel.begin() == "..")
            throw OutputError(destination.string() + " would land outside " + beneath->string());
        p->dirFd.fd = openDirBeneath(*beneath, rel);
    } else {
        p->dirFd.fd = openDir(p->dir);
    }
    // Files of one set in one folder go through one descriptor of it, opened once: a folder swapped
    // (a symlink flipped) between two creates cannot split a .gltf from its buffer.
    for (const auto& q : pending_)
        if (q->dir == p->dir) {
            const int shared = ::fcntl(q->dirFd.fd, F_DUPFD_CLOEXEC, 0);
            if (shared >= 0) ::close(p->dirFd.fd), p->dirFd.fd = shared;
            break;
        }
    for (int attempt = 0; p->fd.fd < 0; ++attempt) {
        p->temp = temporaryName(p->name);
        p->fd.fd = ::openat(p->dirFd.fd, p->temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (p->fd.fd < 0 && (errno != EEXIST || attempt == 8))
            throw OutputError("cannot create " + (p->dir / p->temp).string() + ": " + std::strerror(errno));
    }
    // Locked through a descriptor of its own, which outlives the writing one (finish closes that).
    p->lock.fd = ::fcntl(p->fd.fd, F_DUPFD_CLOEXEC, 0);
    if (p->lock.fd < 0 || ::flock(p->lock.fd, LOCK_EX | LOCK_NB) != 0) {
        const int e = errno;
        ::unlinkat(p->dirFd.fd, p->temp.c_str(), 0);
        throw OutputError("cannot lock " + (p->dir / p->temp).string() + ": " + std::strerror(e));
    }
    p->slot = gTemporaries.claim(p->dir / p->temp);
    p->stream = std::make_unique<FdStream>(p->fd.fd);
    pending_.push_back(std::move(p));
    return *pending_.back()->stream;
}

void OutputSet::finish(std::ostream& out) {
    Pending* p = nullptr;
    for (auto& q : pending_)
        if (q->stream.get() == &out) p = q.get();
    if (!p) throw std::logic_error("OutputSet::finish of a stream it did not create");
    p->stream->flush();
    int e = p->stream->buf.error();
    if (!e && !*p->stream) e = EIO;
    if (!e && ::fsync(p->fd.fd) != 0) e = errno;
    if (::close(p->fd.fd) != 0 && !e) e = errno;
    p->fd.fd = -1;
    if (e == EFAULT) throw InputChanged("input changed while being read (the file shrank while it was mapped)");
    if (e) throw OutputError("write failed for " + (p->dir / p->temp).string() + ": " + std::strerror(e));
}

void OutputSet::write(const fs::path& destination, const void* data, std::size_t size) {
    std::ostream& out = create(destination);
    out.write(static_cast<const char*>(data), std::streamsize(size));
    finish(out);
}

void OutputSet::commit(const fs::path& primary, const std::function<std::vector<fs::path>()>& obsolete) {
    Pending* last = nullptr;
    for (auto& p : pending_)
        if (p->destination == primary) last = p.get();
    Fd primaryDir(last ? ::fcntl(last->dirFd.fd, F_DUPFD_CLOEXEC, 0) : openDir(primary.parent_path()));
    const fs::path dir = primary.parent_path();
    FolderLock lock(primaryDir.fd, dir);
    sweepOnce(primaryDir.fd, dir);
    std::vector<std::string> candidates;
    if (obsolete)
        for (const fs::path& f : obsolete()) {
            const std::string name = f.filename().string();
            if (isToolBufferName(name) &&
                samePath(f.parent_path().empty() ? fs::path(".") : f.parent_path(), dir.empty() ? fs::path(".") : dir))
                candidates.push_back(name);
        }
    std::string marker;
    if (!candidates.empty()) {
        // Not a signal-time temporary: a run stopped between the renames and the removal leaves it.
        std::string text = kMarkerHeader;
        for (const std::string& n : candidates) text += n + "\n";
        Fd fd;
        for (int attempt = 0; fd.fd < 0; ++attempt) {
            marker = temporaryName(primary.filename().string());
            fd.fd = ::openat(primaryDir.fd, marker.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
            if (fd.fd < 0 && (errno != EEXIST || attempt == 8))
                throw OutputError("cannot create " + (dir / marker).string() + ": " + std::strerror(errno));
        }
        if (::write(fd.fd, text.data(), text.size()) != ssize_t(text.size()) || ::fsync(fd.fd) != 0) {
            const int e = errno;
            ::unlinkat(primaryDir.fd, marker.c_str(), 0);
            throw OutputError("cannot write " + (dir / marker).string() + ": " + std::strerror(e ? e : EIO));
        }
    }
    auto renameOne = [&](Pending& p) {
        if (::renameat(p.dirFd.fd, p.temp.c_str(), p.dirFd.fd, p.name.c_str()) != 0) {
            const int e = errno;
            if (!marker.empty()) ::unlinkat(primaryDir.fd, marker.c_str(), 0);
            throw OutputError("cannot rename into " + p.destination.string() + ": " + std::strerror(e));
        }
        gTemporaries.release(p.slot);
        p.slot = -1;
        p.temp.clear();
        committed_.push_back(p.destination);
    };
    const std::size_t before = committed_.size();
    for (auto& p : pending_)
        if (p.get() != last) renameOne(*p);
    if (last) {
        renameOne(*last);
        std::rotate(committed_.begin() + std::ptrdiff_t(before), committed_.end() - 1,
                    committed_.end());  // primary first
    }
    // The renames reach the disk with their folders: "old or new" across a power cut too.
    std::set<std::pair<dev_t, ino_t>> synced;
    for (auto& p : pending_) {
        struct stat st;
        if (::fstat(p->dirFd.fd, &st) == 0 && synced.insert({st.st_dev, st.st_ino}).second) ::fsync(p->dirFd.fd);
    }
    pending_.clear();
    if (!candidates.empty()) removeOrDefer(primaryDir.fd, dir, candidates, marker);
}

}  // namespace retime
