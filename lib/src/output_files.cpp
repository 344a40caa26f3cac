#include "output_files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>

#include "retime/error.hpp"
#include "retime/gltf_write.hpp"
#include "uri.hpp"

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

    int claim(const fs::path& p) {
        const std::string s = p.string();
        if (s.size() >= PATH_MAX) return -1;
        for (int i = 0; i < N; ++i) {
            int expected = 0;
            if (state[i].compare_exchange_strong(expected, 1)) {
                std::memcpy(paths[i], s.c_str(), s.size() + 1);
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
    // The first held path, or null.
    const char* first() {
        for (int i = 0; i < N; ++i)
            if (state[i].load() == 2) return paths[i];
        return nullptr;
    }
};

// Live temporaries (removed on a signal; the next run cleans up after a SIGKILL), and mapped inputs
// (named when SIGBUS says one was truncated under us).
PathSlots<256> gTemporaries;
PathSlots<64> gInputs;

int claimSlot(const fs::path& p) { return gTemporaries.claim(p); }
void releaseSlot(int slot) { gTemporaries.release(slot); }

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
    const char* name = gInputs.first();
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

fs::path temporaryFor(const fs::path& destination) {
    static std::atomic<unsigned> counter{0};
    std::string base = destination.filename().string();
    if (base.size() > 180) base.resize(180);  // stay under NAME_MAX with the tag added
    return destination.parent_path() /
           ("." + base + kTag + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".tmp");
}

// The pid in a temporary's name, or 0 when the name is not one of ours.
long temporaryPid(const std::string& name) {
    if (name.size() < kTag.size() + 6 || name[0] != '.' || name.compare(name.size() - 4, 4, ".tmp") != 0) return 0;
    const std::size_t tag = name.rfind(kTag);
    if (tag == std::string::npos) return 0;
    std::size_t i = tag + kTag.size();
    long pid = 0;
    std::size_t digits = 0;
    for (; i < name.size() && std::isdigit(static_cast<unsigned char>(name[i])); ++i, ++digits) pid = pid * 10 + (name[i] - '0');
    if (!digits || i >= name.size() || name[i] != '-' || digits > 9) return 0;
    for (++i; i < name.size() - 4; ++i)
        if (!std::isdigit(static_cast<unsigned char>(name[i]))) return 0;
    return pid;
}

// An exclusive flock(2) on a folder, held for the lifetime of the object.
class FolderLock {
public:
    explicit FolderLock(const fs::path& dir) {
        fd_ = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (fd_ < 0) throw OutputError("cannot open folder " + dir.string() + ": " + std::strerror(errno));
        while (::flock(fd_, LOCK_EX) != 0) {
            if (errno == EINTR) continue;
            int e = errno;
            ::close(fd_);
            throw OutputError("cannot lock folder " + dir.string() + ": " + std::strerror(e));
        }
    }
    ~FolderLock() { ::close(fd_); }  // closing releases the lock

private:
    int fd_ = -1;
};

const char kMarkerHeader[] = "gltf-retime pending removals\n";


void removeUnreferenced(const std::vector<fs::path>& files) {
    for (const fs::path& f : files) {
        std::error_code ec;
        if (fs::is_regular_file(f, ec) && !namedByAGltf(f)) fs::remove(f, ec);
    }
}

// A stale marker: its pending removals, under the same rule; false when `p` is not a marker.
bool finishMarker(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::string line;
    if (!std::getline(in, line) || line + "\n" != kMarkerHeader) return false;
    std::vector<fs::path> files;
    while (std::getline(in, line))
        if (!line.empty() && line.find('/') == std::string::npos) files.push_back(p.parent_path() / line);
    removeUnreferenced(files);
    return true;
}

}  // namespace

bool namedByAGltf(const fs::path& file) {
    const std::string name = file.filename().string(), encoded = encodeUri(name);
    std::error_code ec;
    const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
        std::string ext = it->path().extension().string();
        for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
        if (ext != ".gltf") continue;
        std::ifstream in(it->path(), std::ios::binary);
        std::string text((std::istreambuf_iterator<char>(in)), {});
        if (text.find(name) != std::string::npos || text.find(encoded) != std::string::npos) return true;
    }
    return false;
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
    const char* name = gInputs.first();
    return name ? name : "";
}

std::size_t removeStaleTemporaries(const fs::path& dir) {
    std::size_t removed = 0;
    std::error_code ec;
    for (auto it = fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
        const long pid = temporaryPid(it->path().filename().string());
        if (pid <= 0 || pid == ::getpid()) continue;
        if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // that process may still be writing
        std::error_code rec;
        if (!it->is_regular_file(rec)) continue;
        finishMarker(it->path());
        if (fs::remove(it->path(), rec)) ++removed;
    }
    return removed;
}

OutputSet::~OutputSet() {
    for (Pending& p : pending_) {
        std::error_code ec;
        fs::remove(p.temp, ec);
        releaseSlot(p.slot);
    }
}

std::ofstream OutputSet::create(const fs::path& destination) {
    fs::path temp = temporaryFor(destination);
    pending_.push_back({temp, destination, claimSlot(temp)});
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError("cannot create " + temp.string() + ": " + std::strerror(errno));
    return out;
}

void OutputSet::finish(std::ofstream& out) {
    // A stream that failed earlier made no system call since: errno still says why.
    int e = out ? 0 : errno;
    out.flush();
    if (!e && !out) e = errno;
    out.close();
    if (!e && !out) e = errno;
    if (!out) {
        if (e == EFAULT) throw InputChanged("input changed while being read (the file shrank while it was mapped)");
        throw OutputError("write failed for " + pending_.back().temp.string() + ": " + std::strerror(e ? e : EIO));
    }
}

void OutputSet::write(const fs::path& destination, const void* data, std::size_t size) {
    std::ofstream out = create(destination);
    out.write(static_cast<const char*>(data), std::streamsize(size));
    finish(out);
}

void OutputSet::commit(const fs::path& primary, const std::function<std::vector<fs::path>()>& obsolete) {
    const fs::path dir = primary.parent_path();
    FolderLock lock(dir);
    std::vector<fs::path> old = obsolete ? obsolete() : std::vector<fs::path>{};
    fs::path marker;
    int markerSlot = -1;
    if (!old.empty()) {
        marker = temporaryFor(primary);
        markerSlot = claimSlot(marker);
        std::ofstream m(marker, std::ios::binary | std::ios::trunc);
        m << kMarkerHeader;
        for (const fs::path& f : old) m << f.filename().string() << "\n";
        m.close();
        if (!m) {
            std::error_code ec;
            fs::remove(marker, ec);
            releaseSlot(markerSlot);
            throw OutputError("cannot write " + marker.string() + ": " + std::strerror(errno));
        }
    }
    auto renameOne = [](Pending& p) {
        std::error_code ec;
        fs::rename(p.temp, p.destination, ec);
        if (ec) throw OutputError("cannot rename into " + p.destination.string() + ": " + ec.message());
        releaseSlot(p.slot);
        p.slot = -1;
    };
    try {
        Pending* last = nullptr;
        for (Pending& p : pending_) {
            if (p.destination == primary) last = &p;
            else renameOne(p);
        }
        if (last) renameOne(*last);
    } catch (...) {
        std::error_code ec;
        if (!marker.empty()) fs::remove(marker, ec), releaseSlot(markerSlot);
        throw;
    }
    pending_.clear();
    if (!marker.empty()) {
        removeUnreferenced(old);
        std::error_code ec;
        fs::remove(marker, ec);
        releaseSlot(markerSlot);
    }
    removeStaleTemporaries(dir);
}

void writeFileAtomically(const fs::path& path, const void* data, std::size_t size) {
    try {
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

}  // namespace retime
