#include "retime/pipeline.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <tuple>

#include "retime/impl/compact.hpp"
#include "retime/impl/decode.hpp"
#include "retime/impl/encode.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/hemisphere.hpp"
#include "run/gates.hpp"
#include "read/json_check.hpp"
#include "measure/measure.hpp"
#include "core/parallel.hpp"
#include "measure/pose_player.hpp"
#include "run/batch_context.hpp"
#include "run/preflight.hpp"
#include "transform/repair_document.hpp"
#include "core/trace.hpp"

namespace retime {

namespace fs = std::filesystem;

ChannelMetric ChannelReport::metric() const { return metricOf(path, pointer, path == TargetPath::Rotation); }

namespace {

std::string nodeName(const Document& doc, int node) {
    if (node < 0 || std::size_t(node) >= arraySize(doc.json, "nodes")) return "";
    return required(doc.json, "nodes")[std::size_t(node)].value("name", std::string());
}

ChannelReport describe(const Document& doc, const Track& src, const Track& out, int channel) {
    ChannelReport cr;
    cr.channel = channel;
    cr.node = src.node;
    cr.nodeName = nodeName(doc, src.node);
    cr.path = src.path;
    cr.pointer = src.pointer;
    cr.interpolationIn = src.interpolation;
    cr.interpolationOut = out.interpolation;
    cr.keysIn = src.keyCount();
    cr.keysOut = out.keyCount();
    cr.keysUnreduced = out.keyCount();
    cr.startIn = src.startTime(), cr.endIn = src.endTime();
    cr.startOut = out.startTime(), cr.endOut = out.endTime();
    return cr;
}

void measureChannel(ChannelReport& cr, const Track& source, const Track& output, const RetimePlan& plan,
                    const JobOptions& o) {
    cr.deviation = measureDeviation(source, output, plan.map);
    applyRotationGate(cr, o);
}

// Channels that play one sampler as the same kind of value get the same curve out: it is retimed, aligned
// and measured once, by the first of them to get there (each channel still gets its own copy).
struct SharedOutputs {
    struct Entry {
        std::mutex lock;  // held by the channel making it; the others wait
        bool done = false;
        Track out;
        int flipsFixed = 0;
        std::optional<Deviation> deviation;
    };
    std::mutex lock;
    std::map<std::tuple<int, int, int, bool, std::string>, std::shared_ptr<Entry>> entries;
    std::map<int, std::size_t> users;  // channels per sampler
    SharedOutputs(const Document& doc, std::size_t ai) {
        for (std::size_t ci = 0; ci < channelCount(doc, ai); ++ci) ++users[samplerOf(doc, ai, ci)];
    }
    // Null for a sampler one channel plays.
    std::shared_ptr<Entry> find(const Track& src) {
        const auto n = users.find(src.sourceSampler);  // (not changed after construction: read unlocked)
        if (n == users.end() || n->second < 2) return nullptr;
        std::lock_guard<std::mutex> g(lock);
        const auto key = std::make_tuple(src.sourceSampler, int(src.path), src.components, src.rotation, src.pointer);
        return entries.try_emplace(key, std::make_shared<Entry>()).first->second;
    }
    static int samplerOf(const Document& doc, std::size_t ai, std::size_t ci) {
        const Json& channel = required(required(doc.json, "animations")[ai], "channels")[ci];
        const Json* sampler =
            channel.is_object() && channel.contains("sampler") ? &required(channel, "sampler") : nullptr;
        return sampler && sampler->is_number_unsigned() ? int(sampler->get<std::size_t>()) : -1;
    }
};

// Decoded, retimed, aligned (and, when nothing compacts after, measured while both curves are still in
// cache) one channel at a time, in parallel: each into its own slot, so nothing depends on the thread count.
void resampleChannels(const Document& doc, std::size_t ai, const RetimePlan& plan, const JobOptions& o,
                      const ClipTimes& clipTimes, Clip& out, AnimationReport& ar, PoseSources& sources) {
    const std::size_t nch = channelCount(doc, ai);
    const bool compacting = o.reduce.active();
    DecodeOptions decodeOptions{o.repair, clipTimes.shift()};
    decodeOptions.rebuildTimes = o.repairTimes;
    TimesCache times;
    SharedOutputs shared(doc, ai);
    out.tracks.resize(nch);
    ar.channels.resize(nch);
    parallelFor(nch, o.threads, [&](std::size_t ci) {
        Repairs repairs;
        Track src = decodeChannel(doc, ai, ci, decodeOptions, &repairs, &times);
        if (src.dropped) {
            // `repair` left it out (its key times are not finite): nothing to retime or measure.
            ChannelReport cr = describe(doc, src, src, int(ci));
            cr.keysIn = channelKeyCount(doc, ai, ci);
            cr.repairs = repairs;
            ar.channels[ci] = std::move(cr);
            out.tracks[ci] = std::move(src);
            return;
        }
        const std::shared_ptr<SharedOutputs::Entry> same = shared.find(src);
        std::unique_lock<std::mutex> sameHold;
        if (same) sameHold = std::unique_lock<std::mutex>(same->lock);
        Track t;
        if (same && same->done) {
            t = same->out;
            t.node = src.node;
        } else {
            t = o.retime ? retimeTrack(src, plan) : src;
        }
        ChannelReport cr = describe(doc, src, t, int(ci));
        cr.repairs = repairs;
        if (same && same->done) {
            cr.flipsFixed = same->flipsFixed;
            if (o.measure && !compacting) cr.deviation = same->deviation, applyRotationGate(cr, o);
        } else {
            cr.flipsFixed = alignHemispheres(t);
            if (o.measure && !compacting) measureChannel(cr, src, t, plan, o);
            if (same)
                same->out = t, same->flipsFixed = cr.flipsFixed, same->deviation = cr.deviation, same->done = true;
        }
        if (sameHold) sameHold.unlock();
        ar.channels[ci] = std::move(cr);
        out.tracks[ci] = std::move(t);
        // The pose figures play the source as a player does: rotation keys off unit length as stored.
        std::optional<Track> asStored;
        if (o.measure && repairs.normalizedRotations) {
            DecodeOptions stored = decodeOptions;
            stored.normalizeRotations = false;
            asStored = decodeChannel(doc, ai, ci, stored, nullptr, &times);
        }
        if (o.measure)
            sources.keep(doc, ai, ci, std::move(src), !compacting && !repairs.any(), times, std::move(asStored));
    });
}

// Compact output (compact.hpp), then each channel measured against its source and against the
// unreduced output (what reduction itself cost).
void compactChannels(const Document& doc, const RetimePlan& plan, const JobOptions& o, MeasureScene& scene,
                     const std::vector<double>& worldScales, Clip& out, AnimationReport& ar,
                     const PoseSources& sources) {
    const std::vector<Track> unreduced = std::move(out.tracks);
    const Rig& rig = scene.rig();
    // The vertices bound the reduction when asked to, and when no tolerance was given (compact.hpp).
    const bool byVertex = o.reduce.enabled && (o.reduce.vertexTolerance || !o.reduce.given.any());
    const CompactScene cs{&rig,
                          byVertex ? &scene.skins() : nullptr,
                          o.reduce.given.translation ? 0.0 : sceneDiagonal(doc, rig),
                          worldScales,
                          compressedBytes,
                          [&scene](int mesh) -> const RigidMesh& { return scene.rigidMesh(mesh); }};
    const CompactResult done = compactTracks(unreduced, out.tracks, o.reduce, cs, o.threads);
    for (std::size_t ci = 0; ci < done.channels.size(); ++ci)
        ar.channels[ci].constant = done.channels[ci].constant, ar.channels[ci].dropped = done.channels[ci].dropped;
    ar.compaction = done.skins;
    ar.compactionMeshes = done.meshes;
    checkVertexToleranceGate(ar, done, o);
    if (!o.measure) return;
    parallelFor(out.tracks.size(), o.threads, [&](std::size_t ci) {
        ChannelReport& cr = ar.channels[ci];
        const Track& t = out.tracks[ci];
        if (unreduced[ci].keyCount() == 0) return;  // left out by `repair`: nothing plays
        if (!t.dropped) {
            measureChannel(cr, sources.decoded(ci), t, plan, o);
            cr.reductionDeviation = measureDeviation(unreduced[ci], t, TimeMap{});
            checkToleranceGate(cr, unreduced[ci], o, worldScales, done);
            return;
        }
        // the rest value plays instead: measured as a one-key channel holding it
        Track held = unreduced[ci];
        held.times = {held.times.front()};
        held.values = restValue(rig.nodes[std::size_t(held.node)], held);
        measureChannel(cr, sources.decoded(ci), held, plan, o);
    });
}

// Every channel of the animation played over the rig, source against output: the skins' and props'
// figures, and the vertex gate.
void measurePose(const RetimePlan& plan, const JobOptions& o, MeasureScene& scene, const Clip& out, AnimationReport& ar,
                 const PoseSources& sources) {
    std::vector<const Track*> played;
    for (const Track& x : out.tracks)
        if (!x.dropped) played.push_back(&x);
    ar.pose = measurePoseDeviation(scene.rig(), scene.skins(), scene.shells(), sources.held(), played, plan, o.threads,
                                   sources.stored(),
                                   [&scene](int mesh) -> const RigidMesh& { return scene.rigidMesh(mesh); });
    checkVertexGate(ar, o);
}

// One selected animation through the stages: resample, compact, measure.
Clip processAnimation(const Document& doc, std::size_t ai, const JobOptions& o, const ClipTimes& clipTimes,
                      const fs::path& input, MeasureScene& scene, AnimationReport& ar) {
    StageTimer timer;
    // Convert plays the source as it is: the identity plan over the clip's range.
    const RetimePlan plan = planFor(doc, ai, o.retime ? o.timing : RetimeOptions{}, input, o.repair, o.repairTimes);
    Clip out;
    out.name = ar.name;
    out.sourceIndex = int(ai);
    PoseSources sources(o.measure ? channelCount(doc, ai) : 0);
    resampleChannels(doc, ai, plan, o, clipTimes, out, ar, sources);
    // Translations are measured in their own units; what a parent's scale makes of them in the scene's
    // is what tolerances and the report speak of.
    std::vector<double> worldScales;
    if (o.measure || o.reduce.active()) {
        std::vector<const Track*> played;
        for (const Track& t : out.tracks)
            if (t.keyCount()) played.push_back(&t);  // (a channel `repair` left out has none)
        worldScales = largestParentScales(scene.rig(), played);
        for (std::size_t ci = 0; ci < out.tracks.size(); ++ci)
            if (out.tracks[ci].node >= 0 && std::size_t(out.tracks[ci].node) < worldScales.size() &&
                ar.channels[ci].metric().tolerance == ToleranceKind::Translation)
                ar.channels[ci].worldScale = worldScales[std::size_t(out.tracks[ci].node)];
    }
    if (o.reduce.active()) compactChannels(doc, plan, o, scene, worldScales, out, ar, sources);
    for (std::size_t ci = 0; ci < out.tracks.size(); ++ci)
        ar.channels[ci].keysOut = out.tracks[ci].dropped ? 0 : out.tracks[ci].keyCount();
    timer.lap("channels");
    if (o.measure) measurePose(plan, o, scene, out, ar, sources);
    timer.lap("pose");
    return out;
}

bool anyOf(const std::vector<bool>& v) { return std::find(v.begin(), v.end(), true) != v.end(); }

}  // namespace

namespace {

// Everything between reading and writing: the selected animations retimed, compacted and measured, the
// gates checked, and the document's animations replaced by the new ones. `input` names the file in
// messages.
void runDocument(Document& doc, const JobOptions& o, const fs::path& input, FileReport& report, bool keepOutputOnGate) {
    std::vector<std::string> names;
    for (std::size_t ai = 0; ai < animationCount(doc); ++ai) names.push_back(animationName(doc, ai));
    const std::set<std::size_t> chosen = selectAnimations(names, o.animations, input.string());
    std::vector<Clip> outClips;
    // Repairs outside the animations, before anything is measured: the source is then played as a player
    // plays it (normalized weights, a matrix taken apart), and so is the output. Undone if the run stops.
    std::optional<Document> asRead;
    if (o.repair) asRead = doc;
    struct Restore {
        Document& doc;
        std::optional<Document>& asRead;
        ~Restore() {
            if (asRead) doc = std::move(*asRead);
        }
    } restore{doc, asRead};
    MeasureScene scene(doc);
    try {
        if (o.repair) report.documentRepairs = repairDocument(doc);
        const std::vector<ClipTimes> clipTimes = checkClipTimes(doc, chosen, o, input);
        checkOutputSize(doc, chosen, o, input);
        for (std::size_t ai = 0; ai < names.size(); ++ai) {
            AnimationReport& ar = report.animations.emplace_back();
            ar.index = int(ai);
            ar.name = names[ai];
            ar.selected = chosen.count(ai) > 0;
            if (!ar.selected) continue;
            outClips.push_back(processAnimation(doc, ai, o, clipTimes[ai], input, scene, ar));
            for (const ChannelReport& cr : ar.channels)
                report.maxErrorExceeded |= cr.exceedsMaxError, report.toleranceExceeded |= cr.exceedsTolerance;
            for (const ChannelReport& cr : ar.channels) report.maxWeightErrorExceeded |= cr.exceedsMaxWeightError;
            report.toleranceExceeded |= ar.vertexToleranceExceeded;
            report.maxVertexErrorExceeded |= anyOf(ar.skinExceeds) || anyOf(ar.nodeExceeds) || anyOf(ar.meshExceeds);
        }
    } catch (const InputError& e) {
        throw Error(ExitCode::BadInput, input.string(), e.what());
    } catch (const Json::exception& e) {
        throw Error(ExitCode::BadInput, input.string(), std::string("malformed glTF: ") + e.what());
    } catch (const Error& e) {
        if (!e.path.empty()) throw;
        throw Error(e.code, input.string(), e.what());  // a stage's error, about this file
    }
    report.animationBytesIn = animationBytes(doc, chosen);
    if (report.maxErrorExceeded || report.maxVertexErrorExceeded || report.toleranceExceeded ||
        report.maxWeightErrorExceeded) {
        std::string message = gateMessage(report, o);
        if (keepOutputOnGate) report.gateOutput = std::make_shared<const std::vector<Clip>>(std::move(outClips));
        throw GateError(std::move(message), std::move(report));
    }
    StageTimer timer;
    // (the document's new buffer holds the clips' tracks from here, to the writing)
    report.animationBytesOut = encodeAnimations(doc, std::move(outClips), EncodeOptions{o.reduce.compression});
    timer.lap("encode");
    asRead.reset();  // done: the document keeps its repairs
}

}  // namespace

FileTotals FileReport::totals() const {
    FileTotals t;
    auto raise = [](std::optional<double>& to, double v) { to = std::max(to.value_or(v), v); };
    for (const AnimationReport& a : animations) {
        if (!a.selected) continue;
        for (const ChannelReport& c : a.channels) {
            t.keysIn += c.keysIn, t.keysOut += c.keysOut;
            if (!c.deviation) continue;
            if (std::string(c.unit()) == "degrees")
                t.maxRotationDegrees = std::max(t.maxRotationDegrees, c.deviation->max);
            if (c.path == TargetPath::Weights) raise(t.maxWeightDeviation, c.deviation->max);
        }
        if (a.pose) {
            for (const SkinDeviation& s : a.pose->skins) raise(t.maxVertexDeviation, s.max);
            for (const NodeDeviation& n : a.pose->nodes) raise(t.maxNodeDisplacement, n.shell);
            for (const MeshDeviation& m : a.pose->meshes) raise(t.maxMeshVertexDeviation, m.max);
            for (const MeshDeviation& m : a.pose->meshes)
                if (m.morphed) raise(t.maxMorphedVertexDeviation, m.max);
            for (const SkinDeviation& s : a.pose->skins)
                if (s.morphed) raise(t.maxMorphedVertexDeviation, s.max);
        }
    }
    t.animationBytesIn = animationBytesIn, t.animationBytesOut = animationBytesOut;
    return t;
}

FileReport run(Document& doc, const JobOptions& o) {
    FileReport report;
    const fs::path label = doc.source.empty() || doc.source == "-" ? fs::path("<memory>") : doc.source;
    report.input = label.string();
    runDocument(doc, o, label, report, false);
    return report;
}

FileReport processFile(const fs::path& input, const fs::path& output, const JobOptions& o) {
    return processFile(input, output, o, BatchContext{});
}

FileReport processFile(const fs::path& input, const fs::path& output, const JobOptions& o, const BatchContext& batch) {
    FileReport report;
    report.input = input == "-" ? "<stdin>" : input.string();
    report.output = output == "-" ? "<stdout>" : output.string();
    if (output != "-" && input != "-" && !o.inPlace && samePath(input, output))
        throw Error(ExitCode::Usage, output.string(), "output is the input file; `inPlace` allows overwriting it");
    if (output != "-" && !formatOf(output))
        throw Error(ExitCode::Usage, output.string(), "output must end in .gltf or .glb");

    Document doc = readDocument(input, o.read);
    checkOutputPaths(doc, output, o);
    runDocument(doc, o, input, report, batch.keepOutputOnGate);
    StageTimer timer;
    WriteOptions write = o.write;
    write.replacesSource = o.inPlace && samePath(input, output);
    write.claims = batch.claims;
    write.warnings = &report.warnings;
    report.writtenFiles = writeDocument(doc, output, write);
    timer.lap("write");
    report.written = true;
    return report;
}

}  // namespace retime
