#include "run/budget.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "retime/impl/decode.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/impl/resample.hpp"
#include "read/json_check.hpp"
#include "read/refs.hpp"
#include "run/preflight.hpp"

namespace retime {

namespace {

// What each decoded or written key costs beyond its floats: a source channel is held as decoded and again
// for the pose pass (the rotations as stored when decoding normalized them); an output channel as its
// track, as the encoded buffer, and as the unreduced curve while --reduce compacts it. Measured on long
// grids (a 48-million-key rotation): the peak is within these multiples of the floats themselves.
constexpr double kSourceCopies = 2.0, kOutputCopies = 3.0, kUnreducedCopies = 1.0;
// A measured vertex: its position (double), up to eight weights and joints, and its bound's terms.
constexpr double kVertexBytes = 96.0;
// A morph target's offset for one vertex, held as three doubles.
constexpr double kMorphOffsetBytes = 24.0;
// Steps to skin one vertex at one time: its (up to) four influences; a morph target adds one.
constexpr double kInfluences = 4.0;

// A mesh without a skin: up to this many distinct positions measured at every vertex, past it a sample of
// this many (directions) plus one per morph target, and the search of its vertices' tree, each time, held
// to 16 times the sample or this many vertices (measure/pose_deviation.cpp); its vertices and target
// offsets as doubles, and the tree over them: its copy of the positions in its order (and the sort's), and
// its per-target boxes (nodes x targets held within 2^19 entries, a centre and a radius each).
constexpr double kRigidSample = 256.0, kRigidSearchFloor = 65536.0;
constexpr double kRigidTreeVertexBytes = 64.0, kRigidTreeBoxBytes = 524288.0 * 32.0;

// The nodes a clip moves: its channels' target nodes and every node below them (a cycle, which the loader
// refuses, ends the walk).
std::vector<bool> movedNodes(const Json& animation, const Json& nodes) {
    std::vector<bool> moved(nodes.size(), false);
    std::vector<std::size_t> stack;
    const Json* channels = member(animation, "channels");
    if (!channels || !channels->is_array()) return moved;
    for (const Json& c : *channels) {
        const Json* target = member(c, "target");
        const Json* node = target ? member(*target, "node") : nullptr;
        if (!node || !node->is_number()) continue;
        const double n = node->get<double>();
        if (n >= 0 && n < double(nodes.size())) stack.push_back(std::size_t(n));
    }
    while (!stack.empty()) {
        const std::size_t n = stack.back();
        stack.pop_back();
        if (moved[n]) continue;
        moved[n] = true;
        const Json* children = member(nodes[n], "children");
        if (!children || !children->is_array()) continue;
        for (const Json& child : *children)
            if (child.is_number() && child.get<double>() >= 0 && child.get<double>() < double(nodes.size()))
                stack.push_back(std::size_t(child.get<double>()));
    }
    return moved;
}

// The report page (--report-html) draws a channel's panel from both curves decoded again, sampled at every
// key of either and at each of the panel's pixel columns (916, report/panel.cpp, which this stage cannot
// include), each drawn component reduced to at most three points a column. Its SVG text is bounded by the
// columns whatever the keys: a curve's path at most two points a column of some 11 characters each, the
// key marks one a column; the frame (axes, legend, title) about 8 KB. A panel is held until the page is
// assembled, and the page twice then (its body, and the document made of it); a channel past the cap is
// a row of the page's table instead.
constexpr double kPanelColumns = 916.0;
constexpr double kPanelCurvePointBytes = 3.0 * 16.0;  // per column: three (time, value) points
constexpr double kPanelCurveTextBytes = 2.0 * 11.0 * kPanelColumns;
constexpr double kPanelKeyMarksBytes = 14.0 * kPanelColumns;
constexpr double kPanelFrameBytes = 8192.0;
constexpr double kPageRowBytes = 512.0;
constexpr double kPageCopies = 2.0;

// An accessor as the JSON declares it, read leniently: the decoder refuses what is malformed, with a
// better message than an estimate could give.
struct Declared {
    double count = 0;
    double components = 0;
    double keys = 0;  // distinct elements decoding can keep: a constant accessor without data keeps one
};

double numberOf(const Json& object, const char* key) {
    const Json* v = member(object, key);
    return v && v->is_number() ? std::max(0.0, v->get<double>()) : 0.0;
}

Declared declared(const Document& doc, double index) {
    Declared d;
    const Json* accessors = member(doc.json, "accessors");
    if (!accessors || !accessors->is_array() || !(index >= 0) || index >= double(accessors->size())) return d;
    const Json& a = (*accessors)[std::size_t(index)];
    d.count = numberOf(a, "count");
    const Json* type = member(a, "type");
    d.components = type && type->is_string() ? double(typeComponents(type->get<std::string>())) : 0.0;
    d.keys = d.count;
    if (!member(a, "bufferView")) {
        // all zeros but what a sparse part sets: at most that many distinct times, and the zero
        const Json* sparse = member(a, "sparse");
        d.keys = std::min(d.count, sparse && sparse->is_object() ? numberOf(*sparse, "count") + 1.0 : 1.0);
    }
    return d;
}

// "2^26" for a large power of two (what a crafted count usually is), the number itself otherwise.
std::string countText(double n) {
    const double exponent = std::log2(n);
    if (n >= 1024 && exponent == std::floor(exponent)) return "2^" + std::to_string(int(exponent));
    if (n < 1e15) return std::to_string(std::uint64_t(n));
    return formatNumber(n, 3);
}

std::string plural(double n, const char* one, const char* many) { return countText(n) + " " + (n == 1 ? one : many); }

// A mesh as the measuring passes hold it: its vertices (over its primitives) and its morph targets.
struct MeshSize {
    double vertices = 0, targets = 0;
    double targetAccessors = 0;  // distinct POSITION accessors the targets name (decoded once each)
};

MeshSize meshSize(const Document& doc, const Json& mesh) {
    MeshSize m;
    const Json* prims = member(mesh, "primitives");
    if (!prims || !prims->is_array()) return m;
    for (const Json& p : *prims) {
        const Json* attributes = member(p, "attributes");
        const Json* position = attributes ? member(*attributes, "POSITION") : nullptr;
        if (position && position->is_number()) m.vertices += declared(doc, position->get<double>()).count;
        const Json* targets = member(p, "targets");
        if (!targets || !targets->is_array()) continue;
        m.targets = std::max(m.targets, double(targets->size()));
        std::set<double> named;
        for (const Json& t : *targets)
            if (const Json* tp = member(t, "POSITION"); tp && tp->is_number()) named.insert(tp->get<double>());
        m.targetAccessors = std::max(m.targetAccessors, double(named.size()));
    }
    return m;
}

// The largest contribution of a kind: what the message names.
struct Largest {
    double value = 0;
    std::string what;
    void offer(double v, std::string w) {
        if (v > value) value = v, what = std::move(w);
    }
};

}  // namespace

Budget estimateBudget(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o) {
    Budget b;
    double sourceBytes = 0, outputBytes = 0, materialized = 0;
    double sourceChannels = 0, outputChannels = 0;
    Largest largestSource, largestOutput, largestSampler, largestWork;
    // The report page's: each channel's panel text, and the most a panel needs while it is drawn.
    std::vector<double> panelTexts;
    double panelDrawing = 0;
    // Unmeasured, a channel's decoded keys are let go once it is retimed: a thread's channel at a time.
    std::vector<double> unmeasuredSources;
    // The pose pass plays skinned meshes (a node with a mesh and a skin), morph targets and all, and the
    // nodes with a mesh and no skin that a chosen clip moves (at or below an animated node, or by its morph
    // weights), at their own vertices.
    const Json* nodes = member(doc.json, "nodes");
    const Json* meshes = member(doc.json, "meshes");
    std::vector<bool> rigidMeasured(nodes && nodes->is_array() ? nodes->size() : 0, false);
    auto meshOf = [&](double node) -> std::optional<MeshSize> {
        if (!nodes || !nodes->is_array() || !(node >= 0) || node >= double(nodes->size())) return std::nullopt;
        const Json* mesh = member((*nodes)[std::size_t(node)], "mesh");
        if (!mesh || !mesh->is_number() || !meshes || !meshes->is_array()) return std::nullopt;
        const double m = mesh->get<double>();
        if (!(m >= 0) || m >= double(meshes->size())) return std::nullopt;
        return meshSize(doc, (*meshes)[std::size_t(m)]);
    };
    for (std::size_t ai : chosen) {
        const Json& anim = required(doc.json, "animations")[ai];
        const Json* samplers = member(anim, "samplers");
        const Json* channels = member(anim, "channels");
        if (!samplers || !samplers->is_array() || !channels || !channels->is_array()) continue;
        const RetimePlan plan = o.retime ? planFor(doc, ai, o.timing, "", o.repair, o.repairTimes) : RetimePlan{};
        // With `repairTimes`, channels whose times are not finite play the rebuilt ones, as the run decodes them.
        const ClipTimes times = clipTimes(doc, ai, o.repairTimes);
        DecodeOptions decode{o.repair, times.shift()};
        decode.rebuildTimes = o.repairTimes;
        double clipSourceKeys = 0, clipOutputKeys = 0;
        std::set<double> samplersSeen;
        for (std::size_t ci = 0; ci < channels->size(); ++ci) {
            if (o.repair && times.isNonFinite(ci)) continue;  // dropped
            const Json& channel = (*channels)[ci];
            const double si = numberOf(channel, "sampler");
            if (si >= double(samplers->size())) continue;
            const Json& sampler = (*samplers)[std::size_t(si)];
            const Declared in = declared(doc, numberOf(sampler, "input")),
                           out = declared(doc, numberOf(sampler, "output"));
            if (in.count == 0) continue;
            const Json* interpolation = member(sampler, "interpolation");
            const bool cubic = interpolation && interpolation->is_string() && *interpolation == "CUBICSPLINE";
            const double perKey = cubic ? 3.0 : 1.0;
            const double floatsPerKey = out.count * out.components / in.count;  // tangents included
            // Each sampler's accessors are read whole once, by the first channel that plays it.
            if (samplersSeen.insert(si).second) {
                const double bytes = 4.0 * (in.count + out.count * out.components);
                materialized = std::max(materialized, bytes);
                largestSampler.offer(bytes, "a sampler's " + plural(in.count, "key", "keys") + " decoded");
            }
            // Its decoded keys, per channel: as many as the times have distinct values at most.
            const double keys = std::min(in.keys, in.count);
            const double source = 4.0 * keys * (1.0 + floatsPerKey) * (o.measure ? kSourceCopies : 1.0);
            sourceBytes += source, ++sourceChannels;
            if (!o.measure) unmeasuredSources.push_back(source);
            largestSource.offer(keys, plural(keys, "key", "keys"));
            clipSourceKeys = std::max(clipSourceKeys, keys);
            // Its output keys by the plan (the same estimate --max-keys is held to).
            double outKeys = keys;  // convert keeps them
            if (o.retime) {
                const auto [s, e] = channelTimeRange(doc, ai, ci, decode);
                outKeys = estimateOutputKeys(s, e, std::size_t(keys), plan);
            }
            const double outFloats = (o.timing.rate ? floatsPerKey / perKey : floatsPerKey);
            const double copies = kOutputCopies + (o.reduce.active() ? kUnreducedCopies : 0.0);
            outputBytes += 4.0 * outKeys * (1.0 + outFloats) * copies, ++outputChannels;
            largestOutput.offer(outKeys, plural(outKeys, "key", "keys"));
            clipOutputKeys = std::max(clipOutputKeys, outKeys);
            if (o.pagePanels) {
                // its components drawn (a rotation's four quaternion components at most), each as the
                // source's curve and the output's, and the deviation strip
                const double drawn = std::max(1.0, floatsPerKey / perKey), curves = 2.0 * drawn + 1.0;
                panelTexts.push_back(kPanelFrameBytes + curves * kPanelCurveTextBytes +
                                     (drawn + 1.0) * kPanelKeyMarksBytes);
                const double decoded = 4.0 * (keys * (1.0 + floatsPerKey) + outKeys * (1.0 + outFloats));
                const double sampled = 8.0 * (kPanelColumns + 2.0 + 2.0 * keys + outKeys);
                panelDrawing =
                    std::max(panelDrawing, decoded + sampled + curves * kPanelColumns * kPanelCurvePointBytes);
            }
        }
        if (!nodes || !nodes->is_array()) continue;
        const std::vector<bool> moved = movedNodes(anim, *nodes);
        for (std::size_t n = 0; n < moved.size(); ++n) rigidMeasured[n] = rigidMeasured[n] || moved[n];
        if (!o.measure) continue;
        // The pose pass plays every measured mesh at every sampled time: the source's keys and the output's.
        const double sampledTimes = clipSourceKeys + clipOutputKeys;
        for (std::size_t n = 0; n < nodes->size(); ++n) {
            const std::optional<MeshSize> m = meshOf(double(n));
            if (!m) continue;
            double work = 0;
            if (member((*nodes)[n], "skin")) {
                work = m->vertices * (kInfluences + m->targets) * sampledTimes;
            } else if (moved[n]) {
                // A mesh without a skin that the clip moves: its sample (every vertex, up to 256) at each time,
                // the search of its vertices' tree past the sample held to the pose pass's cap, and the tree
                // built once (pose_deviation.cpp).
                const double perVertex = 1.0 + m->targets;
                const double sample = std::min(m->vertices, kRigidSample + m->targets);
                const double search = m->vertices > kRigidSample ? std::max(kRigidSearchFloor, 16.0 * sample) : 0.0;
                const double perTime = std::min(m->vertices, sample + search);
                work = perTime * perVertex * sampledTimes + (search > 0 ? m->vertices * perVertex : 0.0);
            }
            if (work == 0) continue;
            b.work += work;
            largestWork.offer(work, (m->targets ? plural(m->targets, "morph target", "morph targets") + " x " : "") +
                                        plural(m->vertices, "vertex", "vertices") + " x " +
                                        plural(sampledTimes, "time", "times"));
        }
    }
    if ((o.measure || o.reduce.active()) && nodes && nodes->is_array()) {
        // The measured meshes (which a reduction bounded by the vertices plays too) are decoded once for
        // the whole file: every node with a mesh and a skin, its morph targets' offsets one by one.
        double meshBytes = 0;
        Largest largestMesh;
        for (std::size_t n = 0; n < nodes->size(); ++n) {
            const std::optional<MeshSize> m = meshOf(double(n));
            if (!m) continue;
            double bytes = 0;
            if (member((*nodes)[n], "skin")) bytes = m->vertices * (kVertexBytes + m->targets * kMorphOffsetBytes);
            else if (rigidMeasured[n] && m->vertices > kRigidSample)
                // where the sample is not every vertex: every position and each target accessor's offsets
                // (targets naming one accessor share it), and its tree's nodes
                bytes = m->vertices * ((1.0 + m->targetAccessors) * kMorphOffsetBytes + kRigidTreeVertexBytes) +
                        kRigidTreeBoxBytes;
            if (bytes == 0) continue;
            meshBytes += bytes;
            largestMesh.offer(bytes, (m->targets ? plural(m->targets, "morph target", "morph targets") + " x " : "") +
                                         plural(m->vertices, "vertex", "vertices") + " measured");
        }
        if (meshBytes > 0) b.terms.push_back({largestMesh.what, meshBytes});
    }
    if (!unmeasuredSources.empty()) {
        const std::size_t held = std::min(unmeasuredSources.size(), std::size_t(std::max(o.threads, 1)));
        std::partial_sort(unmeasuredSources.begin(), unmeasuredSources.begin() + std::ptrdiff_t(held),
                          unmeasuredSources.end(), std::greater<>());
        sourceBytes = 0;
        for (std::size_t k = 0; k < held; ++k) sourceBytes += unmeasuredSources[k];
        sourceChannels = double(held);
    }
    if (!panelTexts.empty()) {
        // The panels the page draws (the largest, not knowing which the deviations will pick) and the rows
        // of those it lists instead.
        const std::size_t drawn = std::min(panelTexts.size(), o.pagePanels);
        std::partial_sort(panelTexts.begin(), panelTexts.begin() + std::ptrdiff_t(drawn), panelTexts.end(),
                          std::greater<>());
        double text = 0;
        for (std::size_t k = 0; k < drawn; ++k) text += panelTexts[k];
        const std::size_t rows = panelTexts.size() - drawn;
        b.pageBytes = kPageCopies * (text + double(rows) * kPageRowBytes) + panelDrawing;
        // (counted plainly: a cap of 1024 panels is not a crafted 2^10)
        b.terms.push_back({"the report page's " + std::to_string(drawn) + (drawn == 1 ? " panel" : " panels") +
                               (rows ? " and " + std::to_string(rows) + (rows == 1 ? " row" : " rows") : ""),
                           b.pageBytes});
    }
    if (materialized > 0) b.terms.push_back({largestSampler.what, materialized});
    if (sourceBytes > 0)
        b.terms.push_back(
            {plural(sourceChannels, "channel", "channels") + " x " + largestSource.what + " decoded", sourceBytes});
    if (outputBytes > 0)
        b.terms.push_back(
            {plural(outputChannels, "channel", "channels") + " x " + largestOutput.what + " written", outputBytes});
    std::stable_sort(b.terms.begin(), b.terms.end(),
                     [](const BudgetTerm& x, const BudgetTerm& y) { return x.bytes > y.bytes; });
    for (const BudgetTerm& t : b.terms) b.bytes += t.bytes;
    b.workWhat = largestWork.what;
    return b;
}

std::string budgetBytes(double bytes) {
    constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
    return bytes >= kGiB ? formatNumber(bytes / kGiB, 3) + " GB" : formatBytes(bytes);
}

void checkBudget(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o,
                 const std::filesystem::path& input) {
    const Budget b = estimateBudget(doc, chosen, o);
    const double limit = double(o.maxMemory ? o.maxMemory : defaultMaxMemory());
    std::string ways = o.retime ? "`animations` or `timing.trim` to retime less, a lower `timing.rate`"
                                : "`animations` to convert less";
    if (b.pageBytes > 0 && b.pageBytes >= 0.1 * b.bytes) ways += ", a lower `maxPanels`";
    if (b.bytes > limit) {
        // what takes the memory: the largest part, and the next when it is a good part of the rest
        std::string why = b.terms[0].what;
        if (b.terms.size() > 1 && b.terms[1].bytes >= 0.1 * b.bytes)
            why += " " + budgetBytes(b.terms[0].bytes) + ", " + b.terms[1].what + " " + budgetBytes(b.terms[1].bytes);
        throw Error(ExitCode::Usage, input.string(),
                    "this run needs about " + budgetBytes(b.bytes) + " of memory (" + why + "); the limit is " +
                        budgetBytes(limit) + " (`maxMemory`); raise `maxMemory` if the machine has it, or use " + ways);
    }
    if (b.work > o.maxWork)
        throw Error(ExitCode::Usage, input.string(),
                    "measuring this run takes about " + formatNumber(b.work, 3) + " steps (" + b.workWhat +
                        "), more than `maxWork` " + formatNumber(o.maxWork, 3) +
                        "; leave measuring out (`measure`), raise `maxWork`, or use " + ways);
}

}  // namespace retime

namespace retime {

std::uint64_t defaultMaxMemory() {
    constexpr std::uint64_t kCap = std::uint64_t(4) << 30;
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || pageSize <= 0) return kCap;
    const std::uint64_t half = std::uint64_t(pages) / 2 * std::uint64_t(pageSize);
    return std::min(kCap, half);
}

}  // namespace retime
