#pragma once
// Files that appear together or not at all (internal). Each file is written under a temporary name
// beside its destination (".NAME.gltf-retime-PID-N.tmp"), and commit() renames them into place with the
// primary file (the .gltf or .glb) last, while holding an exclusive lock on the folder so that
// concurrent writers of the same folder commit one after the other. A killed process leaves only
// temporaries, which a later commit in that folder removes once their process is gone; SIGINT, SIGTERM
// and SIGHUP remove them at once (installTempFileCleanup).
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace retime {

struct OutputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class OutputSet {
public:
    OutputSet() = default;
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;
    ~OutputSet();  // removes the temporaries of an uncommitted set

    // A stream onto a fresh temporary file for `destination`; close it with finish().
    std::ofstream create(const std::filesystem::path& destination);
    void finish(std::ofstream& out);
    // Writes bytes to a temporary for `destination` in one go.
    void write(const std::filesystem::path& destination, const void* data, std::size_t size);

    // Renames every file into place, `primary` (one of the destinations) last, under the folder lock.
    // `obsolete`, called under the lock before the renames, names files in the primary's folder that the
    // replaced set used (a .gltf's old buffer files): after the renames each is removed unless a .gltf
    // in the folder still names it. The list is first written to a marker temporary, so that a kill
    // before the removal leaves it to the next run in the folder, which applies the same rule.
    void commit(const std::filesystem::path& primary,
                const std::function<std::vector<std::filesystem::path>()>& obsolete = {});

private:
    struct Pending {
        std::filesystem::path temp, destination;
        int slot;
    };
    std::vector<Pending> pending_;
};

// Removes leftover temporaries in `dir` whose process no longer runs (finishing their pending removals).
// Returns how many.
std::size_t removeStaleTemporaries(const std::filesystem::path& dir);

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

// True when a .gltf in `file`'s folder names it (by file name in its text: conservative).
bool namedByAGltf(const std::filesystem::path& file);

}  // namespace retime
