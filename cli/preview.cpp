// `gltf-retime preview`: a self-contained HTML player of a file, or of a source and its output side by side.
#include "commands.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"

namespace cli {

Runner addPreview(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand(
        "preview", "Write an HTML page that plays a file (and, with --compare, its output beside it) in 3D");
    cmd->footer(
        "The page holds the player (three.js) and both files, so it plays from file:// with no network. Both files\n"
        "play at the same time (as plot --compare draws them); resample --report-html --preview also maps a\n"
        "--speed or --trim.\n"
        "Examples:\n"
        "  gltf-retime preview walk.glb -o walk.html\n"
        "  gltf-retime preview walk.glb --compare walk_30.glb -o walk.html");
    struct Options {
        std::string input, compare, output;
        BoundaryOptions boundary;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("source", o->input, "glTF file (.gltf/.glb)")->required();
    cmd->add_option("--compare", o->compare,
                    "its output, played beside it, with the per-skin vertex deviation of each frame");
    cmd->add_option("-o,--output", o->output, "PAGE.html")->required();
    addBoundaryOptions(*cmd, o->boundary);
    addStrictOption(*cmd, o->boundary);
    return [o] {
        if (o->output.size() < 6 || o->output.substr(o->output.size() - 5) != ".html")
            throw retime::Error(retime::ExitCode::Usage, o->output, "the preview must be an .html file");
        const retime::ReadBoundary read = boundaryFrom(o->boundary);
        retime::PreviewData data;
        auto add = [&](const std::string& path, const std::string& role) {
            try {
                const retime::Document doc = retime::readDocument(path, read);
                std::vector<std::string> warnings;
                data.files.push_back(
                    retime::previewFile(doc, role + ": " + std::filesystem::path(path).filename().string(), &warnings));
                for (const std::string& w : warnings) printWarning(path, w);
                // the player's "% of the skin" divides by the report's skin size, the source's
                if (role == "source") data.skinSizes = retime::previewSkinSizes(doc);
            } catch (const retime::Error&) {
                throw;
            } catch (const std::exception& e) {
                throw retime::Error(retime::ExitCode::BadInput, path, e.what());
            }
        };
        add(o->input, "source");
        if (!o->compare.empty()) add(o->compare, "output");
        const std::string page = retime::previewPage(
            "gltf-retime preview: " + o->input + (o->compare.empty() ? "" : " against " + o->compare), data);
        retime::writeFileAtomically(o->output, page.data(), page.size());
        return 0;
    };
}

}  // namespace cli
