// Report, manifest, page, plot and table paths that name no regular file: a device, a FIFO, a symlink to
// one or to /proc/self/fd/N is a stream, written and never replaced.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <span>
#include <sstream>
#include <thread>

#include "boundary/output_files.hpp"
#include "retime/batch.hpp"
#include "retime/document.hpp"
#include "support.hpp"

using namespace support;

namespace {

bool isFifo(const fs::path& p) {
    struct stat st;
    return ::lstat(p.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

}  // namespace

TEST(OutputPaths, AReportIntoAFifoIsStreamedToItsReaderAndTheFifoStays) {
    const fs::path dir = freshDir("output-paths-fifo");
    const fs::path fifo = dir / "report.fifo";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    std::string received;
    std::thread reader([&] { received = slurp(fifo); });
    const ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "out.glb").string(),
                               "--fps", "24", "-q", "--report", fifo.string()});
    reader.join();
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(isFifo(fifo)) << "the FIFO was replaced";
    const retime::Json j = retime::Json::parse(received);
    EXPECT_EQ(j["files"].size(), 1u);
    // Every leftover of the run is gone: no temporary beside the FIFO.
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(OutputPaths, AFifoWithoutAReaderIsAnOutputErrorNotAHang) {
    const fs::path dir = freshDir("output-paths-fifo-alone");
    const fs::path fifo = dir / "manifest.fifo";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const ToolRun r = runToolWithin(60, {"resample", (samplesDir() / "arm.gltf").string(), "-o",
                                         (dir / "out.glb").string(), "--fps", "24", "-q", "--manifest", fifo.string()});
    EXPECT_EQ(r.exitCode, 5) << r.err;
    EXPECT_NE(r.err.find("nothing reads"), std::string::npos) << r.err;
    EXPECT_TRUE(isFifo(fifo));
}

TEST(OutputPaths, DevNullAndASymlinkToProcSelfFdAreWrittenNotReplaced) {
    const fs::path dir = freshDir("output-paths-devices");
    // /dev/null is a character device before and after (run as root, replacing it would break the system).
    struct stat before;
    ASSERT_EQ(::stat("/dev/null", &before), 0);
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a.glb").string(), "--fps",
                         "24", "-q", "--report", "/dev/null", "--report-html", "/dev/null"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    struct stat after;
    ASSERT_EQ(::stat("/dev/null", &after), 0);
    EXPECT_TRUE(S_ISCHR(after.st_mode));
    EXPECT_EQ(before.st_rdev, after.st_rdev);
    // A symlink to the process's standard output: the report arrives there, and the link stays a link.
    const fs::path link = dir / "to-stdout.json";
    fs::create_symlink("/proc/self/fd/1", link);
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "b.glb").string(), "--fps", "24", "-q",
                 "--report", link.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_EQ(retime::Json::parse(r.out)["files"].size(), 1u) << r.out;
    // A table and a plot too.
    const fs::path tableLink = dir / "to-stdout.csv";
    fs::create_symlink("/proc/self/fd/1", tableLink);
    r = runTool({"tracks", "export", (samplesDir() / "arm.gltf").string(), "-o", tableLink.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("time,animation,node"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::is_symlink(tableLink));
}

TEST(OutputPaths, ADirectoryOrSocketIsRefusedAndARegularFileStillReplacedAtomically) {
    const fs::path dir = freshDir("output-paths-refused");
    fs::create_directories(dir / "a-dir.csv");
    ToolRun r = runTool({"tracks", "export", (samplesDir() / "arm.gltf").string(), "-o", (dir / "a-dir.csv").string()});
    EXPECT_EQ(r.exitCode, 5);
    EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_directory(dir / "a-dir.csv"));
    // A regular file behind a symlink elsewhere keeps today's rule: the name is replaced, the target untouched.
    const fs::path target = dir / "target.csv";
    { std::ofstream(target) << "old"; }
    const fs::path link = dir / "link.csv";
    fs::create_symlink(target, link);
    r = runTool({"tracks", "export", (samplesDir() / "arm.gltf").string(), "-o", link.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(slurp(target), "old");
    EXPECT_FALSE(fs::is_symlink(link));
    EXPECT_NE(slurp(link).find("time,animation,node"), std::string::npos);
}

// A run in another PID namespace (a container, or a host sharing the folder) writes a temporary whose PID
// means nothing here: the sweep leaves it while its writer holds the temporary's lock, and removes it once
// nobody does.
TEST(OutputPaths, TheStaleTemporarySweepLeavesATemporaryItsWriterStillHolds) {
    const fs::path dir = freshDir("output-paths-sweep");
    fs::create_directories(dir / "out");
    const fs::path temp = dir / "out" / ".hero.glb.gltf-retime-999999999-0123456789abcdef.tmp";  // no such PID here
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "out" / "a.glb").string(),
                         "--fps", "24", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(temp)) << "a live writer's temporary was swept";
    ::close(fd);  // the writer is gone
    r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", (dir / "out" / "b.glb").string(), "--fps",
                 "24", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_FALSE(fs::exists(temp)) << "a dead writer's temporary was left";
}

// A symlink planted inside -o after the batch was planned (here: before the write) is refused, never
// followed: the output's folders are entered beneath -o without following links.
TEST(OutputPaths, ASymlinkPlantedInsideTheOutputFolderIsRefusedNotFollowed) {
    const fs::path dir = freshDir("output-paths-planted");
    fs::create_directories(dir / "in" / "b");
    fs::copy_file(samplesDir() / "multi_clip.glb", dir / "in" / "b" / "clip.glb");
    fs::create_directories(dir / "victim");
    fs::create_directories(dir / "out");
    const std::vector<retime::BatchItem> items = retime::planBatch({dir / "in"}, dir / "out", false, std::nullopt);
    ASSERT_EQ(items.size(), 1u);
    EXPECT_EQ(items[0].root, dir / "out");
    fs::create_directory_symlink(dir / "victim", dir / "out" / "b");  // planted between planning and writing
    const std::vector<retime::ItemResult> results =
        retime::runBatch(items, retime::JobOptions{}, {.jobs = 1, .keepGoing = true});
    ASSERT_EQ(results.size(), 1u);
    ASSERT_TRUE(results[0].error.has_value());
    EXPECT_EQ(results[0].error->code, retime::ExitCode::OutputFailed);
    EXPECT_NE(std::string(results[0].error->what()).find("symlink"), std::string::npos) << results[0].error->what();
    EXPECT_TRUE(fs::is_empty(dir / "victim"));
}

// The files of one output set that share a folder are written through one descriptor of it: a folder
// swapped between writing the buffer and the .gltf cannot split them.
TEST(OutputPaths, AFolderFlippedBetweenTwoFilesOfASetCannotSplitThem) {
    const fs::path dir = freshDir("output-paths-flip");
    fs::create_directories(dir / "a");
    fs::create_directories(dir / "b");
    fs::create_directory_symlink(dir / "a", dir / "out");
    retime::OutputSet set;
    set.write(dir / "out" / "x.bin", "bin", 3);
    fs::remove(dir / "out");
    fs::create_directory_symlink(dir / "b", dir / "out");  // flipped
    set.write(dir / "out" / "x.gltf", "{}", 2);
    set.commit(dir / "out" / "x.gltf");
    EXPECT_TRUE(fs::exists(dir / "a" / "x.bin"));
    EXPECT_TRUE(fs::exists(dir / "a" / "x.gltf"));
    EXPECT_FALSE(fs::exists(dir / "b" / "x.gltf"));
}

namespace {

// What a FIFO receives while `run` runs, read on a thread. The test holds a writing end of its own until
// `run` returns, so that the read neither sees the end early nor hangs when the tool never opens the
// FIFO (it replaced it instead): the bytes are then simply empty.
std::string receivedThrough(const fs::path& fifo, const std::function<void()>& run) {
    const int readEnd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    const int heldOpen = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (readEnd < 0 || heldOpen < 0) return "cannot open the FIFO";
    ::fcntl(readEnd, F_SETFL, ::fcntl(readEnd, F_GETFL) & ~O_NONBLOCK);
    std::string received;
    std::thread reader([&] {
        char chunk[65536];
        for (ssize_t n; (n = ::read(readEnd, chunk, sizeof chunk)) != 0;)
            if (n > 0) received.append(chunk, std::size_t(n));
            else if (errno != EINTR) break;
    });
    run();
    ::close(heldOpen);
    reader.join();
    ::close(readEnd);
    return received;
}

}  // namespace

// -o naming a FIFO, a device or a symlink to one follows the rule of report paths: the glTF is written
// into the stream, whole and self-contained (what `-o -` writes), and the name is never replaced.
TEST(OutputPaths, AGltfOutputIntoAFifoIsStreamedAndTheFifoStays) {
    const fs::path dir = freshDir("output-paths-gltf-fifo");
    const fs::path glbFifo = dir / "out.glb", gltfFifo = dir / "out.gltf";
    ASSERT_EQ(::mkfifo(glbFifo.c_str(), 0600), 0);
    ASSERT_EQ(::mkfifo(gltfFifo.c_str(), 0600), 0);
    ToolRun r;
    const std::string glb = receivedThrough(glbFifo, [&] {
        r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", glbFifo.string(), "--fps", "24", "-q"});
    });
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(isFifo(glbFifo)) << "the FIFO was replaced";
    ASSERT_GE(glb.size(), 4u);
    EXPECT_EQ(glb.substr(0, 4), "glTF");
    const retime::Document fromGlb = retime::readDocument(std::as_bytes(std::span(glb.data(), glb.size())));
    EXPECT_EQ(fromGlb.json["images"][0].count("bufferView"), 1u);  // embedded
    // A .gltf into a stream cannot have files beside it: its buffer and images are data: URIs.
    const std::string gltf = receivedThrough(gltfFifo, [&] {
        r = runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", gltfFifo.string(), "-q"});
    });
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(isFifo(gltfFifo)) << "the FIFO was replaced";
    const retime::Json j = retime::Json::parse(gltf.empty() ? std::string("null") : gltf);
    ASSERT_TRUE(j.is_object()) << gltf.substr(0, 200);
    EXPECT_EQ(j["buffers"][0]["uri"].get<std::string>().rfind("data:", 0), 0u);
    EXPECT_EQ(j["images"][0]["uri"].get<std::string>().rfind("data:image/png;base64,", 0), 0u);
    // Nothing else appeared beside them: no buffer file, no temporary.
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_TRUE(e.path() == glbFifo || e.path() == gltfFifo) << e.path();
}

TEST(OutputPaths, AGltfOutputThroughASymlinkToDevNullIsWrittenNotReplaced) {
    const fs::path dir = freshDir("output-paths-gltf-devnull");
    const fs::path link = dir / "discard.glb";
    fs::create_symlink("/dev/null", link);
    struct stat before;
    ASSERT_EQ(::stat("/dev/null", &before), 0);
    ToolRun r = runTool({"resample", (samplesDir() / "arm.gltf").string(), "-o", link.string(), "--fps", "24", "-q"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(link)) << "the symlink was replaced";
    struct stat after;
    ASSERT_EQ(::stat("/dev/null", &after), 0);
    EXPECT_TRUE(S_ISCHR(after.st_mode));
    EXPECT_EQ(before.st_rdev, after.st_rdev);
    // A FIFO nothing reads: exit 5 at once, not a hang, the FIFO left as it was.
    const fs::path fifo = dir / "lonely.glb";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    r = runToolWithin(60, {"convert", (samplesDir() / "arm.gltf").string(), "-o", fifo.string()});
    EXPECT_EQ(r.exitCode, 5) << r.err;
    EXPECT_NE(r.err.find(fifo.string() + ": is a FIFO that nothing reads; start its reader first"), std::string::npos)
        << r.err;
    EXPECT_TRUE(isFifo(fifo));
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_TRUE(e.path() == link || e.path() == fifo) << e.path();
}
