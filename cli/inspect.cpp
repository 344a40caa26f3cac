// `gltf-retime inspect`: facts about files before retiming them, as tables or JSON.
#include <iostream>

#include "commands.hpp"
#include "retime/retime.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"
#include "retime/gltf_read.hpp"
#include "table.hpp"

namespace cli {

namespace {

using retime::formatNumber;

std::string rateText(const retime::RateEstimate& r) { return retime::describeRate(r); }

// The tables for a terminal: every text from the file (its path, names, pointers, the warnings that quote
// them) goes through shown(), so that only the tables' own newlines and bold escapes reach the terminal.
std::string text(const std::string& path, const retime::DocumentFacts& f, bool channels, bool bold) {
    const auto shown = [](const std::string& s) { return retime::escapeForTerminal(s); };
    const std::string file = shown(path);
    std::string out = (bold ? "\033[1m" + file + "\033[0m" : file) + "\n";
    if (f.animations.empty()) out += "  no animations\n";
    else {
        out += "  animations\n";
        TextTable t({"#", "name", "channels", "samplers", "keys", "start", "end", "duration", "interpolation", "rate"});
        for (const auto& a : f.animations) {
            std::string interp;
            for (auto i : a.interpolations) interp += (interp.empty() ? "" : ",") + std::string(retime::toString(i));
            t.add({std::to_string(a.index), a.name.empty() ? "-" : shown(a.name), std::to_string(a.channels),
                   std::to_string(a.samplers), std::to_string(a.keys), formatNumber(a.start), formatNumber(a.end),
                   formatNumber(a.end - a.start), interp, rateText(a.rate)});
        }
        out += t.str("    ", bold);
    }
    if (channels)
        for (const auto& a : f.animations) {
            out += "  channels of animation " + std::to_string(a.index) +
                   (a.name.empty() ? "" : " '" + shown(a.name) + "'") + "\n";
            TextTable t({"#", "node", "path", "interpolation", "keys", "start", "end", "rate", "flips", "constant",
                         "peak deg/s"});
            for (const auto& c : a.channelFacts)
                t.add({std::to_string(c.channel),
                       c.node < 0 ? "-" : std::to_string(c.node) + (c.nodeName.empty() ? "" : " " + shown(c.nodeName)),
                       shown(c.path), retime::toString(c.interpolation), std::to_string(c.keys), formatNumber(c.start),
                       formatNumber(c.end), rateText(c.rate), std::to_string(c.flips), c.constant ? "yes" : "no",
                       c.path == "rotation" || c.path.ends_with("/rotation") ? formatNumber(c.peakDegreesPerSecond, 4)
                                                                             : "-"});
            out += t.str("    ", bold);
        }
    if (!f.skins.empty()) {
        out += "  skins\n";
        TextTable t({"#", "name", "joints", "root", "animations"});
        for (const auto& s : f.skins) {
            std::string anims;
            for (int a : s.animations) anims += (anims.empty() ? "" : ",") + std::to_string(a);
            t.add({std::to_string(s.index), s.name.empty() ? "-" : shown(s.name), std::to_string(s.joints),
                   s.root < 0 ? "-" : std::to_string(s.root), anims.empty() ? "none" : anims});
        }
        out += t.str("    ", bold);
    }
    if (!f.problems.empty()) {
        // what glTF forbids, then the quirks (f.warnings), in the order found
        out += "  warnings\n";
        for (const retime::Problem& p : f.problems)
            out += "    - " + (p.severity == "error" ? "error: " : std::string()) + shown(inFlags(p.message)) + "\n";
    }
    return out;
}

}  // namespace

Runner addInspect(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand("inspect", "Show a file's animations, rates, skins, channels and quirks");
    cmd->footer(
        "Examples:\n"
        "  gltf-retime inspect walk.glb\n"
        "  gltf-retime inspect hero.gltf --channels --euler ZXY\n"
        "  gltf-retime inspect assets/*.glb --json > facts.json");
    struct Options {
        std::vector<std::string> inputs;
        bool channels = false, json = false;
        std::string euler = "XYZ";
        double gimbal = 1.0;
        BoundaryOptions boundary;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("inputs", o->inputs, "glTF files (.gltf/.glb)")->required();
    cmd->add_flag("--channels", o->channels, "one row per channel");
    cmd->add_flag("--json", o->json, "JSON for machines (see docs/commands.md, inspect)");
    cmd->add_option("--euler", o->euler, "order for the gimbal-lock check: XYZ, XZY, YXZ, YZX, ZXY, ZYX (default XYZ)");
    cmd->add_option("--gimbal-threshold", o->gimbal,
                    "degrees from +-90 of the middle angle that count as gimbal lock (default 1)");
    addBoundaryOptions(*cmd, o->boundary);
    return [o] {
        const retime::ReadBoundary boundary = boundaryFrom(o->boundary);
        retime::InspectOptions options;
        options.euler = parseEulerOrder(o->euler);
        options.gimbalThresholdDegrees = o->gimbal;
        retime::Json all = retime::Json::array();
        int exitCode = 0;
        for (const std::string& in : o->inputs) {
            try {
                // What is wrong with a file that parses is listed, not refused: exit 0.
                std::vector<retime::Problem> problems;
                retime::Document doc = retime::readDocument(in, boundary, &problems);
                retime::DocumentFacts facts;
                try {
                    facts = retime::inspectDocument(doc, options, problems);
                } catch (const retime::InputError& e) {
                    throw retime::Error(retime::ExitCode::BadInput, in, e.what());
                }
                if (o->json) {
                    retime::Json j = retime::toJson(facts, o->channels);
                    for (retime::Json& p : j["problems"]) {
                        p["message"] = inFlags(p["message"].get<std::string>());
                        if (p["fix"].is_string()) p["fix"] = flagOf(p["fix"].get<std::string>());
                    }
                    j["file"] = in;
                    all.push_back(std::move(j));
                } else {
                    std::cout << text(in, facts, o->channels, colour(stdout));
                }
            } catch (const retime::Error& e) {
                const int code = fail(e);
                if (!exitCode) exitCode = code;
            }
        }
        if (o->json) std::cout << retime::dumpJson(all.size() == 1 && o->inputs.size() == 1 ? all[0] : all, 2) << "\n";
        return exitCode;
    };
}

retime::EulerOrder parseEulerOrder(const std::string& name) {
    for (retime::EulerOrder e : {retime::EulerOrder::XYZ, retime::EulerOrder::XZY, retime::EulerOrder::YXZ,
                                 retime::EulerOrder::YZX, retime::EulerOrder::ZXY, retime::EulerOrder::ZYX})
        if (name == retime::toString(e)) return e;
    throw retime::Error(retime::ExitCode::Usage, "",
                        "'" + name + "' is not an Euler order (XYZ, XZY, YXZ, YZX, ZXY, ZYX)");
}

}  // namespace cli
