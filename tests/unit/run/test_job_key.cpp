// The manifest key: every option that can change what a run writes or reports changes the key, so that
// --skip-unchanged never skips a file whose options changed.
#include <gtest/gtest.h>

#include <functional>

#include "retime/manifest.hpp"

using namespace retime;

TEST(JobKey, EveryOptionThatShapesTheOutputChangesTheKey) {
    const JobOptions base;
    const Json key = jobKey(base);
    const std::vector<std::pair<const char*, std::function<void(JobOptions&)>>> changes = {
        {"retime", [](JobOptions& o) { o.retime = true; }},
        {"rate",
         [](JobOptions& o) {
             o.timing.rate = FrameRate{30, 1};
         }},
        {"rate ratio",
         [](JobOptions& o) {
             o.timing.rate = FrameRate{30000, 1001};
         }},
        {"speed", [](JobOptions& o) { o.timing.speed = 2.0; }},
        {"duration", [](JobOptions& o) { o.timing.duration = 3.0; }},
        {"trimStart", [](JobOptions& o) { o.timing.trimStart = 0.5; }},
        {"trimEnd", [](JobOptions& o) { o.timing.trimEnd = 0.5; }},
        {"keepTrimTimes", [](JobOptions& o) { o.timing.keepTrimTimes = true; }},
        {"animations", [](JobOptions& o) { o.animations = {"walk"}; }},
        {"measure", [](JobOptions& o) { o.measure = false; }},
        {"maxErrorDegrees", [](JobOptions& o) { o.maxErrorDegrees = 1.0; }},
        {"maxVertexError", [](JobOptions& o) { o.maxVertexError = 0.01; }},
        {"maxVertexRelative", [](JobOptions& o) { o.maxVertexRelative = true; }},
        {"inPlace", [](JobOptions& o) { o.inPlace = true; }},
        {"allowRoots", [](JobOptions& o) { o.read.allowRoots = {"/textures"}; }},
        {"maxResourceBytes", [](JobOptions& o) { o.read.maxResourceBytes = 1024; }},
        {"embedResources", [](JobOptions& o) { o.write.embedResources = true; }},
        {"outputFormat", [](JobOptions& o) { o.write.format = FileFormat::Gltf; }},
        {"reduce", [](JobOptions& o) { o.reduce.enabled = true; }},
        {"rotationTolerance", [](JobOptions& o) { o.reduce.tolerances.rotationDegrees = 0.1; }},
        {"translationTolerance", [](JobOptions& o) { o.reduce.given.translation = true; }},
        {"translationTolerance value",
         [](JobOptions& o) { o.reduce.given.translation = true, o.reduce.tolerances.translation = 0.5; }},
        {"rotationTolerance given", [](JobOptions& o) { o.reduce.given.rotation = true; }},
        {"scaleTolerance given", [](JobOptions& o) { o.reduce.given.scale = true; }},
        {"weightsTolerance given", [](JobOptions& o) { o.reduce.given.weights = true; }},
        {"scaleTolerance", [](JobOptions& o) { o.reduce.tolerances.scale = 0.1; }},
        {"weightsTolerance", [](JobOptions& o) { o.reduce.tolerances.weights = 0.1; }},
        {"vertexTolerance", [](JobOptions& o) { o.reduce.vertexTolerance = 0.001; }},
        {"vertexRelative", [](JobOptions& o) { o.reduce.vertexRelative = true; }},
        {"dropRestChannels", [](JobOptions& o) { o.reduce.dropRestChannels = true; }},
        {"quantizeBits", [](JobOptions& o) { o.reduce.quantizeBits = 16; }},
        {"compression", [](JobOptions& o) { o.reduce.compression = Compression::Meshopt; }},
        {"repair", [](JobOptions& o) { o.repair = true; }},
        {"maxKeys", [](JobOptions& o) { o.maxKeys = 1000; }},
        {"keepLayout", [](JobOptions& o) { o.write.keepLayout = true; }},
    };
    std::vector<Json> keys{key};
    for (const auto& [name, change] : changes) {
        JobOptions o = base;
        change(o);
        const Json k = jobKey(o);
        for (const Json& other : keys) EXPECT_NE(k, other) << name << " gives a key another option gives";
        keys.push_back(k);
    }
    // What cannot change a file's result leaves the key alone.
    JobOptions o = base;
    o.threads = 8;
    o.write.claims = std::make_shared<OutputClaims>();
    o.write.replacesSource = true;
    EXPECT_EQ(jobKey(o), key);
}
