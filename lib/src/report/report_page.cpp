#include "retime/report_page.hpp"

#include "report/html_escape.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <unordered_set>

#include "retime/impl/decode.hpp"
#include "retime/impl/encode.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "retime/inspect.hpp"
#include "retime/preview.hpp"
#include "report/panel.hpp"

namespace retime {

namespace {

std::string esc(const std::string& s) { return escapeHtml(s); }

std::string fmt(double v, int digits = 4) { return formatNumber(std::abs(v) < 1e-300 ? 0.0 : v, digits); }

// --- the page --------------------------------------------------------------------------------------------

struct Ranked {
    std::size_t file;
    const AnimationReport* animation;
    const ChannelReport* channel;
    std::string id;
};

std::string animationLabel(const AnimationReport& a) {
    return "animation " + std::to_string(a.index) + (a.name.empty() ? "" : " '" + a.name + "'");
}
std::string channelLabel(const ChannelReport& c) {
    const std::string node = c.node < 0 ? "" : c.nodeName.empty() ? "node " + std::to_string(c.node) : c.nodeName;
    return (node.empty() ? "" : node + " ") + (c.pointer.empty() ? toString(c.path) : c.pointer);
}
std::string panelId(std::size_t file, int animation, int channel) {
    return "f" + std::to_string(file) + "-a" + std::to_string(animation) + "-c" + std::to_string(channel);
}

struct Totals {
    std::size_t animations = 0, selected = 0, channels = 0, keysIn = 0, keysOut = 0, flips = 0;
    Repairs repairs;
    const ChannelReport* worstRotation = nullptr;
    const AnimationReport* worstRotationAnimation = nullptr;
    const SkinDeviation* worstSkin = nullptr;
    const MeshDeviation* worstMesh = nullptr;  // of the meshes without a skin
    // The worst vertex of either, as the summary prints it: a mesh's where it moves further than any skin's.
    bool meshWorst() const { return worstMesh && (!worstSkin || worstMesh->max > worstSkin->max); }
    double worstVertex() const { return meshWorst() ? worstMesh->max : worstSkin ? worstSkin->max : -1.0; }
    double worstVertexRelative() const {
        return meshWorst() ? worstMesh->relative() : worstSkin ? worstSkin->relative() : -1.0;
    }
};
Totals totalsOf(const FileReport& r) {
    Totals t;
    t.animations = r.animations.size();
    t.repairs += r.documentRepairs;
    for (const AnimationReport& a : r.animations) {
        t.selected += a.selected;
        for (const ChannelReport& c : a.channels) {
            ++t.channels, t.keysIn += c.keysIn, t.keysOut += c.keysOut, t.flips += std::size_t(c.flipsFixed);
            t.repairs += c.repairs;
            if (c.deviation && std::string(c.unit()) == "degrees" &&
                (!t.worstRotation || c.deviation->max > t.worstRotation->deviation->max))
                t.worstRotation = &c, t.worstRotationAnimation = &a;
        }
        if (a.pose)
            for (const SkinDeviation& s : a.pose->skins)
                if (!t.worstSkin || s.max > t.worstSkin->max) t.worstSkin = &s;
        if (a.pose)
            for (const MeshDeviation& m : a.pose->meshes)
                if (!t.worstMesh || m.max > t.worstMesh->max) t.worstMesh = &m;
    }
    return t;
}

std::string repairsText(const Repairs& r) { return r.any() ? esc(describeRepairs(r)) : "none"; }

// The document the output would be: the written file, or the source with the curves a gate stopped.
std::optional<Document> outputDocument(const ReportPageFile& f, const ReadBoundary& read, std::size_t* bytesOut) {
    if (!f.report) return std::nullopt;
    if (f.report->written) return readDocument(f.output, read);
    if (!f.report->gateOutput) return std::nullopt;
    Document doc = readDocument(f.input, read);
    *bytesOut = encodeAnimations(doc, *f.report->gateOutput);
    // As a reader would see it: the encoder writes some counts as signed numbers, which the decoder's
    // checks (made for parsed files, where they are unsigned) refuse.
    doc.json = Json::parse(doc.json.dump());
    return doc;
}

TimeMap timeMapFor(const Document& src, std::size_t a, const ReportPageOptions& o) {
    if (!o.job || !o.job->retime || channelCount(src, a) == 0) return {};
    // the clip's range over all its channels, as the resample saw it
    const auto [start, end] = clipTimes(src, a, o.job->repairTimes).range(o.job->repair);
    return planRetime(start, end, o.job->timing).map;
}

const char* kScript =
    "<script>(function(){"
    // a link to a panel opens its <details>
    "function open(){var h=decodeURIComponent(location.hash.slice(1));var e=h&&document.getElementById(h);"
    "if(e&&e.tagName==='DETAILS'){e.open=true;e.scrollIntoView();}}window.addEventListener('hashchange',open);open();"
    // sortable tables: click a header; numbers sort by data-v
    "document.querySelectorAll('table.sortable th').forEach(function(th,i){th.addEventListener('click',function(){"
    "var "
    "tb=th.closest('table').tBodies[0],rows=Array.prototype.slice.call(tb.rows),d=th.dataset.dir==='desc'?1:-1;th."
    "dataset.dir=d<0?'desc':'asc';"
    "rows.sort(function(a,b){var x=a.cells[i],y=b.cells[i],p=parseFloat(x.dataset.v),q=parseFloat(y.dataset.v);"
    "if(!isNaN(p)&&!isNaN(q))return d*(p-q);return d*x.textContent.localeCompare(y.textContent);});"
    "rows.forEach(function(r){tb.appendChild(r);});});});})();</script>\n";

const char* kStyle =
    "body{font-family:sans-serif;margin:16px "
    "24px;color:#222;max-width:none}h1{font-size:22px}h2{font-size:18px;margin-top:28px}"
    "h3{font-size:15px}table{border-collapse:collapse;margin:6px 0 14px}td,th{border:1px solid #ccc;padding:3px "
    "8px;text-align:left}"
    "th{background:#f2f2f2}table.sortable th{cursor:pointer}td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".verdict{padding:10px 14px;border-radius:6px;margin:8px 0 16px}.verdict h2{margin:0 0 "
    "4px}.pass{background:#e8f5e9;border:1px solid #7cb342}"
    ".fail{background:#fdecea;border:1px solid #e53935}.nogate{background:#f3f3f3;border:1px solid "
    "#aaa}.status-fail{color:#b71c1c;font-weight:bold}"
    ".status-pass{color:#2e7d32;font-weight:bold}.warning{color:#9a5b00}details.channel{margin:4px "
    "0}details.channel>summary{cursor:pointer;padding:2px 0}"
    "svg.panel{width:100%;height:auto;display:block}.plot{margin:4px 0 10px}";

// --- the page's parts, in page order ----------------------------------------------------------------------

// What the page says about the run before any file: per file its totals, the run's worst rotation
// channels (the ten that open their panels), and how many files failed or were measured.
struct Run {
    std::vector<Totals> totals;
    std::vector<Ranked> ranked;
    std::size_t failed = 0, gateFailed = 0, measured = 0;
};

Run summarize(const std::vector<ReportPageFile>& files) {
    Run run;
    run.totals.resize(files.size());
    for (std::size_t i = 0; i < files.size(); ++i) {
        run.failed += !files[i].error.empty();
        run.gateFailed += files[i].gateFailed;
        if (!files[i].report) continue;
        ++run.measured;
        run.totals[i] = totalsOf(*files[i].report);
        for (const AnimationReport& a : files[i].report->animations)
            for (const ChannelReport& c : a.channels)
                if (c.deviation && std::string(c.unit()) == "degrees")
                    run.ranked.push_back({i, &a, &c, panelId(i, a.index, c.channel)});
    }
    // stable: among equal deviations, the order of the files and their channels
    std::stable_sort(run.ranked.begin(), run.ranked.end(), [](const Ranked& a, const Ranked& b) {
        return a.channel->deviation->max > b.channel->deviation->max;
    });
    if (run.ranked.size() > 10) run.ranked.resize(10);
    return run;
}

// The verdict, from the gates' own messages: failed (and which files), passed the gates, or no gate set.
std::string verdictSection(const std::vector<ReportPageFile>& files, const Run& run, const ReportPageOptions& o) {
    const JobOptions* job = o.job;
    const bool gates = job && (job->maxErrorDegrees || job->maxVertexError);
    std::string gateText;
    if (job && job->maxErrorDegrees)
        gateText += o.optionName("maxErrorDegrees") + " " + fmt(*job->maxErrorDegrees) + " degrees";
    if (job && job->maxVertexError)
        gateText += (gateText.empty() ? "" : ", ") + o.optionName("maxVertexError") + " " +
                    (job->maxVertexRelative ? fmt(100.0 * *job->maxVertexError) + " % of the skin"
                                            : fmt(*job->maxVertexError) + " units");
    if (run.failed) {
        std::string verdict =
            "<section id=\"verdict\" class=\"verdict fail\"><h2>Failed</h2><p>" + std::to_string(run.failed) + " of " +
            std::to_string(files.size()) + (files.size() == 1 ? " file" : " files") + " failed" +
            (run.gateFailed ? " (" + std::to_string(run.gateFailed) + " stopped by a gate: " + esc(gateText) + ")"
                            : "") +
            ":</p><ul>";
        for (std::size_t i = 0; i < files.size(); ++i)
            if (!files[i].error.empty())
                verdict += "<li><a href=\"#file-" + std::to_string(i) + "\">" + esc(files[i].input.string()) +
                           "</a>: " + esc(withOptionNames(files[i].error, o.optionName)) + "</li>";
        return verdict + "</ul></section>\n";
    }
    if (gates)
        return "<section id=\"verdict\" class=\"verdict pass\"><h2>Passed</h2><p>Every file is within " +
               esc(gateText) + ".</p></section>\n";
    return "<section id=\"verdict\" class=\"verdict nogate\"><h2>Written, no gate set</h2><p>No " +
           esc(o.optionName("maxErrorDegrees")) + " or " + esc(o.optionName("maxVertexError")) +
           " was given; the largest deviations are below.</p></section>\n";
}

// Every file, sortable: data-v holds the number a column sorts by (-1 where there is none).
std::string filesTable(const std::vector<ReportPageFile>& files, const Run& run) {
    std::string body =
        "<h2 id=\"files\">Files</h2>\n<table class=\"sortable files\"><thead><tr><th>file</th><th>status</th><th>max "
        "rotation deviation (deg)</th>"
        "<th>max vertex deviation (units)</th><th>(% of the skin or mesh)</th><th>keys in</th><th>keys "
        "out</th></tr></thead><tbody>\n";
    for (std::size_t i = 0; i < files.size(); ++i) {
        const ReportPageFile& f = files[i];
        const Totals& t = run.totals[i];
        const bool ok = f.error.empty();
        const std::string rot = t.worstRotation ? fmt(t.worstRotation->deviation->max) : "";
        body += "<tr><td><a href=\"#file-" + std::to_string(i) + "\">" + esc(f.input.string()) +
                "</a></td><td class=\"" +
                (ok ? "status-pass\" data-v=\"0\">" + std::string(f.report && f.report->written ? "written" : "ok")
                    : "status-fail\" data-v=\"1\">" + std::string(f.gateFailed ? "failed (gate)" : "failed")) +
                "</td><td class=\"n\" data-v=\"" + (t.worstRotation ? fmt(t.worstRotation->deviation->max, 9) : "-1") +
                "\">" + rot + "</td>";
        const bool vertex = t.worstSkin || t.worstMesh;
        body += "<td class=\"n\" data-v=\"" + (vertex ? fmt(t.worstVertex(), 9) : "-1") + "\">" +
                (vertex ? fmt(t.worstVertex()) : "") + "</td><td class=\"n\" data-v=\"" +
                (vertex ? fmt(100 * t.worstVertexRelative(), 9) : "-1") + "\">" +
                (vertex ? fmt(100 * t.worstVertexRelative()) : "") + "</td>";
        body += "<td class=\"n\" data-v=\"" + std::to_string(t.keysIn) + "\">" +
                (f.report ? std::to_string(t.keysIn) : "") + "</td><td class=\"n\" data-v=\"" +
                std::to_string(t.keysOut) + "\">" + (f.report ? std::to_string(t.keysOut) : "") + "</td></tr>\n";
    }
    return body + "</tbody></table>\n";
}

// The worst rotation channels of the run, each linking to its panel.
std::string worstTable(const std::vector<ReportPageFile>& files, const Run& run, const ReportPageOptions& o) {
    std::string body = "<h2 id=\"worst\">Worst channels</h2>\n";
    if (run.ranked.empty()) return body + "<p>No rotation channel was measured.</p>\n";
    body += "<p>Rotation channels by their largest angle to the source (what " + esc(o.optionName("maxErrorDegrees")) +
            " gates). Each links to its panel.</p>\n"
            "<table class=\"worst\"><thead><tr><th>#</th><th>channel</th><th>max deviation</th><th>at (output "
            "time)</th><th>file</th></tr></thead><tbody>\n";
    for (std::size_t k = 0; k < run.ranked.size(); ++k) {
        const Ranked& r = run.ranked[k];
        body += "<tr><td class=\"n\">" + std::to_string(k + 1) + "</td><td><a class=\"channel-link\" href=\"#" + r.id +
                "\">" + esc(animationLabel(*r.animation) + ", " + channelLabel(*r.channel)) +
                "</a></td><td class=\"n\">" + fmt(r.channel->deviation->max) + " deg" +
                (r.channel->exceedsMaxError ? " (over " + esc(o.optionName("maxErrorDegrees")) + ")" : "") +
                "</td><td class=\"n\">" + fmt(r.channel->deviation->atTime) + " s</td><td>" +
                esc(files[r.file].input.string()) + "</td></tr>\n";
    }
    return body + "</tbody></table>\n";
}

// A file's facts: status, counts, sizes, and its worst deviation of each kind, each in its own unit.
std::string factsTable(const FileReport& r, const Totals& t, std::size_t bytesOut, const ReportPageFile& f) {
    std::string body = "<table class=\"facts\"><tbody>";
    auto row = [&](const std::string& k, const std::string& v) {
        body += "<tr><th>" + k + "</th><td>" + v + "</td></tr>";
    };
    row("status", r.written ? "written" : f.gateFailed ? "not written: stopped by a gate" : "not written");
    row("animations", std::to_string(t.selected) + " of " + std::to_string(t.animations) + " retimed");
    row("channels", std::to_string(t.channels));
    row("keys", std::to_string(t.keysIn) + " &rarr; " + std::to_string(t.keysOut));
    if (r.animationBytesIn || bytesOut)
        row("animation data", formatBytes(double(r.animationBytesIn)) + " &rarr; " + formatBytes(double(bytesOut)) +
                                  (r.written ? "" : " (as it would be written)"));
    if (t.worstRotation)
        row("max rotation deviation",
            fmt(t.worstRotation->deviation->max) + " deg (" +
                esc(animationLabel(*t.worstRotationAnimation) + ", " + channelLabel(*t.worstRotation)) + ", at " +
                fmt(t.worstRotation->deviation->atTime) + " s)");
    for (const char* unit : {"units", "ratio", "absolute"}) {
        const ChannelReport* w = nullptr;
        const AnimationReport* wa = nullptr;
        for (const AnimationReport& a : r.animations)
            for (const ChannelReport& c : a.channels)
                if (c.deviation && std::string(c.unit()) == unit && (!w || c.deviation->max > w->deviation->max))
                    w = &c, wa = &a;
        if (w)
            row(std::string("max ") +
                    (std::string(unit) == "units"   ? "translation"
                     : std::string(unit) == "ratio" ? "scale"
                                                    : "weights") +
                    " deviation",
                fmt(w->deviation->max) + " " + unit + " (" + esc(animationLabel(*wa) + ", " + channelLabel(*w)) + ")");
    }
    row("hemisphere flips fixed", std::to_string(t.flips));
    row("repairs", repairsText(t.repairs));
    return body + "</tbody></table>\n";
}

// A pose entry (a skin, a mesh's node) at its worst over the file's animations: that animation's figure,
// and whether any animation's went over the gate.
template <class Deviation>
struct WorstRow {
    const Deviation* d;
    const AnimationReport* a;
    bool exceeds;
};

template <class Deviation, class Key>
std::vector<WorstRow<Deviation>> worstOverAnimations(const FileReport& r,
                                                     std::vector<Deviation> PoseDeviation::*entries,
                                                     std::vector<bool> AnimationReport::*exceeded, Key key) {
    std::vector<WorstRow<Deviation>> rows;
    for (const AnimationReport& a : r.animations) {
        if (!a.pose) continue;
        const std::vector<Deviation>& list = (*a.pose).*entries;
        const std::vector<bool>& over = a.*exceeded;
        for (std::size_t k = 0; k < list.size(); ++k) {
            const Deviation& e = list[k];
            const bool exceeds = k < over.size() && over[k];
            auto it = std::find_if(rows.begin(), rows.end(),
                                   [&](const WorstRow<Deviation>& x) { return key(*x.d) == key(e); });
            if (it == rows.end()) rows.push_back({&e, &a, exceeds});
            else if (e.max > it->d->max) *it = {&e, &a, exceeds || it->exceeds};
            else it->exceeds = it->exceeds || exceeds;
        }
    }
    return rows;
}

// Per skin, its largest vertex deviation over the file's animations (and whether any went over the gate).
std::string skinsTable(const FileReport& r, const ReportPageOptions& o) {
    using SkinRow = WorstRow<SkinDeviation>;
    const std::vector<SkinRow> skins = worstOverAnimations(r, &PoseDeviation::skins, &AnimationReport::skinExceeds,
                                                           [](const SkinDeviation& s) { return s.skin; });
    if (skins.empty()) return "";
    std::string body =
        "<table class=\"skins\"><thead><tr><th>skin</th><th>max vertex deviation</th><th>% of the "
        "skin</th><th>at</th><th>animation</th>"
        "<th>vertex</th><th>joint</th></tr></thead><tbody>";
    for (const SkinRow& s : skins)
        body += "<tr><td>" + std::to_string(s.d->skin) + (s.d->name.empty() ? "" : " '" + esc(s.d->name) + "'") +
                "</td><td class=\"n\">" + fmt(s.d->max) + " units" +
                (s.exceeds ? " (over " + esc(o.optionName("maxVertexError")) + ")" : "") + "</td><td class=\"n\">" +
                fmt(100 * s.d->relative()) + " % of " + fmt(s.d->diagonal) + "</td><td class=\"n\">" +
                fmt(s.d->atTime) + " s</td><td>" + esc(animationLabel(*s.a)) + "</td><td class=\"n\">" +
                std::to_string(s.d->vertex) + "</td><td>" +
                (s.d->joint >= 0 ? "node " + std::to_string(s.d->joint) : "") + "</td></tr>";
    return body + "</tbody></table>\n";
}

// Per mesh without a skin (rigid or morphed), its largest vertex deviation over the file's animations, as
// skinsTable shows a skin's: the node carrying it, the percentage of its own diagonal (through the node's
// rest world matrix, as the report's `relative`), where, and whether any animation's went over the gate.
// Instanced meshes are one row per node: each node's instance moves on its own.
std::string meshesTable(const FileReport& r, const ReportPageOptions& o) {
    using MeshRow = WorstRow<MeshDeviation>;
    const std::vector<MeshRow> meshes = worstOverAnimations(r, &PoseDeviation::meshes, &AnimationReport::meshExceeds,
                                                            [](const MeshDeviation& m) { return m.node; });
    if (meshes.empty()) return "";
    std::string body =
        "<table class=\"meshes\"><thead><tr><th>mesh</th><th>on node</th><th>max vertex deviation</th><th>% of the "
        "mesh</th><th>at</th><th>animation</th><th>vertex</th><th>moved by</th></tr></thead><tbody>";
    for (const MeshRow& m : meshes)
        body += "<tr><td>" + std::to_string(m.d->mesh) + (m.d->morphed ? " (morphed)" : "") + "</td><td>" +
                std::to_string(m.d->node) + (m.d->name.empty() ? "" : " '" + esc(m.d->name) + "'") +
                "</td><td class=\"n\">" + fmt(m.d->max) + " units" +
                (m.exceeds ? " (over " + esc(o.optionName("maxVertexError")) + ")" : "") + "</td><td class=\"n\">" +
                fmt(100 * m.d->relative()) + " % of " + fmt(m.d->diagonal) + "</td><td class=\"n\">" +
                fmt(m.d->atTime) + " s</td><td>" + esc(animationLabel(*m.a)) + "</td><td class=\"n\">" +
                std::to_string(m.d->vertex) + "</td><td>" +
                (m.d->movedBy >= 0 ? "node " + std::to_string(m.d->movedBy) : "") + "</td></tr>";
    return body + "</tbody></table>\n";
}

// The 3D player: source and output side by side, opened at the animation of the worst skin.
std::string previewDetails(const Document& src, const Document* out, const ReportPageFile& f, const Totals& t,
                           bool only, const ReportPageOptions& o) {
    const FileReport& r = *f.report;
    PreviewData pd;
    pd.files.push_back(previewFile(src, "source: " + f.input.filename().string()));
    if (out)
        pd.files.push_back(
            previewFile(*out, (r.written ? "output: " : "output (not written): ") + f.output.filename().string()));
    for (std::size_t a = 0; a < animationCount(src); ++a) pd.maps.push_back(timeMapFor(src, a, o));
    for (const AnimationReport& a : r.animations)
        if (a.pose)
            for (const SkinDeviation& s : a.pose->skins)
                pd.skins.push_back({a.index, s.skin, s.node, s.name, s.max, s.diagonal, s.atTime});
    pd.skinSizes = previewSkinSizes(src);
    if (t.worstSkin)
        for (const AnimationReport& a : r.animations)
            if (a.pose)
                for (const SkinDeviation& s : a.pose->skins)
                    if (&s == t.worstSkin) pd.animation = a.index;
    return std::string("<details class=\"preview\"") + (only ? " open" : "") + "><summary>3D preview</summary>" +
           playerElement(pd) + "</details>\n";
}

// A channel's place on the page: the id its links and its panel (or, past the cap, its row) carry.
struct Placed {
    std::size_t file;
    const AnimationReport* animation;
    const ChannelReport* channel;
    std::string id;
};

// Which channels get a panel: at most `maxPanels`, those over the gate first, then the run's worst
// channels (the ones the worst table links to), then the others in page order. The rest are listed in a
// table instead, so the page's size and work are bounded by the cap whatever the number of channels.
struct PanelPlan {
    std::size_t cap = 0, channels = 0;
    std::unordered_set<std::string> drawn;
    std::vector<Placed> listed;  // without a panel, in page order
};

PanelPlan planPanels(const std::vector<ReportPageFile>& files, const std::vector<std::string>& openIds,
                     std::size_t cap) {
    PanelPlan plan;
    plan.cap = cap;
    std::vector<std::pair<int, Placed>> all;  // (priority, channel), in page order
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (!files[i].report) continue;
        for (const AnimationReport& a : files[i].report->animations) {
            if (!a.selected) continue;
            for (const ChannelReport& c : a.channels) {
                if (c.repairs.droppedChannels) continue;  // `repair` left it out: no curve to draw
                Placed p{i, &a, &c, panelId(i, a.index, c.channel)};
                const bool worst = std::find(openIds.begin(), openIds.end(), p.id) != openIds.end();
                all.push_back({c.exceedsMaxError ? 0 : worst ? 1 : 2, std::move(p)});
            }
        }
    }
    plan.channels = all.size();
    std::vector<std::size_t> order(all.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return all[x].first < all[y].first; });
    std::vector<bool> drawn(all.size(), false);
    for (std::size_t k = 0; k < order.size() && k < cap; ++k) drawn[order[k]] = true;
    for (std::size_t k = 0; k < all.size(); ++k) {
        if (drawn[k]) plan.drawn.insert(all[k].second.id);
        else plan.listed.push_back(std::move(all[k].second));
    }
    return plan;
}

// The page's cap on panels, and the channels it leaves without one (each row carrying the id a link to
// its panel would use), with their figures.
std::string panelsSection(const std::vector<ReportPageFile>& files, const PanelPlan& plan, const ReportPageOptions& o) {
    const std::string flag = esc(o.optionName("maxPanels"));
    std::string body = "<h2 id=\"panels\">Panels</h2>\n<p class=\"panel-cap\" data-max-panels=\"" +
                       std::to_string(plan.cap) + "\">This page draws at most " + std::to_string(plan.cap) +
                       " panels (" + flag + " " + std::to_string(plan.cap) + "): ";
    const std::size_t drawn = plan.channels - plan.listed.size();
    if (plan.listed.empty())
        return body + "every one of the " + std::to_string(plan.channels) + " channels has its panel.</p>\n";
    body += std::to_string(drawn) + " of the " + std::to_string(plan.channels) +
            " channels have one (those over a gate first, then the worst); the other " +
            std::to_string(plan.listed.size()) + " are listed here with their figures. Raise " + flag +
            " to draw them.</p>\n<table class=\"sortable unpanelled\"><thead><tr><th>file</th><th>animation</th>"
            "<th>channel</th><th>keys in</th><th>keys out</th><th>max deviation</th><th>at (output time)</th></tr>"
            "</thead><tbody>\n";
    for (const Placed& p : plan.listed) {
        const ChannelReport& c = *p.channel;
        body += "<tr id=\"" + p.id + "\"><td>" + esc(files[p.file].input.string()) + "</td><td>" +
                esc(animationLabel(*p.animation)) + "</td><td>" + std::to_string(c.channel) + ": " +
                esc(channelLabel(c)) + "</td><td class=\"n\" data-v=\"" + std::to_string(c.keysIn) + "\">" +
                std::to_string(c.keysIn) + "</td><td class=\"n\" data-v=\"" + std::to_string(c.keysOut) + "\">" +
                std::to_string(c.keysOut) + "</td>";
        if (c.deviation)
            body += "<td class=\"n\" data-v=\"" + fmt(c.deviation->max, 9) + "\">" + fmt(c.deviation->max) + " " +
                    esc(unitShort(c.unit())) + "</td><td class=\"n\">" + fmt(c.deviation->atTime) + " s</td></tr>\n";
        else body += "<td class=\"n\" data-v=\"-1\"></td><td></td></tr>\n";
    }
    return body + "</tbody></table>\n";
}

// One channel's collapsible panel; open when it is among the run's worst or over the gate.
std::string channelDetails(const PanelChannel& ch, const std::string& id, const std::string& note,
                           const ChannelReport& c, const std::vector<std::string>& openIds,
                           const ReportPageOptions& o) {
    const bool open = std::find(openIds.begin(), openIds.end(), id) != openIds.end() || c.exceedsMaxError;
    std::string summary = esc(channelLabel(c)) + " <small>(" + toString(c.interpolationIn) + ", " +
                          std::to_string(c.keysIn) + " &rarr; " + std::to_string(c.keysOut) + " keys";
    if (c.deviation)
        summary += ", max " + fmt(c.deviation->max) + " " + esc(unitShort(c.unit())) + " at " +
                   fmt(c.deviation->atTime) + " s";
    if (c.exceedsMaxError) summary += ", over " + esc(o.optionName("maxErrorDegrees"));
    summary += ")</small>";
    std::string body =
        "<details class=\"channel\" id=\"" + id + "\"" + (open ? " open" : "") + "><summary>" + summary + "</summary>";
    if (!note.empty()) body += "<p>" + esc(note) + "</p>";
    return body + "<div class=\"plot\">" + panelSvg(ch, {o.rotations, o.rotationAngle}) + "</div></details>\n";
}

// A panel per channel of each selected animation that the plan draws; the others are not decoded.
// Dropped channels are not in the output, so the output's channel index is the report's less the dropped
// ones before it.
std::string animationPanels(const Document& src, const Document* out, const FileReport& r, std::size_t file,
                            const std::vector<std::string>& openIds, const PanelPlan& plan, const ReportPageOptions& o,
                            std::size_t& panelCount) {
    std::string body;
    for (const AnimationReport& a : r.animations) {
        if (!a.selected) continue;
        const std::size_t ai = std::size_t(a.index);
        DecodeOptions decodeOptions{o.job && o.job->repair,
                                    clipTimes(src, ai, o.job ? o.job->repairTimes : std::nullopt).shift()};
        decodeOptions.rebuildTimes = o.job ? o.job->repairTimes : std::nullopt;
        const TimeMap map = timeMapFor(src, ai, o);
        std::size_t dropped = 0, listed = 0;
        std::string panels;
        for (const ChannelReport& c : a.channels) {
            const std::size_t ci = std::size_t(c.channel);
            if (c.repairs.droppedChannels) {  // `repair` left it out: its key times are not finite
                ++dropped;
                continue;
            }
            const std::size_t outputChannel = ci - dropped;
            if (c.dropped) ++dropped;
            const std::string id = panelId(file, a.index, c.channel);
            if (!plan.drawn.count(id)) {
                ++listed;
                continue;
            }
            const Track s = decodeChannel(src, ai, ci, decodeOptions);
            std::optional<Track> ot;
            if (out && !c.dropped && ai < animationCount(*out) && outputChannel < channelCount(*out, ai))
                ot = decodeChannel(*out, ai, outputChannel);
            PanelChannel ch;
            ch.title = animationLabel(a) + " - channel " + std::to_string(c.channel) + ": " + channelLabel(c);
            ch.source = &s;
            ch.output = ot ? &*ot : nullptr;
            ch.map = map;
            ch.deviation = c.deviation ? &*c.deviation : nullptr;
            panels += channelDetails(ch, id, c.dropped ? "dropped from the output: it holds its node's rest value" : "",
                                     c, openIds, o);
            ++panelCount;
        }
        body += "<h3>" + esc(animationLabel(a)) + "</h3>\n";
        if (listed)
            body += "<p class=\"unpanelled-note\">" + std::to_string(listed) +
                    (listed == 1 ? " channel of this animation has" : " channels of this animation have") +
                    " no panel (the page's cap): see <a href=\"#panels\">Panels</a>.</p>\n";
        body += panels;
    }
    return body;
}

// A file's section: its error, facts, skins, the notes from inspecting it, the player and the panels.
std::string fileSection(const std::vector<ReportPageFile>& files, std::size_t i, const Run& run,
                        const std::vector<std::string>& openIds, const PanelPlan& plan, const ReportPageOptions& o,
                        std::size_t& panelCount, bool& anyPlayer) {
    const ReadBoundary read = o.job ? o.job->read : ReadBoundary{};
    const ReportPageFile& f = files[i];
    std::string body = "<section class=\"file\" id=\"file-" + std::to_string(i) + "\"><h2>" + esc(f.input.string()) +
                       " &rarr; " + esc(f.output.string()) + "</h2>\n";
    if (!f.error.empty()) body += "<p class=\"status-fail\">" + esc(withOptionNames(f.error, o.optionName)) + "</p>\n";
    if (!f.report) return body + "<p>Nothing was measured for this file.</p></section>\n";
    const FileReport& r = *f.report;
    const Totals& t = run.totals[i];
    const Document src = readDocument(f.input, read);
    std::size_t bytesOut = r.animationBytesOut;
    std::optional<Document> out = outputDocument(f, read, &bytesOut);
    body += factsTable(r, t, bytesOut, f);
    body += skinsTable(r, o);
    body += meshesTable(r, o);
    const DocumentFacts facts = inspectDocument(src);
    if (!facts.warnings.empty()) {
        body += "<details class=\"inspect\"><summary>" + std::to_string(facts.warnings.size()) +
                " notes from inspecting the source</summary>";
        for (const std::string& w : facts.warnings) body += "<p class=\"warning\">" + esc(w) + "</p>";
        body += "</details>\n";
    }
    if (!out) body += "<p>The output's curves were not kept: the panels show the source alone.</p>\n";
    if (o.preview) {
        body += previewDetails(src, out ? &*out : nullptr, f, t, files.size() == 1, o);
        anyPlayer = true;
    }
    body += animationPanels(src, out ? &*out : nullptr, r, i, openIds, plan, o, panelCount);
    return body + "</section>\n";
}

}  // namespace

std::string reportPage(const std::vector<ReportPageFile>& files, const ReportPageOptions& o) {
    const Run run = summarize(files);
    std::vector<std::string> openIds;
    for (const Ranked& r : run.ranked) openIds.push_back(r.id);
    const PanelPlan plan = planPanels(files, openIds, o.maxPanels);
    std::string body = verdictSection(files, run, o) + filesTable(files, run) + worstTable(files, run, o) +
                       panelsSection(files, plan, o);
    // the body first: the page's <body> tag carries the number of panels, known once they are drawn
    std::size_t panelCount = 0;
    bool anyPlayer = false;
    for (std::size_t i = 0; i < files.size(); ++i)
        body += fileSection(files, i, run, openIds, plan, o, panelCount, anyPlayer);
    std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + esc(o.title) +
                    "</title>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<style>" +
                    kStyle + (o.preview ? playerStyle() : std::string()) + "</style></head>\n";
    h += "<body data-plots=\"" + std::to_string(panelCount) + "\" data-max-panels=\"" + std::to_string(plan.cap) +
         "\" data-channels=\"" + std::to_string(plan.channels) + "\" data-files=\"" + std::to_string(files.size()) +
         "\" data-measured=\"" + std::to_string(run.measured) + "\">\n<h1>" + esc(o.title) + "</h1>\n";
    h += body;
    h += kScript;
    if (anyPlayer) {
        h += "<script>";
        h.append(playerScript());
        h += "</script>\n";
    }
    return h + "</body></html>\n";
}

}  // namespace retime
