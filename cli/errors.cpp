// How the library's errors reach a person at a terminal: one line each, the library's names of options
// (`maxErrorDegrees`, written in backticks) turned into the flags that set them, and the exit code the
// error's kind says.
#include <cstdio>
#include <map>

#include "retime/format.hpp"

#include "commands.hpp"

namespace cli {

namespace {

// JobOptions (and the other option structs) field names as the library's messages spell them, and the
// command-line flag that sets each.
const std::map<std::string, std::string>& flags() {
    static const std::map<std::string, std::string> m = {
        {"animations", "--animation"},
        {"animation", "--animation"},
        {"nodes", "--node"},
        {"compression", "--compress"},
        {"embedResources", "--embed-resources"},
        {"format", "--format"},
        {"inPlace", "--in-place"},
        {"maxErrorDegrees", "--max-error"},
        {"maxKeys", "--max-keys"},
        {"maxMemory", "--max-memory"},
        {"maxWork", "--max-work"},
        {"measure", "--no-measure"},
        {"maxPanels", "--max-panels"},
        {"maxVertexError", "--max-vertex-error"},
        {"maxWeightError", "--max-weight-error"},
        {"output", "-o"},
        {"read.allowRoots", "--allow-root"},
        {"read.maxResourceBytes", "--max-resource-bytes"},
        {"read.strict", "--strict"},
        {"reduce.enabled", "--reduce"},
        {"reduce.quantizeBits", "--quantize-rotations"},
        {"reduce.tolerances.rotationDegrees", "--rotation-tolerance"},
        {"reduce.tolerances.scale", "--scale-tolerance"},
        {"reduce.tolerances.translation", "--translation-tolerance"},
        {"reduce.tolerances.weights", "--weights-tolerance"},
        {"reduce.vertexTolerance", "--vertex-tolerance"},
        {"repair", "--repair"},
        {"repairTimes", "--repair-times"},
        {"replace", "--replace"},
        {"timing.duration", "--duration"},
        {"timing.rate", "--fps"},
        {"timing.speed", "--speed"},
        {"timing.trim", "--trim"},
    };
    return m;
}

}  // namespace

std::string flagOf(const std::string& field) {
    auto it = flags().find(field);
    return it != flags().end() ? it->second : field;
}

std::string inFlags(const std::string& message) { return retime::withOptionNames(message, flagOf); }

void printError(const std::string& path, const std::string& message) {
    // The path and the message quote names and URIs from files: escaped here, at the one place every
    // error is printed, so that none can end the line early, start another or move the cursor.
    const std::string line =
        "gltf-retime: error: " + retime::escapeForTerminal((path.empty() ? "" : path + ": ") + inFlags(message));
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fputc('\n', stderr);
}

void printWarning(const std::string& path, const std::string& message) {
    const std::string line =
        "gltf-retime: warning: " + retime::escapeForTerminal((path.empty() ? "" : path + ": ") + inFlags(message));
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fputc('\n', stderr);
}

int fail(const retime::Error& e) {
    printError(e.path, e.what());
    return int(e.code);
}

}  // namespace cli
