#include "support.hpp"

#include "../../samples/builder.hpp"
#include "retime/gltf_write.hpp"
#include "read/refs.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace support {

using retime::Json;

fs::path samplesDir() { return RETIME_SAMPLES_DIR; }
fs::path toolPath() { return RETIME_TOOL_PATH; }

fs::path freshDir(const std::string& name) {
    fs::path d = fs::path(RETIME_TEST_TMP) / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

static std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string faultShim() { return std::string("LD_PRELOAD=") + RETIME_FAULT_SHIM; }

namespace {

ToolRun run(const std::string& prefix, const std::vector<std::string>& args, const std::vector<std::string>& env,
            const std::string& stdoutPath) {
    static int counter = 0;
    fs::path dir = fs::path(RETIME_TEST_TMP) / "runs";
    fs::create_directories(dir);
    std::string base = (dir / (std::to_string(::getpid()) + "-" + std::to_string(counter++))).string();
    std::string cmd;
    for (const std::string& e : env) cmd += e.substr(0, e.find('=') + 1) + quote(e.substr(e.find('=') + 1)) + " ";
    cmd += prefix + quote(toolPath().string());
    for (const std::string& a : args) cmd += " " + quote(a);
    cmd += " >" + quote(stdoutPath.empty() ? base + ".out" : stdoutPath) + " 2>" + quote(base + ".err") + " </dev/null";
    int status = std::system(cmd.c_str());
    ToolRun r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (stdoutPath.empty()) r.out = slurp(base + ".out");
    r.err = slurp(base + ".err");
    fs::remove(base + ".out");
    fs::remove(base + ".err");
    return r;
}

}  // namespace

ToolRun runTool(const std::vector<std::string>& args, const std::vector<std::string>& env) {
    return run("", args, env, "");
}

ToolRun runToolUnder(const std::string& prefix, const std::vector<std::string>& args) {
    return run(prefix + " ", args, {}, "");
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

std::string addressSpaceLimit(std::uint64_t bytes, int seconds) {
    if (kAddressSanitizer) return "timeout -k 5 " + std::to_string(seconds * 10);
    return "timeout -k 5 " + std::to_string(seconds) + " prlimit --as=" + std::to_string(bytes) + " --";
}

ToolRun runToolWithin(int seconds, const std::vector<std::string>& args, const std::vector<std::string>& env,
                      const std::string& stdoutPath) {
    return run("timeout -k 5 " + std::to_string(seconds) + " ", args, env, stdoutPath);
}

bool validate(const std::vector<fs::path>& files, std::string* report, const std::vector<std::string>& allowed) {
    std::string cmd = "node " + quote(RETIME_VALIDATOR_SCRIPT);
    for (const std::string& a : allowed) cmd += " --allow " + quote(a);
    for (const fs::path& f : files) cmd += " " + quote(f.string());
    cmd += " 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return false;
    char buf[4096];
    std::string out;
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    int status = ::pclose(p);
    if (report) *report = out;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

Json validationCodes(const std::vector<fs::path>& files) {
    std::string cmd = "node " + quote(RETIME_VALIDATOR_SCRIPT) + " --json";
    for (const fs::path& f : files) cmd += " " + quote(f.string());
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return Json::object();
    char buf[4096];
    std::string out;
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    ::pclose(p);
    try {
        return Json::parse(out);
    } catch (const std::exception&) {
        return Json::object();
    }
}

std::vector<std::string> newValidationIssues(const Json& codes, const fs::path& input, const fs::path& output) {
    std::vector<std::string> added;
    const std::string in = input.string(), out = output.string();
    if (!codes.contains(out)) return {"no validation result for " + out};
    auto had = [&](const char* kind, const std::string& code) {
        return codes.contains(in) && codes[in][kind].contains(code);
    };
    for (auto& [code, n] : codes[out]["errors"].items())
        if (!had("errors", code)) added.push_back("error " + code);
    for (auto& [code, n] : codes[out]["warnings"].items())
        if ((code.rfind("ANIMATION_", 0) == 0 || code.rfind("ACCESSOR_ANIMATION_", 0) == 0) && !had("warnings", code))
            added.push_back("warning " + code);
    return added;
}

std::vector<Sample> samples() {
    return {{samplesDir() / "arm.gltf", {}},
            {samplesDir() / "draco_arm.glb", {}},
            {samplesDir() / "interpolation.gltf", {}},
            {samplesDir() / "quantized.gltf", {}},
            {samplesDir() / "strided.glb", {"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE"}},
            {samplesDir() / "multi_clip.glb", {}},
            {samplesDir() / "pointer.gltf", {}},
            {samplesDir() / "splines.gltf", {}}};
}

std::vector<std::uint8_t> readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

fs::path bufferFileOf(const fs::path& gltf) {
    Json j = Json::parse(std::ifstream(gltf));
    return gltf.parent_path() / j["buffers"][0]["uri"].get<std::string>();
}

std::vector<std::uint8_t> viewBytes(const retime::Document& doc, std::size_t v) {
    const Json& bv = doc.json["bufferViews"][v];
    const auto& buf = doc.buffers[bv["buffer"].get<std::size_t>()];
    std::size_t off = bv.value("byteOffset", std::size_t(0)), len = bv["byteLength"];
    return std::vector<std::uint8_t>(buf.begin() + std::ptrdiff_t(off), buf.begin() + std::ptrdiff_t(off + len));
}

namespace {

std::set<std::size_t> animationAccessors(const Json& j) {
    std::set<std::size_t> s;
    if (j.contains("animations"))
        for (const Json& a : j["animations"])
            for (const Json& smp : a["samplers"])
                s.insert(smp["input"].get<std::size_t>()), s.insert(smp["output"].get<std::size_t>());
    return s;
}

// Bytes an accessor reads from its bufferView (the whole view: equal views mean equal data).
std::vector<std::uint8_t> accessorViewBytes(const retime::Document& d, const Json& a) {
    return a.contains("bufferView") ? viewBytes(d, a["bufferView"].get<std::size_t>()) : std::vector<std::uint8_t>{};
}

std::vector<std::uint8_t> imageBytes(const retime::Asset& a, std::size_t i) {
    const Json& img = a.document.json["images"][i];
    if (img.contains("bufferView")) return viewBytes(a.document, img["bufferView"].get<std::size_t>());
    std::string uri = img["uri"];
    if (uri.rfind("data:", 0) == 0) return std::vector<std::uint8_t>(uri.begin(), uri.end());
    return readBytes(a.document.baseDir / uri);
}

void collectExtensionViews(const Json& j, bool inExt, std::vector<std::pair<std::string, std::size_t>>& out,
                           const std::string& path) {
    if (j.is_object()) {
        for (auto& [k, v] : j.items()) {
            if (inExt && k == "bufferView" && v.is_number_integer()) out.emplace_back(path, v.get<std::size_t>());
            else collectExtensionViews(v, inExt || k == "extensions", out, path + "/" + k);
        }
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i)
            collectExtensionViews(j[i], inExt, out, path + "/" + std::to_string(i));
    }
}

bool isFallback(const Json& buffer) {
    return buffer.contains("extensions") && (buffer["extensions"].contains("EXT_meshopt_compression") ||
                                             buffer["extensions"].contains("KHR_meshopt_compression"));
}

std::vector<std::uint8_t> compressedBytes(const retime::Document& d, const Json& ext) {
    const auto& buf = d.buffers[ext["buffer"].get<std::size_t>()];
    const std::size_t off = ext.value("byteOffset", std::size_t(0)), len = ext["byteLength"];
    return std::vector<std::uint8_t>(buf.begin() + std::ptrdiff_t(off), buf.begin() + std::ptrdiff_t(off + len));
}

}  // namespace

std::vector<std::string> fidelityViolations(const retime::Asset& src, const retime::Asset& out) {
    std::vector<std::string> v;
    const Json &a = src.document.json, &b = out.document.json;
    // Everything but animation is kept; accessor indices may move (the encoder drops the accessors
    // replaced animations read, and those after them shift down), so meshes, skins and nodes are compared
    // with their accessor references blanked, and the accessors they name pairwise in reference order.
    auto blanked = [](Json j) {
        retime::forEachNonAnimationAccessorRef(j, [](Json& ref) { ref = 0; });
        return j;
    };
    const Json na = blanked(a), nb = blanked(b);
    for (const char* key : {"asset", "scene", "scenes", "nodes", "meshes", "materials", "textures", "samplers", "skins",
                            "cameras", "extensionsUsed", "extensionsRequired", "extensions", "extras"}) {
        Json x = na.contains(key) ? na[key] : Json(), y = nb.contains(key) ? nb[key] : Json();
        if (x != y) v.push_back(std::string(key) + " differ");
    }
    std::vector<std::size_t> refsA, refsB;
    retime::forEachNonAnimationAccessorRef(a, [&](const Json& r) { refsA.push_back(r.get<std::size_t>()); });
    retime::forEachNonAnimationAccessorRef(b, [&](const Json& r) { refsB.push_back(r.get<std::size_t>()); });
    if (refsA.size() != refsB.size()) v.push_back("accessor references differ in number");
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (std::size_t k = 0; k < std::min(refsA.size(), refsB.size()); ++k) pairs.emplace_back(refsA[k], refsB[k]);
    for (const auto& [i, o] : pairs) {
        const std::string name = "accessor " + std::to_string(i);
        if (!b.contains("accessors") || o >= b["accessors"].size()) {
            v.push_back(name + " missing");
            continue;
        }
        Json x = a["accessors"][i], y = b["accessors"][o];
        bool hasView = x.contains("bufferView");
        x.erase("bufferView"), y.erase("bufferView");
        if (x != y) v.push_back(name + " JSON differs");
        if (hasView &&
            accessorViewBytes(src.document, a["accessors"][i]) != accessorViewBytes(out.document, b["accessors"][o]))
            v.push_back(name + " bytes differ");
    }
    // Images: every property but where the bytes live, and the bytes.
    for (std::size_t i = 0; a.contains("images") && i < a["images"].size(); ++i) {
        Json x = a["images"][i], y = b["images"][i];
        for (const char* k : {"uri", "bufferView", "mimeType"}) x.erase(k), y.erase(k);
        if (x != y) v.push_back("image " + std::to_string(i) + " JSON differs");
        if (imageBytes(src, i) != imageBytes(out, i)) v.push_back("image " + std::to_string(i) + " bytes differ");
    }
    // bufferViews referenced from extensions (Draco): same places, same bytes.
    std::vector<std::pair<std::string, std::size_t>> ea, eb;
    collectExtensionViews(a, false, ea, ""), collectExtensionViews(b, false, eb, "");
    if (ea.size() != eb.size()) v.push_back("extension bufferView references differ in number");
    for (std::size_t i = 0; i < std::min(ea.size(), eb.size()); ++i) {
        if (ea[i].first != eb[i].first) v.push_back("extension reference moved: " + ea[i].first);
        else if (viewBytes(src.document, ea[i].second) != viewBytes(out.document, eb[i].second))
            v.push_back("extension bufferView bytes differ at " + ea[i].first);
    }
    // Compressed views (EXT_/KHR_meshopt_compression) that no animation reads stay compressed, their
    // compressed bytes as they were.
    for (const auto& [i, o] : pairs) {
        if (!a["accessors"][i].contains("bufferView") || o >= b["accessors"].size() ||
            !b["accessors"][o].contains("bufferView"))
            continue;
        const Json& va = a["bufferViews"][a["accessors"][i]["bufferView"].get<std::size_t>()];
        const Json& vb = b["bufferViews"][b["accessors"][o]["bufferView"].get<std::size_t>()];
        for (const char* ext : {"EXT_meshopt_compression", "KHR_meshopt_compression"}) {
            if (!va.contains("extensions") || !va["extensions"].contains(ext)) continue;
            if (!vb.contains("extensions") || !vb["extensions"].contains(ext)) {
                v.push_back("accessor " + std::to_string(i) + " lost its " + ext);
                continue;
            }
            Json x = va["extensions"][ext], y = vb["extensions"][ext];
            if (compressedBytes(src.document, x) != compressedBytes(out.document, y))
                v.push_back("accessor " + std::to_string(i) + " compressed bytes differ");
            for (Json* e : {&x, &y}) e->erase("buffer"), e->erase("byteOffset");
            if (x != y) v.push_back("accessor " + std::to_string(i) + " " + ext + " JSON differs");
        }
    }
    // Layout: one buffer with data, views inside it, no overlap, gaps only for 4-byte alignment. Buffers
    // without data (a meshopt fallback) hold only views whose bytes are compressed in the data buffer.
    if (b.contains("bufferViews")) {
        std::size_t withData = 0;
        for (std::size_t i = 0; b.contains("buffers") && i < b["buffers"].size(); ++i)
            withData += !isFallback(b["buffers"][i]);
        if (withData != 1 || isFallback(b["buffers"][0]))
            v.push_back("output should have exactly one buffer with data, the first");
        std::vector<std::pair<std::size_t, std::size_t>> ranges;
        for (const Json& bv : b["bufferViews"]) {
            const Json* m = nullptr;
            for (const char* ext : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
                if (bv.contains("extensions") && bv["extensions"].contains(ext)) m = &bv["extensions"][ext];
            if (m) ranges.emplace_back(m->value("byteOffset", std::size_t(0)), (*m)["byteLength"].get<std::size_t>());
            if (bv["buffer"].get<std::size_t>() != 0) {
                if (!m) v.push_back("a bufferView without compressed data lies outside the data buffer");
                continue;
            }
            ranges.emplace_back(bv.value("byteOffset", std::size_t(0)), bv["byteLength"].get<std::size_t>());
        }
        std::sort(ranges.begin(), ranges.end());
        std::size_t end = 0;
        for (auto [off, len] : ranges) {
            if (off < end) v.push_back("bufferViews overlap at " + std::to_string(off));
            else if (off - end >= 4) v.push_back("orphaned bytes before offset " + std::to_string(off));
            end = std::max(end, off + len);
        }
        std::size_t size = b["buffers"][0]["byteLength"];
        if (size - end >= 4 || size < end) v.push_back("orphaned bytes at the end of the buffer");
    }
    return v;
}

std::vector<std::string> animationDifferences(const retime::Asset& src, const retime::Asset& out) {
    std::vector<std::string> v;
    if (src.clips.size() != out.clips.size()) return {"animation count differs"};
    for (std::size_t c = 0; c < src.clips.size(); ++c) {
        const auto &x = src.clips[c], &y = out.clips[c];
        if (x.name != y.name || x.tracks.size() != y.tracks.size()) {
            v.push_back("animation " + std::to_string(c) + " differs in name or channel count");
            continue;
        }
        for (std::size_t t = 0; t < x.tracks.size(); ++t) {
            const auto &p = x.tracks[t], &q = y.tracks[t];
            std::string where = "animation " + std::to_string(c) + " channel " + std::to_string(t);
            if (p.node != q.node || p.path != q.path || p.pointer != q.pointer || p.interpolation != q.interpolation)
                v.push_back(where + " target/interpolation differs");
            if (p.times != q.times) v.push_back(where + " times differ");
            if (p.values.size() != q.values.size()) {
                v.push_back(where + " value count differs");
                continue;
            }
            const std::size_t stride = std::size_t(p.components);
            for (std::size_t e = 0; e < p.values.size(); e += stride) {
                bool same =
                    std::equal(p.values.begin() + std::ptrdiff_t(e), p.values.begin() + std::ptrdiff_t(e + stride),
                               q.values.begin() + std::ptrdiff_t(e));
                bool negated = p.rotation && p.interpolation != retime::Interpolation::CubicSpline;
                for (std::size_t i = 0; negated && i < stride; ++i) negated = p.values[e + i] == -q.values[e + i];
                if (!same && !negated) {
                    v.push_back(where + " value differs at element " + std::to_string(e / stride));
                    break;
                }
            }
        }
    }
    return v;
}

void writeLongRotation(const fs::path& path, int keys, std::vector<float>* quatsOut) {
    samples::Builder b;
    b.push("nodes", {{"name", "joint"}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    std::vector<float> times, quats;
    for (int k = 0; k < keys; ++k) {
        times.push_back(float(k / 120.0));
        const double a = std::sin(k * 0.001);
        quats.insert(quats.end(), {float(std::sin(a / 2)), 0.0f, 0.0f, float(std::cos(a / 2))});
    }
    const int in = b.floats(times, "SCALAR", true), out = b.floats(quats, "VEC4");
    b.push("animations", {{"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}});
    retime::writeDocument(b.finish(""), path, {true});
    if (quatsOut) *quatsOut = std::move(quats);
}

}  // namespace support
