#include "retime/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "retime/format.hpp"
#include "retime/manifest.hpp"

namespace retime {

static Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

namespace {

// Key counts, flips and the worst deviation per unit, over an animation or a whole file.
struct Totals {
    std::size_t channels = 0, keysIn = 0, keysOut = 0;
    int flips = 0;
    std::map<std::string, double> worst;

    void add(const ChannelReport& c) {
        ++channels, keysIn += c.keysIn, keysOut += c.keysOut, flips += c.flipsFixed;
        if (c.deviation) worst[c.unit()] = std::max(worst[c.unit()], c.deviation->max * c.worldScale);
    }
    void add(const Totals& t) {
        channels += t.channels, keysIn += t.keysIn, keysOut += t.keysOut, flips += t.flips;
        for (auto& [unit, v] : t.worst) worst[unit] = std::max(worst[unit], v);
    }
    Json json() const {
        Json j = {{"channels", channels}, {"keysIn", keysIn}, {"keysOut", keysOut}, {"hemisphereFlipsFixed", flips}};
        if (!worst.empty()) {
            Json dev = Json::object();
            for (auto& [unit, v] : worst) dev[unit] = v;
            j["maxDeviation"] = std::move(dev);
        }
        return j;
    }
};

// The worst skin, mesh and prop of an animation or a file, and the worst skin or mesh whose morph weights
// play (its figure: `morphed`).
struct PoseTotals {
    const SkinDeviation* skin = nullptr;
    const NodeDeviation* node = nullptr;
    const MeshDeviation* mesh = nullptr;
    std::optional<double> morphed;
    double morphedAt = 0.0;
    void raiseMorphed(double v, double at) {
        if (!morphed || v > *morphed) morphed = v, morphedAt = at;
    }
    void add(const AnimationReport& a) {
        if (!a.pose) return;
        for (const SkinDeviation& d : a.pose->skins) {
            if (!skin || d.max > skin->max) skin = &d;
            if (d.morphed) raiseMorphed(d.max, d.atTime);
        }
        for (const NodeDeviation& d : a.pose->nodes)
            if (!node || d.shell > node->shell) node = &d;
        for (const MeshDeviation& d : a.pose->meshes) {
            if (!mesh || d.max > mesh->max) mesh = &d;
            if (d.morphed) raiseMorphed(d.max, d.atTime);
        }
    }
    void add(const PoseTotals& t) {
        if (t.skin && (!skin || t.skin->max > skin->max)) skin = t.skin;
        if (t.node && (!node || t.node->shell > node->shell)) node = t.node;
        if (t.mesh && (!mesh || t.mesh->max > mesh->max)) mesh = t.mesh;
        if (t.morphed) raiseMorphed(*t.morphed, t.morphedAt);
    }
    void into(Json& j) const {
        if (skin)
            j["maxVertexDeviation"] = {{"value", number(skin->max)},
                                       {"unit", "units"},
                                       {"relative", number(skin->relative())},
                                       {"skin", skin->skin},
                                       {"atTime", number(skin->atTime)}};
        if (node)
            j["maxNodeDisplacement"] = {{"shell", number(node->shell)},
                                        {"origin", number(node->origin)},
                                        {"unit", "units"},
                                        {"node", node->node},
                                        {"atTime", number(node->atTime)}};
        if (mesh)
            j["maxMeshVertexDeviation"] = {
                {"value", number(mesh->max)}, {"unit", "units"},    {"relative", number(mesh->relative())},
                {"node", mesh->node},         {"mesh", mesh->mesh}, {"atTime", number(mesh->atTime)}};
        if (morphed)
            j["maxMorphedVertexDeviation"] = {
                {"value", number(*morphed)}, {"unit", "units"}, {"atTime", number(morphedAt)}};
    }
};

// The figure every vertex entry (a skin's, a mesh's) starts its "maxDisplacement" with; the caller adds
// what is its own after it.
template <class VertexDeviation>
Json vertexDisplacement(const VertexDeviation& d) {
    return {{"value", number(d.max)},           {"unit", "units"},
            {"relative", number(d.relative())}, {"diagonal", number(d.diagonal)},
            {"atTime", number(d.atTime)},       {"vertex", d.vertex}};
}

// One pose list as JSON: `entry` writes each entry, then the gate's mark where it exceeds maxVertexError.
template <class PoseEntry, class EntryJson>
Json poseEntries(const std::vector<PoseEntry>& list, const std::vector<bool>& exceeds, EntryJson entry) {
    Json out = Json::array();
    for (std::size_t i = 0; i < list.size(); ++i) {
        Json j = entry(list[i]);
        if (i < exceeds.size() && exceeds[i]) j["exceedsMaxVertexError"] = true;
        out.push_back(std::move(j));
    }
    return out;
}

Json poseJson(const AnimationReport& a, Json& ja) {
    ja["skins"] = poseEntries(a.pose->skins, a.skinExceeds, [](const SkinDeviation& d) {
        Json figure = vertexDisplacement(d);
        figure["joint"] = d.joint;
        return Json{{"skin", d.skin}, {"name", d.name}, {"node", d.node}, {"maxDisplacement", std::move(figure)}};
    });
    ja["props"] = poseEntries(a.pose->nodes, a.nodeExceeds, [](const NodeDeviation& d) {
        return Json{{"node", d.node},
                    {"nodeName", d.name},
                    {"maxDisplacement",
                     {{"origin", number(d.origin)},
                      {"shell", number(d.shell)},
                      {"shellDistance", number(d.shellDistance)},
                      {"unit", "units"},
                      {"atTime", number(d.atTime)}}}};
    });
    // (only where there are some, so that reports of files without them keep their bytes)
    if (!a.pose->meshes.empty())
        ja["meshes"] = poseEntries(a.pose->meshes, a.meshExceeds, [](const MeshDeviation& d) {
            Json figure = vertexDisplacement(d);
            figure["sampledVertices"] = d.sampledVertices, figure["vertices"] = d.vertices;
            Json j = {{"node", d.node},
                      {"nodeName", d.name},
                      {"mesh", d.mesh},
                      {"movedBy", d.movedBy >= 0 ? Json(d.movedBy) : Json(nullptr)},
                      {"maxDisplacement", std::move(figure)}};
            if (d.morphed) j["morphed"] = true;
            return j;
        });
    return ja;
}

Json channelJson(const ChannelReport& c) {
    Json jc = Json::object();
    jc["channel"] = c.channel;
    jc["node"] = c.node >= 0 ? Json(c.node) : Json(nullptr);
    jc["nodeName"] = c.nodeName;
    jc["path"] = toString(c.path);
    if (!c.pointer.empty()) jc["pointer"] = c.pointer;
    jc["interpolation"] = {{"in", toString(c.interpolationIn)}, {"out", toString(c.interpolationOut)}};
    jc["keys"] = {{"in", c.keysIn}, {"out", c.keysOut}};
    if (c.keysUnreduced != c.keysOut || c.constant || c.dropped) jc["keys"]["unreduced"] = c.keysUnreduced;
    if (c.constant) jc["constant"] = true;
    if (c.dropped) jc["dropped"] = true;
    jc["start"] = {{"in", number(c.startIn)}, {"out", number(c.startOut)}};
    jc["end"] = {{"in", number(c.endIn)}, {"out", number(c.endOut)}};
    jc["hemisphereFlipsFixed"] = c.flipsFixed;
    if (c.repairs.any())
        jc["repairs"] = {{"duplicateTimes", c.repairs.duplicateTimes},
                         {"invalidValues", c.repairs.invalidValues},
                         {"normalizedRotations", c.repairs.normalizedRotations}};
    if (c.repairs.droppedChannels)
        jc["repairs"]["nonFiniteTimes"] = c.repairs.nonFiniteTimes, jc["repairs"]["dropped"] = true;
    if (c.repairs.timeShift != 0) jc["repairs"]["timeShift"] = number(c.repairs.timeShift);
    if (c.repairs.rebuildRate) jc["repairs"]["rebuiltTimesFps"] = c.repairs.rebuildRate->toString();
    // Translations in the scene's units (at most the parent's largest scale times the local figure),
    // with the local figure beside them where a parent scales.
    auto figure = [&](const Deviation& d) {
        Json j = {{"value", number(d.max * c.worldScale)}, {"unit", c.unit()}, {"atTime", number(d.atTime)}};
        if (c.worldScale != 1.0) j["localValue"] = number(d.max), j["worldScale"] = number(c.worldScale);
        return j;
    };
    if (c.deviation) jc["maxDeviation"] = figure(*c.deviation);
    if (c.reductionDeviation) jc["reductionDeviation"] = figure(*c.reductionDeviation);
    if (c.exceedsMaxError) jc["exceedsMaxError"] = true;
    if (c.exceedsMaxWeightError) jc["exceedsMaxWeightError"] = true;
    if (c.exceedsTolerance) jc["exceedsTolerance"] = true;
    return jc;
}

}  // namespace

Json fileReportJson(const FileReport& r) {
    Json f = Json::object();
    f["input"] = r.input;
    f["output"] = r.output;
    f["status"] = fileStatus(r);
    Json anims = Json::array();
    Totals fileTotals;
    PoseTotals filePose;
    for (const AnimationReport& a : r.animations) {
        Json ja = {{"index", a.index}, {"name", a.name}, {"selected", a.selected}};
        Json channels = Json::array();
        Totals totals;
        for (const ChannelReport& c : a.channels) {
            channels.push_back(channelJson(c));
            totals.add(c);
        }
        ja["channels"] = std::move(channels);
        if (a.pose) poseJson(a, ja);
        if (!a.compaction.empty()) {
            // The compacted pose against the unreduced one, per skin: what the vertex bound held it to.
            Json bound = Json::array();
            for (const CompactResult::Skin& s : a.compaction)
                bound.push_back({{"skin", s.deviation.skin},
                                 {"value", number(s.deviation.max)},
                                 {"limit", number(s.limit)},
                                 {"fraction", number(s.limit > 0.0 ? s.deviation.max / s.limit : 0.0)},
                                 {"atFloor", s.atFloor},
                                 {"unit", "units"},
                                 {"atTime", number(s.deviation.atTime)},
                                 {"vertex", s.deviation.vertex}});
            ja["compactionVertexDeviation"] = std::move(bound);
        }
        if (!a.compactionMeshes.empty()) {
            // The same per mesh without a skin that the animation moves, at its sampled vertices.
            Json bound = Json::array();
            for (const CompactResult::Mesh& m : a.compactionMeshes)
                bound.push_back({{"mesh", m.deviation.mesh},
                                 {"node", m.deviation.node},
                                 {"value", number(m.deviation.max)},
                                 {"limit", number(m.limit)},
                                 {"fraction", number(m.limit > 0.0 ? m.deviation.max / m.limit : 0.0)},
                                 {"atFloor", m.atFloor},
                                 {"unit", "units"},
                                 {"atTime", number(m.deviation.atTime)},
                                 {"vertex", m.deviation.vertex}});
            ja["compactionMeshDeviation"] = std::move(bound);
        }
        if (a.vertexToleranceExceeded) ja["exceedsVertexTolerance"] = true;
        Json jt = totals.json();
        PoseTotals pose;
        pose.add(a);
        pose.into(jt);
        ja["totals"] = std::move(jt);
        fileTotals.add(totals);
        filePose.add(pose);
        anims.push_back(std::move(ja));
    }
    f["animations"] = std::move(anims);
    if (const Repairs& d = r.documentRepairs; d.any())  // the file's own, outside its animations
        f["repairs"] = {{"normalizedWeights", d.normalizedWeights},
                        {"unrepairedWeights", d.unrepairedWeights},
                        {"inverseBindRows", d.inverseBindRows},
                        {"matrixNodes", d.matrixNodes}};
    if (r.written || r.animationBytesOut)
        f["animationBytes"] = {{"in", r.animationBytesIn}, {"out", r.animationBytesOut}};
    Json ft = fileTotals.json();
    filePose.into(ft);
    f["totals"] = std::move(ft);
    return f;
}

Json runReportJson(const RunInfo& info, const std::vector<Json>& files) {
    Json j = Json::object();
    j["tool"] = "gltf-retime";
    j["version"] = info.version;
    j["command"] = info.command;
    j["options"] = info.options;
    j["files"] = files;
    return j;
}

std::string summary(const FileReport& r) {
    Totals t;
    Repairs repairs = r.documentRepairs;
    std::size_t selected = 0;
    const AnimationReport* worstAnimation = nullptr;
    const ChannelReport* worst = nullptr;
    PoseTotals pose;
    const AnimationReport* skinAnimation = nullptr;
    const AnimationReport* meshAnimation = nullptr;
    for (const AnimationReport& a : r.animations) {
        selected += a.selected;
        for (const ChannelReport& c : a.channels) {
            t.add(c);
            repairs += c.repairs;
            if (c.deviation && std::string(c.unit()) == "degrees" &&
                (!worst || c.deviation->max > worst->deviation->max))
                worst = &c, worstAnimation = &a;
        }
        const SkinDeviation* before = pose.skin;
        const MeshDeviation* meshBefore = pose.mesh;
        pose.add(a);
        if (pose.skin != before) skinAnimation = &a;
        if (pose.mesh != meshBefore) meshAnimation = &a;
    }
    // Names, pointers and paths come from files and the summary goes to a terminal: each is escaped as it
    // is put in, so that none can break the summary's own lines.
    const auto shown = [](const std::string& text) { return escapeForTerminal(text); };
    std::string s = shown(r.input) + ": " + std::to_string(selected) + " of " + std::to_string(r.animations.size()) +
                    " animations, " + std::to_string(t.channels) + " channels, " + std::to_string(t.keysIn) + " -> " +
                    std::to_string(t.keysOut) + " keys, " + std::to_string(t.flips) + " hemisphere flips fixed\n";
    std::string figures;
    if (worst && worst->deviation)
        figures = "max rotation deviation " + formatNumber(worst->deviation->max, 3) + " deg (" +
                  (worstAnimation->name.empty() ? "animation " + std::to_string(worstAnimation->index)
                                                : "'" + shown(worstAnimation->name) + "'") +
                  ", " + (worst->nodeName.empty() ? "node " + std::to_string(worst->node) : shown(worst->nodeName)) +
                  " " + (worst->pointer.empty() ? toString(worst->path) : shown(worst->pointer)) + ")";
    const auto animationText = [&](const AnimationReport& a) {
        return a.name.empty() ? "animation " + std::to_string(a.index) : "'" + shown(a.name) + "'";
    };
    // The worst vertex: of a skin, or of a mesh without one where that moves further.
    const bool meshWorst = pose.mesh && (!pose.skin || pose.mesh->max > pose.skin->max);
    if (pose.skin && !meshWorst)
        figures +=
            (figures.empty() ? "" : "; ") + std::string("max vertex deviation ") + formatNumber(pose.skin->max, 3) +
            " units (" + formatNumber(100.0 * pose.skin->relative(), 3) + " % of skin " +
            (pose.skin->name.empty() ? std::to_string(pose.skin->skin) : "'" + shown(pose.skin->name) + "'") + ", " +
            (skinAnimation->name.empty() ? "animation " + std::to_string(skinAnimation->index)
                                         : "'" + shown(skinAnimation->name) + "'") +
            ")";
    else if (meshWorst)
        figures +=
            (figures.empty() ? "" : "; ") + std::string("max vertex deviation ") + formatNumber(pose.mesh->max, 3) +
            " units (" + formatNumber(100.0 * pose.mesh->relative(), 3) + " % of mesh " +
            std::to_string(pose.mesh->mesh) + " on " +
            (pose.mesh->name.empty() ? "node " + std::to_string(pose.mesh->node) : "'" + shown(pose.mesh->name) + "'") +
            ", " + animationText(*meshAnimation) + ")";
    else if (pose.node)
        figures += (figures.empty() ? "" : "; ") + std::string("max node displacement ") +
                   formatNumber(pose.node->shell, 3) + " units at " + formatNumber(pose.node->shellDistance, 3) +
                   " from " +
                   (pose.node->name.empty() ? "node " + std::to_string(pose.node->node) : shown(pose.node->name));
    // Morph weights: the largest weight deviation, and how far the vertices they morph move.
    if (const FileTotals totals = r.totals(); totals.maxWeightDeviation)
        figures += (figures.empty() ? "" : "; ") + std::string("max weight deviation ") +
                   formatNumber(*totals.maxWeightDeviation, 3) +
                   (pose.morphed ? ", morphed vertices " + formatNumber(*pose.morphed, 3) + " units" : "");
    if (!figures.empty()) s += "  " + figures + "\n";
    if (r.animationBytesIn && r.animationBytesOut && r.animationBytesOut != r.animationBytesIn) {
        std::size_t constants = 0, dropped = 0;
        for (const AnimationReport& a : r.animations)
            for (const ChannelReport& c : a.channels) constants += c.constant, dropped += c.dropped;
        s += "  animation data " + formatBytes(double(r.animationBytesIn)) + " -> " +
             formatBytes(double(r.animationBytesOut)) +
             (constants ? ", " + std::to_string(constants) + " constant channels" +
                              (dropped ? " (" + std::to_string(dropped) + " dropped)" : "")
                        : "") +
             "\n";
    }
    if (repairs.any()) s += "  repaired: " + shown(describeRepairs(repairs)) + "\n";
    s += r.written ? "  wrote " + shown(r.output) + "\n" : "  nothing written\n";
    return s;
}

}  // namespace retime
