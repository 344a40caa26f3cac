#include "retime/manifest.hpp"

#include <openssl/evp.h>

#include <fstream>
#include <stdexcept>

#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/json_text.hpp"
#include "read/json_check.hpp"
#include "boundary/resources.hpp"

namespace retime {

namespace fs = std::filesystem;

namespace {

class Sha256 {
public:
    Sha256() : ctx_(EVP_MD_CTX_new()) {
        if (!ctx_ || EVP_DigestInit_ex(ctx_, EVP_sha256(), nullptr) != 1)
            throw std::runtime_error("SHA-256 is not available from libcrypto");
    }
    ~Sha256() { EVP_MD_CTX_free(ctx_); }
    Sha256(const Sha256&) = delete;
    Sha256& operator=(const Sha256&) = delete;
    void update(const void* p, std::size_t n) { EVP_DigestUpdate(ctx_, p, n); }
    std::string hex() {
        unsigned char digest[EVP_MAX_MD_SIZE];
        unsigned int n = 0;
        EVP_DigestFinal_ex(ctx_, digest, &n);
        static const char* digits = "0123456789abcdef";
        std::string out;
        for (unsigned int i = 0; i < n; ++i) out += digits[digest[i] >> 4], out += digits[digest[i] & 15];
        return out;
    }

private:
    EVP_MD_CTX* ctx_;
};

std::string hashOf(const OpenedFile& f) {
    Sha256 h;
    f.stream([&](const std::uint8_t* p, std::size_t n) { h.update(p, n); });
    return h.hex();
}

}  // namespace

std::string sha256Hex(const void* data, std::size_t size) {
    Sha256 h;
    h.update(data, size);
    return h.hex();
}

std::optional<std::string> sha256File(const fs::path& path) {
    try {
        return hashOf(openRegularFile(path));
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

std::optional<std::string> inputHash(const fs::path& input, const ReadBoundary& boundary) {
    try {
        // The resources through the same boundary as the run itself: a URI that names a FIFO, a device
        // or a file outside the roots makes the hash fail here and the file fail in the run.
        std::string all = hashOf(openRegularFile(input));
        const Document doc = readDocumentJson(input, boundary);
        for (const ResourceRef& r : uriResources(doc.json)) {
            if (isRemoteUri(r.uri)) continue;
            all += hashOf(doc.roots->open(r.uri, r.where()));
        }
        return sha256Hex(all.data(), all.size());
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

std::vector<std::pair<std::string, std::string>> outputHashes(const std::vector<fs::path>& written) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const fs::path& f : written)
        if (auto h = sha256File(f)) out.emplace_back(f.string(), *h);
    return out;
}

namespace {

Json optional(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

}  // namespace

Json jobKey(const JobOptions& o) {
    // A new field changes a size below: add it to the key (or say here why it cannot change a result),
    // then the size.
    static_assert(sizeof(JobOptions) == 424 && sizeof(RetimeOptions) == 96 && sizeof(ReduceOptions) == 80 &&
                      sizeof(ReadBoundary) == 40 && sizeof(Tolerances) == 32 && sizeof(WriteOptions) == 40,
                  "an option was added: give it to jobKey");
    const RetimeOptions& t = o.timing;
    const ReduceOptions& r = o.reduce;
    Json roots = Json::array();
    for (const fs::path& p : o.read.allowRoots) roots.push_back(p.string());
    Json key = {
        {"retime", o.retime},
        {"fps", t.rate ? Json(t.rate->toString()) : Json(nullptr)},
        {"speed", optional(t.speed)},
        {"duration", optional(t.duration)},
        {"trimStart", optional(t.trimStart)},
        {"trimEnd", optional(t.trimEnd)},
        {"keepTrimTimes", t.keepTrimTimes},
        {"animations", o.animations},
        {"measure", o.measure},
        {"maxErrorDegrees", optional(o.maxErrorDegrees)},
        {"maxVertexError", optional(o.maxVertexError)},
        {"maxVertexRelative", o.maxVertexRelative},
        {"inPlace", o.inPlace},
        {"allowRoots", roots},
        {"maxResourceBytes", o.read.maxResourceBytes},
        {"embedResources", o.write.embedResources},
        {"outputFormat", o.write.format ? Json(*o.write.format == FileFormat::Glb ? "glb" : "gltf") : Json(nullptr)},
        {"reduce",
         {{"enabled", r.enabled},
          // a tolerance given is checked on the output (a gate), a default one is not: both are the key
          {"rotationTolerance", r.tolerances.rotationDegrees},
          {"rotationToleranceGiven", r.given.rotation},
          {"translationTolerance", r.given.translation ? Json(r.tolerances.translation) : Json(nullptr)},
          {"scaleTolerance", r.tolerances.scale},
          {"scaleToleranceGiven", r.given.scale},
          {"weightsTolerance", r.tolerances.weights},
          {"weightsToleranceGiven", r.given.weights},
          {"vertexTolerance", optional(r.vertexTolerance)},
          {"vertexRelative", r.vertexRelative},
          {"dropRestChannels", r.dropRestChannels},
          {"quantizeBits", r.quantizeBits}}},
        {"repair", o.repair},
        {"maxKeys", o.maxKeys},
        // threads: results do not depend on it; write.replacesSource, write.claims and write.warnings: set by
        // the run itself (from inPlace, by the batch, for the report); maxMemory, maxWork, pagePanels: they
        // refuse a file before any work (nothing is written or recorded), and never change what is.
    };
    // Only when on: the keys of runs without them (manifests written before, reports) stay as they were.
    if (r.compression == Compression::Meshopt) key["compress"] = "meshopt";
    // A missing image refuses the file instead of a warning: the outcome, not the bytes, differs.
    if (o.read.strict) key["strict"] = true;
    if (o.repairTimes) key["repairTimes"] = o.repairTimes->toString();
    if (o.write.keepLayout) key["keepLayout"] = true;
    if (o.maxWeightError) key["maxWeightError"] = *o.maxWeightError;
    return key;
}

Json toJson(const ManifestEntry& e) {
    Json outputs = Json::array();
    for (auto& [path, sha] : e.outputs) outputs.push_back({{"path", path}, {"sha256", sha}});
    Json j = {{"input", e.input},
              {"inputSha256", e.inputSha256},
              {"options", e.options},
              {"outputs", outputs},
              {"status", e.status}};
    if (!e.outputSha256.empty()) j["outputSha256"] = e.outputSha256;
    return j;
}

std::map<std::string, ManifestEntry> readManifest(const fs::path& path) {
    std::map<std::string, ManifestEntry> entries;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        try {
            Json j = parseJsonText(line);
            ManifestEntry e;
            e.input = j.at("input").get<std::string>();
            e.inputSha256 = j.at("inputSha256").get<std::string>();
            e.options = j.at("options");
            for (const Json& o : j.at("outputs"))
                e.outputs.emplace_back(o.at("path").get<std::string>(), o.at("sha256").get<std::string>());
            e.status = j.at("status").get<std::string>();
            e.outputSha256 = j.value("outputSha256", std::string());
            entries[e.input] = std::move(e);
        } catch (const std::exception&) {}
    }
    return entries;
}

void writeManifest(const fs::path& path, const std::vector<ManifestEntry>& entries) {
    std::string text;
    for (const ManifestEntry& e : entries) text += dumpJson(toJson(e)) + "\n";
    writeFileAtomically(path, text.data(), text.size());
}

bool unchanged(const ManifestEntry& previous, const std::string& inputSha256, const Json& options) {
    // An input that is what the last run wrote (an in-place rewrite) is as done as one that is unchanged.
    const bool same =
        previous.inputSha256 == inputSha256 || (!previous.outputSha256.empty() && previous.outputSha256 == inputSha256);
    if (!same || previous.options != options || previous.outputs.empty()) return false;
    if (previous.status != "written" && previous.status != "unchanged") return false;
    for (auto& [path, sha] : previous.outputs) {
        auto now = sha256File(path);
        if (!now || *now != sha) return false;
    }
    return true;
}

std::string fileStatus(const FileReport& r) {
    return r.written                  ? "written"
           : r.maxErrorExceeded       ? "max-error-exceeded"
           : r.maxVertexErrorExceeded ? "max-vertex-error-exceeded"
           : r.maxWeightErrorExceeded ? "max-weight-error-exceeded"
           : r.toleranceExceeded      ? "tolerance-exceeded"
                                      : "not-written";
}

ManifestPlan planManifest(const std::vector<BatchItem>& items, const JobOptions& job, const Json& options,
                          const std::optional<fs::path>& previous) {
    ManifestPlan m;
    m.options = options;
    m.inputHashes.resize(items.size());
    m.unchanged.assign(items.size(), false);
    if (previous) m.previous = readManifest(*previous);
    for (std::size_t i = 0; i < items.size(); ++i) {
        m.inputHashes[i] = inputHash(items[i].input, job.read).value_or("");
        auto it = m.previous.find(items[i].input.string());
        m.unchanged[i] = it != m.previous.end() && !m.inputHashes[i].empty() && !it->second.outputs.empty() &&
                         it->second.outputs[0].first == items[i].output.string() &&
                         unchanged(it->second, m.inputHashes[i], m.options);
    }
    return m;
}

ManifestEntry manifestEntry(const ManifestPlan& plan, std::size_t i, const BatchItem& item, const ItemResult& result,
                            const ReadBoundary& read) {
    ManifestEntry e;
    e.input = item.input.string();
    e.inputSha256 = plan.inputHashes[i];
    e.options = plan.options;
    if (plan.unchanged[i]) {
        const ManifestEntry& before = plan.previous.at(e.input);
        e.status = "unchanged";
        e.outputs = before.outputs;
        e.outputSha256 = before.outputSha256;
        return e;
    }
    e.status = result.skipped ? "skipped" : result.report ? fileStatus(*result.report) : "failed";
    if (result.report && result.report->written) {
        e.outputs = outputHashes(result.report->writtenFiles);
        e.outputSha256 = inputHash(item.output, read).value_or("");
    }
    return e;
}

}  // namespace retime
