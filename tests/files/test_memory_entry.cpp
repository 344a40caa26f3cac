// The in-memory entry (retime/retime.hpp): bytes in, a run on the document, bytes out — the same bytes
// and figures as processFile on paths.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "retime/retime.hpp"
#include "support.hpp"

using namespace support;

namespace {

std::vector<std::byte> bytesOf(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto* b = reinterpret_cast<const std::byte*>(s.data());
    return std::vector<std::byte>(b, b + s.size());
}

retime::JobOptions at24() {
    retime::JobOptions job;
    job.retime = true;
    job.timing.rate = retime::parseFrameRate("24");
    return job;
}

}  // namespace

TEST(MemoryEntry, BytesInAndOutAreWhatProcessFileWrites) {
    const fs::path dir = freshDir("memory-entry");
    for (const char* name : {"draco_arm.glb", "multi_clip.glb", "strided.glb"}) {
        const fs::path out = dir / (std::string("path-") + name);
        const retime::FileReport onDisk = retime::processFile(samplesDir() / name, out, at24());
        retime::Document doc = retime::readDocument(bytesOf(samplesDir() / name));
        const retime::FileReport inMemory = retime::run(doc, at24());
        EXPECT_EQ(retime::writeGlb(doc), bytesOf(out)) << name;
        EXPECT_FALSE(inMemory.written);
        EXPECT_EQ(inMemory.input, "<memory>");
        // The same figures, channel by channel, and the totals are their maxima.
        ASSERT_EQ(inMemory.animations.size(), onDisk.animations.size()) << name;
        double worst = 0;
        std::size_t keysOut = 0;
        for (std::size_t a = 0; a < onDisk.animations.size(); ++a)
            for (std::size_t c = 0; c < onDisk.animations[a].channels.size(); ++c) {
                const auto& x = onDisk.animations[a].channels[c];
                const auto& y = inMemory.animations[a].channels[c];
                ASSERT_EQ(x.deviation.has_value(), y.deviation.has_value());
                if (x.deviation) EXPECT_EQ(x.deviation->max, y.deviation->max) << name;
                if (x.deviation && std::string(x.unit()) == "degrees") worst = std::max(worst, x.deviation->max);
                keysOut += x.keysOut;
            }
        EXPECT_EQ(inMemory.totals().maxRotationDegrees, worst) << name;
        EXPECT_EQ(inMemory.totals().keysOut, keysOut) << name;
        EXPECT_EQ(inMemory.totals().animationBytesOut, onDisk.animationBytesOut) << name;
    }
}

TEST(MemoryEntry, ASelfContainedGltfReadsFromBytes) {
    const fs::path dir = freshDir("memory-entry-gltf");
    const fs::path embedded = dir / "arm.gltf";
    ASSERT_EQ(
        runTool({"convert", (samplesDir() / "arm.gltf").string(), "-o", embedded.string(), "--embed-resources", "-q"})
            .exitCode,
        0);
    retime::Document doc = retime::readDocument(bytesOf(embedded));
    const retime::FileReport r = retime::run(doc, at24());
    const fs::path out = dir / "arm.glb";
    retime::processFile(embedded, out, at24());
    EXPECT_EQ(retime::writeGlb(doc), bytesOf(out));
    EXPECT_GT(r.totals().maxRotationDegrees, 0.0);
    EXPECT_TRUE(r.totals().maxVertexDeviation.has_value());
}

TEST(MemoryEntry, BadBytesAndGatesAreErrorsAboutMemory) {
    const std::string junk = "glTF\x02\0\0\0garbage";
    const auto* b = reinterpret_cast<const std::byte*>(junk.data());
    try {
        retime::readDocument(std::vector<std::byte>(b, b + junk.size()));
        FAIL() << "junk was read";
    } catch (const retime::Error& e) {
        EXPECT_EQ(e.code, retime::ExitCode::BadInput);
        EXPECT_EQ(e.path, "<memory>");
    }
    // A gate leaves the document as it was read.
    const std::vector<std::byte> source = bytesOf(samplesDir() / "multi_clip.glb");
    retime::Document doc = retime::readDocument(source);
    const std::vector<std::byte> asRead = retime::writeGlb(doc);
    retime::JobOptions job = at24();
    job.maxErrorDegrees = 1e-9;
    EXPECT_THROW(retime::run(doc, job), retime::GateError);
    EXPECT_EQ(retime::writeGlb(doc), asRead);
}
