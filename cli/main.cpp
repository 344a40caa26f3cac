// gltf-retime: the command line. Option parsing and printing only; the work is in the retime library.
#include <iostream>
#include <map>

#include "commands.hpp"
#include "retime/error.hpp"
#include "retime/gltf_write.hpp"
#include "retime/retime.hpp"

namespace {

std::vector<std::string> optionNames(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::Option* o : app.get_options()) {
        for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
        for (const std::string& n : o->get_snames()) names.push_back("-" + n);
    }
    return names;
}

// The first argument of a subcommand's command line that is not one of its options, with a suggestion.
std::string unknownOption(const CLI::App& sub, int argc, char** argv, int from) {
    const std::vector<std::string> known = optionNames(sub);
    for (int i = from; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--") break;
        if (a.size() < 2 || a[0] != '-' || a == "-") continue;
        const std::string name = a.substr(0, a.find('='));
        if (std::find(known.begin(), known.end(), name) == known.end())
            return "unknown option '" + name + "' for " + sub.get_name() + retime::didYouMean(name, known);
    }
    return "";
}

}  // namespace

int main(int argc, char** argv) {
    retime::preferHugePages();
    cli::captureStdout();
    CLI::App app{
        "gltf-retime: resample glTF 2.0 animations at a new frame rate with exact slerp and\n"
        "hemisphere-aligned rotations, leaving everything else in the file untouched."};
    app.set_version_flag("--version", std::string("gltf-retime ") + RETIME_VERSION);
    app.require_subcommand(1);
    // The exit codes of retime::ExitCode (error.hpp), which cli/man-sections.sh turns into the man page's EXIT
    // STATUS; scripts/check_docs.py checks that every code is listed.
    app.footer(
        "Run 'gltf-retime help COMMAND' (or COMMAND --help) for a command's options and an example.\n"
        "\n"
        "Exit status:\n"
        "  0  success\n"
        "  1  internal error (a bug or an unexpected system failure)\n"
        "  2  bad options: a value that does not parse or cannot apply, an unknown animation, the output being\n"
        "     the input without --in-place, a job past --max-keys or --max-panels\n"
        "  3  a gate failed: --max-error, --max-vertex-error or a tolerance given was exceeded; nothing written\n"
        "  4  bad input: missing, unreadable, not glTF, malformed or corrupt, values the math cannot take\n"
        "     (unless --repair), a resource outside the read roots\n"
        "  5  the output could not be written (a failed write, flush, fsync or rename, or standard output)\n"
        "With several files, the exit code is that of the first failed file in input order.\n"
        "\n"
        "Every command and option, the error figures and the safety rules are described in the documents\n"
        "installed with the tool, share/doc/gltf-retime/ under its prefix (commands.md first).");
    std::map<std::string, cli::Runner> commands;
    commands["convert"] = cli::addConvert(app);
    commands["resample"] = cli::addResample(app);
    commands["inspect"] = cli::addInspect(app);
    commands["tracks"] = cli::addTracks(app);
    commands["plot"] = cli::addPlot(app);
    commands["preview"] = cli::addPreview(app);
    std::vector<std::string> names;
    for (auto& [name, run] : commands) names.push_back(name);
    retime::installTempFileCleanup();

    // Mistyped commands and `help COMMAND` are answered before CLI11, which would only say that a
    // subcommand is required.
    if (argc >= 2) {
        const std::string first = argv[1];
        if (first == "help") {
            if (argc == 2) return std::cout << app.help(), 0;
            const std::string what = argv[2];
            if (commands.count(what)) return std::cout << app.get_subcommand(what)->help(), 0;
            cli::printError("", "unknown command '" + what + "'" + retime::didYouMean(what, names));
            return int(retime::ExitCode::Usage);
        }
        if (first[0] != '-' && !commands.count(first)) {
            cli::printError("", "unknown command '" + first + "'" + retime::didYouMean(first, names) + " (see --help)");
            return int(retime::ExitCode::Usage);
        }
        if (first[0] == '-' && first != "--help" && first != "-h" && first != "--version") {
            cli::printError(
                "", "unknown option '" + first + "'" + retime::didYouMean(first, {"--help", "--version"}) +
                        "; a command comes first: " + [&] {
                            std::string list;
                            for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
                            return list;
                        }());
            return int(retime::ExitCode::Usage);
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string message = e.what();
        if (argc >= 2 && commands.count(argv[1])) {
            const std::string unknown = unknownOption(*app.get_subcommand(argv[1]), argc, argv, 2);
            if (!unknown.empty()) message = unknown;
        }
        cli::printError("", message + " (see gltf-retime help " + (argc >= 2 ? std::string(argv[1]) : "") + ")");
        return int(retime::ExitCode::Usage);
    }
    int code = int(retime::ExitCode::Usage);
    try {
        for (CLI::App* sub : app.get_subcommands()) code = commands.at(sub->get_name())();
    } catch (const retime::Error& e) {
        code = cli::fail(e);
    } catch (const std::exception& e) {
        cli::printError("", std::string("internal error: ") + e.what());
        code = int(retime::ExitCode::Internal);
    }
    return cli::finishStdout(code);
}
