#include "retime/manifest.hpp"

#include <array>
#include <cstring>
#include <fstream>
#include <sstream>

#include "retime/gltf_write.hpp"
#include "glb.hpp"
#include "uri.hpp"

namespace retime {

namespace fs = std::filesystem;

namespace {

// SHA-256 as FIPS 180-4 defines it.
class Sha256 {
public:
    void update(const std::uint8_t* p, std::size_t n) {
        bits_ += std::uint64_t(n) * 8;
        while (n) {
            const std::size_t take = std::min(n, 64 - fill_);
            std::memcpy(block_.data() + fill_, p, take);
            fill_ += take, p += take, n -= take;
            if (fill_ == 64) compress(), fill_ = 0;
        }
    }
    std::string hex() {
        const std::uint64_t bits = bits_;
        const std::uint8_t one = 0x80, zero = 0;
        update(&one, 1);
        while (fill_ != 56) update(&zero, 1);
        std::uint8_t length[8];
        for (int i = 0; i < 8; ++i) length[i] = std::uint8_t(bits >> (56 - 8 * i));
        update(length, 8);
        static const char* digits = "0123456789abcdef";
        std::string out;
        for (std::uint32_t h : h_)
            for (int shift = 28; shift >= 0; shift -= 4) out += digits[(h >> shift) & 15];
        return out;
    }

private:
    static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
    void compress() {
        static const std::uint32_t k[64] = {
            0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be,
            0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa,
            0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85,
            0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3,
            0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f,
            0x682e6ff3, 0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
        std::uint32_t w[64];
        for (int i = 0; i < 16; ++i)
            w[i] = std::uint32_t(block_[4 * i]) << 24 | std::uint32_t(block_[4 * i + 1]) << 16 | std::uint32_t(block_[4 * i + 2]) << 8 | block_[4 * i + 3];
        for (int i = 16; i < 64; ++i) {
            const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
            const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16] + s0 + w[i - 7] + s1;
        }
        std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
        for (int i = 0; i < 64; ++i) {
            const std::uint32_t t1 = h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[i] + w[i];
            const std::uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
            h = g, g = f, f = e, e = d + t1, d = c, c = b, b = a, a = t1 + t2;
        }
        h_[0] += a, h_[1] += b, h_[2] += c, h_[3] += d, h_[4] += e, h_[5] += f, h_[6] += g, h_[7] += h;
    }
    std::array<std::uint32_t, 8> h_{0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
    std::array<std::uint8_t, 64> block_{};
    std::size_t fill_ = 0;
    std::uint64_t bits_ = 0;
};

std::string slurpText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

std::string sha256Hex(const void* data, std::size_t size) {
    Sha256 h;
    h.update(static_cast<const std::uint8_t*>(data), size);
    return h.hex();
}

std::optional<std::string> sha256File(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    Sha256 h;
    std::vector<char> buf(1 << 16);
    while (in) {
        in.read(buf.data(), std::streamsize(buf.size()));
        h.update(reinterpret_cast<const std::uint8_t*>(buf.data()), std::size_t(in.gcount()));
    }
    if (in.bad()) return std::nullopt;
    return h.hex();
}

std::vector<fs::path> filesReadBy(const fs::path& gltf) {
    std::vector<fs::path> files;
    const std::string bytes = slurpText(gltf);
    std::string jsonText = bytes;
    if (bytes.size() >= 20 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
        std::uint32_t len;
        std::memcpy(&len, bytes.data() + 12, 4);
        if (20 + std::size_t(len) > bytes.size()) return files;
        jsonText = bytes.substr(20, len);
    }
    try {
        Json j = Json::parse(jsonText);
        for (const char* key : {"buffers", "images"})
            if (j.contains(key) && j[key].is_array())
                for (const Json& e : j[key])
                    if (e.is_object() && e.contains("uri") && e["uri"].is_string()) {
                        const std::string uri = e["uri"];
                        if (!isDataUri(uri) && uri.find("://") == std::string::npos)
                            files.push_back(gltf.parent_path() / fs::u8path(decodeUri(uri)));
                    }
    } catch (const std::exception&) {
    }
    return files;
}

std::optional<std::string> inputHash(const fs::path& input) {
    auto self = sha256File(input);
    if (!self) return std::nullopt;
    std::string all = *self;
    for (const fs::path& f : filesReadBy(input)) {
        auto h = sha256File(f);
        if (!h) return std::nullopt;
        all += *h;
    }
    return sha256Hex(all.data(), all.size());
}

std::vector<std::pair<std::string, std::string>> outputHashes(const fs::path& output) {
    std::vector<std::pair<std::string, std::string>> out;
    std::vector<fs::path> files{output};
    for (const fs::path& f : filesReadBy(output)) files.push_back(f);
    for (const fs::path& f : files)
        if (auto h = sha256File(f)) out.emplace_back(f.string(), *h);
    return out;
}

Json toJson(const ManifestEntry& e) {
    Json outputs = Json::array();
    for (auto& [path, sha] : e.outputs) outputs.push_back({{"path", path}, {"sha256", sha}});
    return {{"input", e.input}, {"inputSha256", e.inputSha256}, {"options", e.options}, {"outputs", outputs}, {"status", e.status}};
}

std::map<std::string, ManifestEntry> readManifest(const fs::path& path) {
    std::map<std::string, ManifestEntry> entries;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        try {
            Json j = Json::parse(line);
            ManifestEntry e;
            e.input = j.at("input").get<std::string>();
            e.inputSha256 = j.at("inputSha256").get<std::string>();
            e.options = j.at("options");
            for (const Json& o : j.at("outputs")) e.outputs.emplace_back(o.at("path").get<std::string>(), o.at("sha256").get<std::string>());
            e.status = j.at("status").get<std::string>();
            entries[e.input] = std::move(e);
        } catch (const std::exception&) {
        }
    }
    return entries;
}

void writeManifest(const fs::path& path, const std::vector<ManifestEntry>& entries) {
    std::string text;
    for (const ManifestEntry& e : entries) text += toJson(e).dump() + "\n";
    writeFileAtomically(path, text.data(), text.size());
}

bool unchanged(const ManifestEntry& previous, const std::string& inputSha256, const Json& options) {
    if (previous.inputSha256 != inputSha256 || previous.options != options || previous.outputs.empty()) return false;
    if (previous.status != "written" && previous.status != "unchanged") return false;
    for (auto& [path, sha] : previous.outputs) {
        auto now = sha256File(path);
        if (!now || *now != sha) return false;
    }
    return true;
}

}  // namespace retime
