// `gltf-retime tracks export|import`: rotation (and translation, scale) curves as CSV or JSON tables.
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/table.hpp"

namespace cli {

namespace {

using retime::Error;
using retime::ExitCode;

std::string extensionOf(const std::string& path) {
    const auto dot = path.rfind('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

retime::TableFormat formatFrom(const std::string& as, bool radians) {
    auto f = retime::parseRepresentation(as);
    if (!f)
        throw Error(ExitCode::Usage, "",
                    "--as '" + as + "' is not quat, euler:ORDER (XYZ, XZY, YXZ, YZX, ZXY, ZYX), axis-angle or matrix");
    f->degrees = !radians;
    return *f;
}

}  // namespace

Runner addTracks(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand("tracks", "Export rotation tracks as CSV/JSON tables, or import them back");
    cmd->require_subcommand(1);
    cmd->footer(
        "Examples:\n"
        "  gltf-retime tracks export walk.glb --as euler:ZXY -o walk.csv\n"
        "  gltf-retime tracks export walk.glb --node elbow --at 30 --format json -o -\n"
        "  gltf-retime tracks import walk.glb --from walk.csv -o walk_edited.glb\n"
        "  gltf-retime tracks import walk.glb --from elbow.json --replace -o walk_edited.glb");
    struct Options {
        std::string input, output = "-", as = "quat", format, at = "keys", from, animation, path = "rotation",
                           maxMemory;
        std::vector<std::string> nodes;
        bool degrees = false, radians = false, replace = false;
        double gimbal = 1.0;
        BoundaryOptions boundary;
    };
    auto o = std::make_shared<Options>();
    CLI::App* ex = cmd->add_subcommand("export", "Write a file's tracks as a table");
    ex->add_option("input", o->input, "glTF file")->required();
    ex->add_option("-o,--output", o->output, "table file (.csv or .json), or - for stdout (default)");
    ex->add_option("--animation", o->animation, "only this animation (name or index)");
    ex->add_option("--node", o->nodes, "only this node (name or index); repeatable")
        ->expected(1)
        ->allow_extra_args(false)
        ->take_all();
    ex->add_option("--path", o->path, "rotation (default), translation, scale or all");
    ex->add_option("--as", o->as, "rotations as quat (default), euler:ORDER, axis-angle or matrix");
    ex->add_flag("--degrees", o->degrees, "angles in degrees (the default)");
    ex->add_flag("--radians", o->radians, "angles in radians");
    ex->add_option("--format", o->format, "csv or json (default: from -o's extension, else csv)")
        ->check(CLI::IsMember({"csv", "json"}));
    ex->add_option("--at", o->at, "keys (default: the source keys) or a frame rate to sample at");
    ex->add_option("--gimbal-threshold", o->gimbal,
                   "Euler rows within this many degrees of +-90 (middle angle) are flagged (default 1)");
    ex->add_option("--max-memory", o->maxMemory,
                   "refuse a JSON table that would need more memory than this (bytes, or with K, M, G; default: 4G "
                   "or half the physical memory); CSV is written as it is made");
    addBoundaryOptions(*ex, o->boundary);
    CLI::App* im = cmd->add_subcommand("import", "Write a table's tracks back into a file");
    addBoundaryOptions(*im, o->boundary);
    im->add_option("input", o->input, "glTF file")->required();
    im->add_option("--from", o->from, "the table (.csv or .json)")->required();
    im->add_option("-o,--output", o->output, "the glTF file to write")->required();
    im->add_option("--as", o->as, "the representation the table must hold (its header says; checked when given)");
    im->add_flag("--replace", o->replace,
                 "each channel in the table becomes exactly its rows (default: the rows replace the keys at their "
                 "times and add the "
                 "others, every other key stays)");
    return [o, ex, im] {
        if (ex->parsed()) {
            if (o->degrees && o->radians)
                throw Error(ExitCode::Usage, "", "--degrees and --radians exclude each other");
            retime::ExportOptions options;
            options.format = formatFrom(o->as, o->radians);
            options.gimbalThresholdDegrees = o->gimbal;
            if (o->at != "keys") {
                options.at = retime::parseFrameRate(o->at);
                if (!options.at)
                    throw Error(ExitCode::Usage, "", "--at '" + o->at + "' is neither keys nor a frame rate");
            }
            retime::TableSelection sel;
            if (!o->animation.empty()) sel.animation = o->animation;
            sel.nodes = o->nodes;
            if (o->path == "all")
                sel.paths = {retime::TargetPath::Rotation, retime::TargetPath::Translation, retime::TargetPath::Scale};
            else if (o->path == "rotation") sel.paths = {retime::TargetPath::Rotation};
            else if (o->path == "translation") sel.paths = {retime::TargetPath::Translation};
            else if (o->path == "scale") sel.paths = {retime::TargetPath::Scale};
            else
                throw Error(ExitCode::Usage, "", "--path '" + o->path + "' is not rotation, translation, scale or all");
            const std::string format = !o->format.empty()                 ? o->format
                                       : extensionOf(o->output) == "json" ? "json"
                                                                          : "csv";
            if (o->output != "-" && extensionOf(o->output) != format)
                throw Error(ExitCode::Usage, o->output,
                            "the table is " + format + " but the file is named ." + extensionOf(o->output));
            if (!o->maxMemory.empty()) options.maxMemory = retime::parseByteCount(o->maxMemory, "maxMemory");
            retime::Document doc = retime::readDocument(o->input, boundaryFrom(o->boundary));
            // The file's faults are bad input, the options' (a rate whose frames overflow) usage; both
            // name the input.
            auto aboutInput = [&](const std::function<void()>& step) {
                try {
                    step();
                } catch (const retime::InputError& e) {
                    throw Error(ExitCode::BadInput, o->input, e.what());
                } catch (const Error& e) {
                    if (!e.path.empty()) throw;
                    throw Error(e.code, o->input, e.what());
                }
            };
            std::vector<retime::TableSource> sources;
            aboutInput([&] { sources = retime::selectTableChannels(doc, sel, options); });
            if (format == "json") {
                // JSON is one document: made whole, within the memory limit
                std::string text;
                aboutInput([&] { text = retime::writeJson(retime::exportTable(sources, options)); });
                if (o->output == "-") std::cout << text;
                else retime::writeFileAtomically(o->output, text.data(), text.size());
                return 0;
            }
            // CSV rows go out as they are made: a table of any length in the memory of a piece of it
            if (o->output == "-") aboutInput([&] { retime::writeCsv(std::cout, sources, options); });
            else
                aboutInput([&] {
                    retime::writeFileAtomically(o->output,
                                                [&](std::ostream& out) { retime::writeCsv(out, sources, options); });
                });
            return 0;
        }
        if (im->parsed()) {
            std::ifstream in(o->from, std::ios::binary);
            if (!in) throw Error(ExitCode::BadInput, o->from, "cannot read the table");
            std::stringstream ss;
            ss << in.rdbuf();
            const std::string text = ss.str();
            const std::size_t first = text.find_first_not_of(" \t\r\n");
            const bool json = extensionOf(o->from) == "json" || (first != std::string::npos && text[first] == '{');
            retime::Table table;
            try {
                table = retime::readTable(text, json);
            } catch (const retime::InputError& e) {
                throw Error(ExitCode::BadInput, o->from, e.what());
            }
            if (im->get_option("--as")->count() &&
                retime::toString(formatFrom(o->as, !table.format.degrees)) != retime::toString(table.format))
                throw Error(ExitCode::Usage, o->from,
                            "the table holds " + retime::toString(table.format) + ", not " + o->as);
            if (retime::samePath(o->input, o->output))
                throw Error(ExitCode::Usage, o->output, "output is the input file");
            retime::Document doc = retime::readDocument(o->input, boundaryFrom(o->boundary));
            retime::ImportSummary summary;
            try {
                summary = retime::applyTable(doc, table,
                                             o->replace ? retime::ImportMode::Replace : retime::ImportMode::Merge);
            } catch (const retime::InputError& e) {
                throw Error(ExitCode::BadInput, o->from, e.what());
            } catch (const Error& e) {
                throw Error(e.code, e.path.empty() ? o->input : e.path, e.what());
            }
            retime::writeDocument(doc, o->output);
            std::cerr << retime::summaryLine(summary) << "\n";
            return 0;
        }
        return int(ExitCode::Usage);
    };
}

}  // namespace cli
