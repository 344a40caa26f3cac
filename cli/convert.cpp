#include "commands.hpp"

namespace cli {

Runner addConvert(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand(
        "convert", "Rewrite glTF <-> GLB with animation values unchanged; animation data becomes tightly packed FLOAT");
    cmd->footer(
        "Examples:\n"
        "  gltf-retime convert scene.gltf -o scene.glb\n"
        "  gltf-retime convert assets/ -o packed/ --format glb -j 4");
    auto common = std::make_shared<CommonOptions>();
    addCommonOptions(*cmd, *common);
    return [common] {
        retime::JobOptions job;
        job.inPlace = common->inPlace;
        return runFiles("convert", *common, job);
    };
}

}  // namespace cli
