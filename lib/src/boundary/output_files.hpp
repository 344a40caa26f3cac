#pragma once
// Files that appear together or not at all (internal), and the only code that creates, renames or
// removes files. Each file is written to a temporary beside its destination, created exclusively and
// never through a symlink under a name nobody can predict (".NAME.gltf-retime-PID-RANDOM.tmp"),
// fsync'd, and renamed into place by commit() with the primary file (the .gltf or .glb) last while an
// exclusive lock on the folder is held; the folder is fsync'd after. A killed process leaves only
// temporaries, which a later run removes once their process is gone; SIGINT, SIGTERM and SIGHUP
// remove them at once (installTempFileCleanup).
//
// What is ever removed: the run's own temporaries, and buffer files the tool itself wrote (named
// "<stem>.<16 hex>.bin" after the XXH3-64 of their bytes, which is checked) that no glTF in their
// folder names. Nothing else, whatever a file or a stale marker says.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace retime {

// An open file descriptor, closed when it goes.
struct Fd {
    int fd = -1;
    explicit Fd(int f = -1) : fd(f) {}
    Fd(Fd&& o) noexcept : fd(o.fd) { o.fd = -1; }
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

struct OutputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class OutputSet {
public:
    OutputSet();
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;
    ~OutputSet();  // removes the temporaries of an uncommitted set

    // A stream onto a fresh temporary for `destination`; close it with finish(). With `beneath`, the
    // destination must lie inside that folder and its folders are made (or entered) one at a time
    // without following a symlink, so that a name from a file cannot lead the write elsewhere.
    std::ostream& create(const std::filesystem::path& destination, const std::filesystem::path* beneath = nullptr);
    void finish(std::ostream& out);  // flushes, fsyncs and closes; throws OutputError
    // Writes bytes to a temporary for `destination` in one go.
    void write(const std::filesystem::path& destination, const void* data, std::size_t size);

    // Renames every file into place, `primary` (one of the destinations) last, under the folder lock.
    // `obsolete`, called under the lock before the renames, names files in the primary's folder that the
    // replaced set used (a .gltf's old buffer files). Those that are buffer files of the tool's own
    // (name and content agree) are removed once no glTF in the folder names them: at once, or when the
    // enclosing DeferredRemovals ends. The names are first written to a marker (a temporary of the
    // same pattern), so that a kill before the removal leaves them to the next run in the folder.
    void commit(const std::filesystem::path& primary,
                const std::function<std::vector<std::filesystem::path>()>& obsolete = {});

    // The destinations committed so far: each commit's primary first, then the files it committed with.
    const std::vector<std::filesystem::path>& committed() const { return committed_; }

private:
    struct Pending;
    std::vector<std::unique_ptr<Pending>> pending_;
    std::vector<std::filesystem::path> committed_;
};

// While one lives (a batch), removals that commits decide on wait until it ends, and are then done
// once per folder: the check that no glTF names a file reads each folder once, not once per file.
class DeferredRemovals {
public:
    DeferredRemovals();
    ~DeferredRemovals();
    DeferredRemovals(const DeferredRemovals&) = delete;
    DeferredRemovals& operator=(const DeferredRemovals&) = delete;
};

// The name pattern of the tool's temporaries and markers (".NAME.gltf-retime-PID-HEX.tmp").
bool isToolTemporaryName(const std::string& name);
// "<stem>.<16 lowercase hex>.bin": a buffer file name of the tool's (not yet a check of its content).
bool isToolBufferName(const std::string& name, const std::string& stem = "");
// The file name of a buffer of these bytes written for the output stem (XXH3-64 of the bytes).
std::string toolBufferName(const std::string& stem, std::uint64_t contentHash);
// Names of the tool's buffer files for `stem` in `dir` as the folder was when this process first
// committed there (left behind by a run that was killed between renames).
std::vector<std::string> toolBufferNamesIn(const std::filesystem::path& dir, const std::string& stem);

// Removes leftover temporaries in `dir` whose process no longer runs (finishing their pending removals
// under the rule above). Returns how many.
std::size_t removeStaleTemporaries(const std::filesystem::path& dir);

// A name that exists and is no regular file (a character device, a FIFO, a socket, a folder, a symlink
// to one), or that leads through a descriptor's name (/proc/self/fd/1, /dev/stdout): it stands for a
// stream, which is written, never replaced; its stat. Nothing for a new name (or a dangling symlink) or
// a regular file, which are replaced atomically (a symlink to a regular file is replaced itself, its
// target untouched). The one rule for every output a user names: reports, pages, tables, glTF files.
std::optional<struct stat> streamTarget(const std::filesystem::path& path);
// Writes all of `data` to such a stream. A FIFO is opened without waiting for a reader (none: "is a
// FIFO that nothing reads", at once); a regular file reached through a descriptor's name is appended to.
// A folder, a socket or a block device is refused. Throws OutputError.
void writeStream(const std::filesystem::path& path, const struct stat& st, const void* data, std::size_t size);

// Opens such a stream for writing (a FIFO without waiting for a reader; a regular file reached through a
// descriptor's name for appending). Throws OutputError.
Fd openStream(const std::filesystem::path& path, const struct stat& st);

// Inputs that are mapped, for the SIGBUS handler's message: watchInput returns a slot (-1 when none is
// free), unwatchInput(-1) does nothing.
int watchInput(const std::filesystem::path& input);
void unwatchInput(int slot);
// A mapped input, for messages ("" when none): a write that fails with EFAULT read from a page that
// vanished, which only a mapped input can make happen.
std::string watchedInput();

// The output could not be written because an input changed under the run (see watchedInput).
struct InputChanged : OutputError {
    using OutputError::OutputError;
};

}  // namespace retime
