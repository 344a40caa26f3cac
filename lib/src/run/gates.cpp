#include "run/gates.hpp"

#include <algorithm>

#include "retime/impl/compact.hpp"
#include "retime/format.hpp"
#include "core/lookup.hpp"
#include "core/pointer_targets.hpp"

namespace retime {

namespace {

bool exceeds(double value, double reference, const JobOptions& o) {
    const double limit = o.maxVertexRelative ? *o.maxVertexError * reference : *o.maxVertexError;
    return !(value <= limit);
}

std::string animationLabel(const AnimationReport& a) { return entryLabel("animation", std::size_t(a.index), a.name); }

std::string nodeLabel(int node, const std::string& name) { return entryLabel("node", std::size_t(node), name); }

}  // namespace

void checkVertexGate(AnimationReport& ar, const JobOptions& o) {
    ar.skinExceeds.assign(ar.pose->skins.size(), false);
    ar.nodeExceeds.assign(ar.pose->nodes.size(), false);
    ar.meshExceeds.assign(ar.pose->meshes.size(), false);
    if (!o.maxVertexError) return;
    for (std::size_t i = 0; i < ar.pose->meshes.size(); ++i)
        ar.meshExceeds[i] = exceeds(ar.pose->meshes[i].max, ar.pose->meshes[i].diagonal, o);
    for (std::size_t i = 0; i < ar.pose->skins.size(); ++i)
        ar.skinExceeds[i] = exceeds(ar.pose->skins[i].max, ar.pose->skins[i].diagonal, o);
    for (std::size_t i = 0; i < ar.pose->nodes.size(); ++i)
        ar.nodeExceeds[i] = exceeds(ar.pose->nodes[i].shell, 2.0 * ar.pose->nodes[i].shellDistance, o);
}

std::string gateMessage(const FileReport& r, const JobOptions& o) {
    std::string out;
    // The weights channel farthest past --max-weight-error, and how many are.
    auto weightGate = [&] {
        const AnimationReport* wa = nullptr;
        const ChannelReport* wc = nullptr;
        std::size_t count = 0;
        for (const AnimationReport& a : r.animations)
            for (const ChannelReport& c : a.channels)
                if (c.exceedsMaxWeightError && (++count, !wc || c.deviation->max > wc->deviation->max))
                    wa = &a, wc = &c;
        if (!wc) return std::string();
        return "morph weight deviation " + formatNumber(wc->deviation->max) + " exceeds `maxWeightError` " +
               formatNumber(*o.maxWeightError) + ": " + animationLabel(*wa) + ", " + nodeLabel(wc->node, wc->nodeName) +
               " " + (wc->pointer.empty() ? toString(wc->path) : wc->pointer) + " at " +
               formatNumber(wc->deviation->atTime) + " s" +
               (count > 1 ? " (" + std::to_string(count) + " channels exceed)" : "");
    };
    if (r.maxErrorExceeded) {
        const AnimationReport* wa = nullptr;
        const ChannelReport* wc = nullptr;
        std::size_t count = 0;
        for (const AnimationReport& a : r.animations)
            for (const ChannelReport& c : a.channels)
                if (c.exceedsMaxError) {
                    ++count;
                    if (!wc || !(c.deviation->max * c.metric().degreesPerUnit <=
                                 wc->deviation->max * wc->metric().degreesPerUnit))
                        wa = &a, wc = &c;
                }
        out = "rotation deviation " + formatNumber(wc->deviation->max * wc->metric().degreesPerUnit) +
              " degrees exceeds `maxErrorDegrees` " + formatNumber(*o.maxErrorDegrees) + ": " + animationLabel(*wa) +
              ", " + nodeLabel(wc->node, wc->nodeName) + " " +
              (wc->pointer.empty() ? toString(wc->path) : wc->pointer) + " at " + formatNumber(wc->deviation->atTime) +
              " s" + (count > 1 ? " (" + std::to_string(count) + " channels exceed)" : "");
    }
    if (r.toleranceExceeded) {
        // The worst channel past its tolerance, relative to it, and the worst skin past its vertex bound.
        const AnimationReport* wa = nullptr;
        const ChannelReport* wc = nullptr;
        std::size_t count = 0;
        for (const AnimationReport& a : r.animations)
            for (const ChannelReport& c : a.channels)
                if (c.exceedsTolerance && (++count, !wc || c.reductionDeviation->max * c.worldScale >
                                                               wc->reductionDeviation->max * wc->worldScale))
                    wa = &a, wc = &c;
        static const char* field[] = {"reduce.tolerances.rotationDegrees", "reduce.tolerances.translation",
                                      "reduce.tolerances.scale", "reduce.tolerances.weights",
                                      "reduce.tolerances.rotationDegrees"};
        if (wc)
            out += (out.empty() ? "" : "; ") + std::string("compacted ") +
                   (wc->pointer.empty() ? toString(wc->path) : wc->pointer) + " deviates " +
                   formatNumber(wc->reductionDeviation->max * wc->worldScale) + " " + wc->unit() +
                   " from the unreduced output, past `" + field[int(wc->metric().tolerance)] + "`" +
                   (o.reduce.quantizeBits ? " (quantized to " + std::to_string(o.reduce.quantizeBits) + " bits)" : "") +
                   ": " + animationLabel(*wa) + ", " + nodeLabel(wc->node, wc->nodeName) + " at " +
                   formatNumber(wc->reductionDeviation->atTime) + " s" +
                   (count > 1 ? " (" + std::to_string(count) + " channels exceed)" : "");
        for (const AnimationReport& a : r.animations) {
            if (!a.vertexToleranceExceeded) continue;
            bool named = false;  // the first skin past its limit, else the first mesh
            for (const CompactResult::Skin& s : a.compaction)
                if (!(s.deviation.max <= s.limit * (1.0 + 1e-9))) {
                    out += (out.empty() ? "" : "; ") + std::string("compacted vertex deviation ") +
                           formatNumber(s.deviation.max) + " units exceeds " +
                           (o.reduce.vertexTolerance ? std::string("`reduce.vertexTolerance`")
                                                     : std::string("the default vertex bound of `reduce.enabled`")) +
                           " (" + formatNumber(s.limit) + " units for " +
                           entryLabel("skin", std::size_t(s.deviation.skin), s.deviation.name) + ")" +
                           (o.reduce.quantizeBits
                                ? " with rotations quantized to " + std::to_string(o.reduce.quantizeBits) + " bits"
                                : "") +
                           ": " + animationLabel(a) + ", vertex " + std::to_string(s.deviation.vertex) + " at " +
                           formatNumber(s.deviation.atTime) + " s";
                    named = true;
                    break;
                }
            for (const CompactResult::Mesh& m : a.compactionMeshes)
                if (!named && !(m.deviation.max <= m.limit * (1.0 + 1e-9))) {
                    out += (out.empty() ? "" : "; ") + std::string("compacted vertex deviation ") +
                           formatNumber(m.deviation.max) + " units exceeds " +
                           (o.reduce.vertexTolerance ? std::string("`reduce.vertexTolerance`")
                                                     : std::string("the default vertex bound of `reduce.enabled`")) +
                           " (" + formatNumber(m.limit) + " units for mesh " + std::to_string(m.deviation.mesh) +
                           " on " + nodeLabel(m.deviation.node, m.deviation.name) + ")" +
                           (o.reduce.quantizeBits
                                ? " with rotations quantized to " + std::to_string(o.reduce.quantizeBits) + " bits"
                                : "") +
                           ": " + animationLabel(a) + ", vertex " + std::to_string(m.deviation.vertex) + " at " +
                           formatNumber(m.deviation.atTime) + " s";
                    break;
                }
            break;
        }
    }
    if (r.maxVertexErrorExceeded) {
        // the gate's limit as given: units, or a percentage of each skin's or mesh's size
        const std::string limit = formatNumber(o.maxVertexRelative ? 100.0 * *o.maxVertexError : *o.maxVertexError) +
                                  (o.maxVertexRelative ? "%" : "");
        std::string worst;
        double worstValue = -1;
        std::size_t count = 0;
        for (const AnimationReport& a : r.animations) {
            if (!a.pose) continue;
            for (std::size_t i = 0; i < a.pose->skins.size(); ++i) {
                if (!a.skinExceeds[i]) continue;
                ++count;
                const SkinDeviation& d = a.pose->skins[i];
                if (d.max > worstValue)
                    worstValue = d.max,
                    worst = "vertex deviation " + formatNumber(d.max) + " units (" +
                            formatNumber(100.0 * d.relative()) + " % of the skin's size) exceeds `maxVertexError` " +
                            limit + ": " + animationLabel(a) + ", " + entryLabel("skin", std::size_t(d.skin), d.name) +
                            ", vertex " + std::to_string(d.vertex) + " (joint " + std::to_string(d.joint) + ") at " +
                            formatNumber(d.atTime) + " s";
            }
            for (std::size_t i = 0; i < a.pose->meshes.size(); ++i) {
                if (!a.meshExceeds[i]) continue;
                ++count;
                const MeshDeviation& d = a.pose->meshes[i];
                if (d.max > worstValue)
                    worstValue = d.max, worst = "vertex deviation " + formatNumber(d.max) + " units (" +
                                                formatNumber(100.0 * d.relative()) +
                                                " % of the mesh's size) exceeds `maxVertexError` " + limit + ": " +
                                                animationLabel(a) + ", mesh " + std::to_string(d.mesh) + " on " +
                                                nodeLabel(d.node, d.name) + ", vertex " + std::to_string(d.vertex) +
                                                " at " + formatNumber(d.atTime) + " s";
            }
            for (std::size_t i = 0; i < a.pose->nodes.size(); ++i) {
                if (!a.nodeExceeds[i]) continue;
                ++count;
                const NodeDeviation& d = a.pose->nodes[i];
                if (d.shell > worstValue)
                    worstValue = d.shell, worst = "displacement " + formatNumber(d.shell) + " units at " +
                                                  formatNumber(d.shellDistance) + " from the origin of " +
                                                  nodeLabel(d.node, d.name) + " exceeds `maxVertexError` " + limit +
                                                  ": " + animationLabel(a) + " at " + formatNumber(d.atTime) + " s";
            }
        }
        out += (out.empty() ? "" : "; ") + worst +
               (count > 1 ? " (" + std::to_string(count) + " skins or nodes exceed)" : "");
    }
    if (r.maxWeightErrorExceeded) out += (out.empty() ? "" : "; ") + weightGate();
    return out;
}

void checkToleranceGate(ChannelReport& cr, const Track& unreduced, const JobOptions& o,
                        const std::vector<double>& worldScales, const CompactResult& done) {
    const ReduceOptions& r = o.reduce;
    if (!r.enabled || !cr.reductionDeviation) return;
    // Where the vertices bound the reduction (a vertex tolerance, or the default bound of a skinned file),
    // the channels' tolerances are only a floor: the skins are checked instead (checkVertexToleranceGate).
    if (!done.skins.empty() || !done.meshes.empty()) return;
    // Rotations that are quantized are held to their tolerance, given or not: quantizing must fit in it.
    bool given = false;
    switch (cr.metric().tolerance) {
        case ToleranceKind::Rotation:
        case ToleranceKind::Radians: given = r.given.rotation || r.quantizeBits; break;
        case ToleranceKind::Translation: given = r.given.translation; break;
        case ToleranceKind::Scale: given = r.given.scale; break;
        case ToleranceKind::Weights: given = r.given.weights; break;
    }
    if (!given || r.vertexTolerance) return;  // a vertex tolerance stands in for the channel ones
    const double limit = channelTolerance(unreduced, r.tolerances, worldScales);
    cr.exceedsTolerance = !(cr.reductionDeviation->max <= limit * (1.0 + 1e-9));
}

void checkVertexToleranceGate(AnimationReport& ar, const CompactResult& done, const JobOptions& o) {
    // A given bound always; the default one when rotations are quantized (quantizing must fit in it, as
    // it must fit in a rotation tolerance; with 16 bits its limit already includes the rounding's own
    // cost, compact.cpp's quantizationFloor).
    if (!done.vertexGiven && !o.reduce.quantizeBits) return;
    for (const CompactResult::Skin& s : done.skins)
        ar.vertexToleranceExceeded |= !(s.deviation.max <= s.limit * (1.0 + 1e-9));
    for (const CompactResult::Mesh& m : done.meshes)
        ar.vertexToleranceExceeded |= !(m.deviation.max <= m.limit * (1.0 + 1e-9));
}

void applyRotationGate(ChannelReport& cr, const JobOptions& o) {
    const ChannelMetric m = cr.metric();
    cr.exceedsMaxError =
        m.angle() && o.maxErrorDegrees && cr.deviation && !(cr.deviation->max * m.degreesPerUnit <= *o.maxErrorDegrees);
    const bool weights = cr.path == TargetPath::Weights || (!cr.pointer.empty() && isWeightsArray(cr.pointer));
    cr.exceedsMaxWeightError = weights && o.maxWeightError && cr.deviation && !(cr.deviation->max <= *o.maxWeightError);
}

}  // namespace retime
