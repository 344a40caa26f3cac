// gltf-retime: the command line. Option parsing and printing only; the work is in the retime library.
#include <iostream>

#include "commands.hpp"
#include "retime/error.hpp"
#include "retime/gltf_write.hpp"

int main(int argc, char** argv) {
    CLI::App app{"gltf-retime: resample glTF 2.0 animations at a new frame rate with exact slerp and\n"
                 "hemisphere-aligned rotations, leaving everything else in the file untouched."};
    app.set_version_flag("--version", std::string("gltf-retime ") + RETIME_VERSION);
    app.require_subcommand(1);
    cli::Runner convert = cli::addConvert(app);
    cli::Runner resample = cli::addResample(app);
    retime::installTempFileCleanup();
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        cli::printError("", std::string(e.what()) + " (see --help)");
        return int(retime::ExitCode::Usage);
    }
    try {
        for (CLI::App* sub : app.get_subcommands()) {
            if (sub->get_name() == "convert") return convert();
            if (sub->get_name() == "resample") return resample();
        }
    } catch (const retime::Error& e) {
        cli::printError(e.path, e.what());
        return int(e.code);
    } catch (const std::exception& e) {
        cli::printError("", std::string("internal error: ") + e.what());
        return int(retime::ExitCode::Internal);
    }
    return int(retime::ExitCode::Usage);
}
