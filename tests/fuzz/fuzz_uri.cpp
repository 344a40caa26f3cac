// libFuzzer harness for the file-system boundary: the fuzzer's bytes become a URI in a small valid glTF
// (as an image, or as a second buffer), which is then resampled to another folder (.gltf or .glb) or
// in place. The sandbox holds what an attacker aims at: a secret file outside the input's folder, a
// FIFO, a symlink leading out, the names of the run's own outputs and temporaries. After every run the
// harness aborts (a finding) if a file outside the run's folders changed or appeared, if the secret's
// bytes reached any written file, or if a file of the input's folder that the run did not write
// changed or vanished. A read that blocks (a FIFO) is a timeout, also a finding.
// Run: fuzz_uri -dict=tests/fuzz/uri.dict CORPUS (scripts/sanitize.sh seeds it).
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "retime/error.hpp"
#include "retime/pipeline.hpp"

namespace {

namespace fs = std::filesystem;

// Control bytes inside: a JSON writer always escapes them, so the secret can reach a written file only as
// bytes read from the secret file, never as a name the fuzzer put in the URI and the output kept.
const char kSecretText[] = "\x01\x02SECRET-7f3a9c\x03never-in-an-output\x04";
const std::string kSecret(kSecretText, sizeof kSecretText - 1);

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void put(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }

struct Sandbox {
    fs::path root, in, out, outside;
    std::string gltf;                         // the source .gltf text with a placeholder
    std::map<std::string, std::string> base;  // in/: name -> bytes of the files the run must keep

    Sandbox() {
        root = fs::temp_directory_path() / ("retime-fuzz-uri-" + std::to_string(::getpid()));
        in = root / "models" / "in", out = root / "out", outside = root / "outside";
        fs::remove_all(root);
        fs::create_directories(in), fs::create_directories(out), fs::create_directories(outside);
        put(outside / "secret.png", kSecret);
        put(outside / "out.gltf", kSecret);
        for (const char* f : {"arm.bin", "arm_albedo.png"}) fs::copy_file(fs::path(RETIME_SAMPLES_DIR) / f, in / f);
        put(in / "notes.txt", "the user's notes");
        put(in / "out.0123456789abcdef.bin", "named like an output buffer");
        put(in / ".out.gltf.gltf-retime-1-0123456789abcdef.tmp", "gltf-retime pending removals\nnotes.txt\narm.bin\n");
        ::mkfifo((in / "fifo.png").c_str(), 0600);
        fs::create_symlink(outside / "secret.png", in / "link_out.png");
        fs::create_symlink(outside, in / "dir_out");
        fs::create_symlink("arm_albedo.png", in / "link_in.png");
        for (auto& e : fs::directory_iterator(in))
            if (!e.is_symlink() && e.is_regular_file()) base[e.path().filename().string()] = slurp(e.path());
        gltf = slurp(fs::path(RETIME_SAMPLES_DIR) / "arm.gltf");
    }

    std::map<std::string, std::string> outsideNow() const {
        std::map<std::string, std::string> m;
        for (auto& e : fs::recursive_directory_iterator(root / "outside"))
            m[e.path().string()] = e.is_regular_file() ? slurp(e.path()) : "";
        for (auto& e : fs::directory_iterator(root)) m[e.path().string()] = "<entry>";
        for (auto& e : fs::directory_iterator(root / "models")) m[e.path().string()] = "<entry>";
        return m;
    }
};

std::string jsonString(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') out += '\\', out += char(c);
        else if (c < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", c);
            out += b;
        } else out += char(c);
    }
    return out + "\"";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static Sandbox box;
    static const std::map<std::string, std::string> outsideBefore = box.outsideNow();
    if (size < 1) return 0;
    const int mode = data[0] % 6;  // image or buffer x (.gltf elsewhere, .glb elsewhere, .gltf in place)
    std::string uri(reinterpret_cast<const char*>(data + 1), size - 1);
    std::string text = box.gltf;
    const std::string image = "\"uri\": \"arm_albedo.png\"", buffer = "\"buffers\": [";
    if (mode % 2 == 0) {
        text.replace(text.find(image), image.size(), "\"uri\": " + jsonString(uri));
    } else {
        const std::size_t at = text.find(buffer) + buffer.size();
        text.insert(at, "{\"uri\": " + jsonString(uri) + ", \"byteLength\": 4}, ");
        // the arm's bufferViews name buffer 0: point them at the second entry now
        for (std::size_t p = 0; (p = text.find("\"buffer\": 0", p)) != std::string::npos; p += 11)
            text.replace(p, 11, "\"buffer\": 1");
    }
    put(box.in / "source.gltf", text);
    retime::JobOptions job;
    job.retime = true;
    job.timing.rate = retime::FrameRate{24, 1};
    job.measure = false;
    const int target = mode / 2;
    job.inPlace = target == 2;
    const fs::path output = target == 0   ? box.out / "out.gltf"
                            : target == 1 ? box.out / "out.glb"
                                          : box.in / "source.gltf";
    try {
        retime::processFile(box.in / "source.gltf", output, job);
    } catch (const retime::Error&) {  // GateError included
    }
    // Findings. A data: URI carries its own bytes (they may be the secret's, and may be embedded): it reads
    // no file, so only the other findings apply to it.
    bool selfContained = uri.size() >= 5;
    for (std::size_t i = 0; selfContained && i < 5; ++i)
        selfContained = std::tolower(static_cast<unsigned char>(uri[i])) == "data:"[i];
    if (box.outsideNow() != outsideBefore) std::abort();
    for (const fs::path& dir : {box.in, box.out})
        for (auto& e : fs::directory_iterator(dir)) {
            std::error_code ec;
            if (e.is_symlink(ec) || !e.is_regular_file(ec)) continue;
            if (!selfContained && slurp(e.path()).find(kSecret) != std::string::npos) std::abort();
        }
    for (auto& [name, bytes] : box.base)
        if (slurp(box.in / name) != bytes) std::abort();
    // Back to the starting state: the run's own outputs go.
    for (const fs::path& dir : {box.in, box.out})
        for (auto& e : fs::directory_iterator(dir)) {
            const std::string name = e.path().filename().string();
            std::error_code ec;
            if (dir == box.in && (box.base.count(name) || e.is_symlink(ec) || name == "fifo.png")) continue;
            fs::remove_all(e.path(), ec);
        }
    return 0;
}
