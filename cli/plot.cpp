// `gltf-retime plot`: rotation curves as SVG, or a self-contained HTML page with the file's facts.
#include <iostream>

#include "commands.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"

namespace cli {

Runner addPlot(CLI::App& app) {
    CLI::App* cmd =
        app.add_subcommand("plot", "Draw rotation curves (and, with --compare, an output against its source)");
    cmd->footer(
        "Examples:\n"
        "  gltf-retime plot walk.glb --node elbow -o elbow.svg\n"
        "  gltf-retime plot walk.glb --compare walk_30.glb --as euler:ZXY -o walk.html");
    struct Options {
        std::string input, compare, animation, as = "euler:XYZ", output;
        std::vector<std::string> nodes;
        std::size_t maxPanels = 200;
        BoundaryOptions boundary;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("input", o->input, "glTF file")->required();
    cmd->add_option("-o,--output", o->output, "PLOT.svg or PLOT.html")->required();
    cmd->add_option("--compare", o->compare, "a resampled copy to draw over the source (same timeline)");
    cmd->add_option("--animation", o->animation, "only this animation (name or index)");
    cmd->add_option("--node", o->nodes, "only this node (name or index); repeatable")
        ->expected(1)
        ->allow_extra_args(false)
        ->take_all();
    cmd->add_option("--as", o->as, "euler:ORDER (default euler:XYZ, degrees) or quat");
    cmd->add_option("--max-panels", o->maxPanels,
                    "refuse a selection that would draw more panels than this (default 200)");
    addBoundaryOptions(*cmd, o->boundary);
    return [o] {
        retime::PlotOptions options;
        auto f = retime::parseRepresentation(o->as);
        if (!f || (f->representation != retime::Representation::Euler &&
                   f->representation != retime::Representation::Quaternion))
            throw retime::Error(retime::ExitCode::Usage, "", "--as '" + o->as + "' is not euler:ORDER or quat");
        options.as = *f;
        if (!o->animation.empty()) options.animation = o->animation;
        options.nodes = o->nodes;
        if (o->maxPanels == 0) throw retime::Error(retime::ExitCode::Usage, "", "--max-panels must be at least 1");
        options.maxPanels = o->maxPanels;
        const std::string ext = o->output.size() > 5 && o->output.substr(o->output.size() - 5) == ".html"  ? "html"
                                : o->output.size() > 4 && o->output.substr(o->output.size() - 4) == ".svg" ? "svg"
                                                                                                           : "";
        if (ext.empty())
            throw retime::Error(retime::ExitCode::Usage, o->output, "the plot must be a .svg or .html file");
        retime::Document doc = retime::readDocument(o->input, boundaryFrom(o->boundary));
        // Refused before the compared file is read or a panel drawn: the selection is known from the
        // channel list.
        try {
            const retime::PlotSelection selection = retime::selectPlot(doc, options);
            if (selection.panels == 0)
                throw retime::Error(retime::ExitCode::Usage, "",
                                    "nothing to plot: " + selection.found + "; plot draws rotation channels" +
                                        (options.nodes.empty() ? "" : " of the selected nodes"));
        } catch (const retime::InputError& e) {
            throw retime::Error(retime::ExitCode::BadInput, o->input, e.what());
        } catch (const retime::Error& e) {
            throw retime::Error(e.code, o->input, e.what());
        }
        std::optional<retime::Document> other;
        if (!o->compare.empty()) other = retime::readDocument(o->compare, boundaryFrom(o->boundary));
        std::vector<std::string> panels;
        retime::DocumentFacts facts;
        try {
            panels = retime::plotPanels(doc, other ? &*other : nullptr, nullptr, options);
            if (ext == "html") facts = retime::inspectDocument(doc);
        } catch (const retime::InputError& e) {
            throw retime::Error(retime::ExitCode::BadInput, o->compare.empty() ? o->input : o->compare, e.what());
        } catch (const retime::Error& e) {
            throw retime::Error(e.code, o->input, e.what());
        }
        std::string text;
        if (ext == "svg") {
            text = retime::plotSvg(panels);
        } else {
            std::string label = o->input;
            if (!o->compare.empty()) label += " against " + o->compare;
            text = retime::plotHtml("gltf-retime plot: " + o->input, {{label, facts, panels}});
        }
        retime::writeFileAtomically(o->output, text.data(), text.size());
        return 0;
    };
}

}  // namespace cli
