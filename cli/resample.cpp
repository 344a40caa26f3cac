#include <cmath>

#include "commands.hpp"
#include "retime/error.hpp"

namespace cli {

Runner addResample(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand("resample", "Retime animations: new frame rate, speed, duration, trim");
    cmd->footer(
        "Examples:\n"
        "  gltf-retime resample walk.glb -o walk_30.glb --fps 30\n"
        "  gltf-retime resample assets/ -o out/ --fps 30000/1001 --max-error 0.5 --report report.json\n"
        "  gltf-retime resample hero.gltf -o hero_cut.glb --trim 1.5:4 --speed 2 --animation Run");
    struct Options {
        CommonOptions common;
        std::string fps, trim;
        std::optional<double> speed, duration, maxError;
        std::optional<double> maxWeightError;
        std::string maxVertexError;
        bool keepTrimTimes = false;
        std::vector<std::string> animations;
    };
    auto o = std::make_shared<Options>();
    addCommonOptions(*cmd, o->common);
    cmd->add_option("--fps", o->fps, "output frame rate: 30, 29.97, 24000/1001, ...");
    cmd->add_option("--speed", o->speed, "playback speed factor (2 = twice as fast)");
    cmd->add_option("--duration", o->duration, "make each selected animation last SECONDS");
    cmd->add_option("--trim", o->trim, "keep source range START:END in seconds (either side may be empty)");
    cmd->add_flag("--keep-trim-times", o->keepTrimTimes, "with --trim, keep source times instead of starting at 0");
    // One value per occurrence: a repeatable option must not swallow the input path after it.
    cmd->add_option("--animation", o->animations, "only this animation (name or index); repeatable")
        ->expected(1)
        ->allow_extra_args(false)
        ->take_all();
    cmd->add_option("--max-error", o->maxError, "fail (exit 3, nothing written) if a rotation deviates more (degrees)");
    cmd->add_option("--max-vertex-error", o->maxVertexError,
                    "fail (exit 3, nothing written) if a skinned vertex moves further: VALUE scene units, or VALUE% of "
                    "the skin's size");
    cmd->add_option("--max-weight-error", o->maxWeightError,
                    "fail (exit 3, nothing written) if a morph weight deviates more (absolute, 0.01)");
    cmd->get_option("--speed")->excludes(cmd->get_option("--duration"));

    return [o] {
        using retime::Error;
        using retime::ExitCode;
        retime::JobOptions job;
        job.inPlace = o->common.inPlace;
        job.retime = true;
        job.animations = o->animations;
        retime::RetimeOptions& t = job.timing;
        if (o->fps.empty() && !o->speed && !o->duration && o->trim.empty())
            throw Error(ExitCode::Usage, "", "resample needs at least one of --fps, --speed, --duration, --trim");
        if (!o->fps.empty()) t.rate = retime::parseRateOption(o->fps, "timing.rate");
        if (o->speed && !(*o->speed > 0 && std::isfinite(*o->speed)))
            throw Error(ExitCode::Usage, "", "--speed must be a positive number");
        if (o->duration && !(*o->duration > 0 && std::isfinite(*o->duration)))
            throw Error(ExitCode::Usage, "", "--duration must be a positive number of seconds");
        if (o->maxError && !(*o->maxError >= 0 && std::isfinite(*o->maxError)))
            throw Error(ExitCode::Usage, "", "--max-error must be a non-negative number of degrees");
        t.speed = o->speed;
        t.duration = o->duration;
        t.keepTrimTimes = o->keepTrimTimes;
        if (o->keepTrimTimes && o->trim.empty())
            throw Error(ExitCode::Usage, "", "--keep-trim-times only applies with --trim");
        if (!o->trim.empty()) {
            const retime::TrimRange range = retime::parseTrimOption(o->trim);
            t.trimStart = range.start, t.trimEnd = range.end;
        }
        job.maxErrorDegrees = o->maxError;
        if (o->maxWeightError && !(*o->maxWeightError >= 0 && std::isfinite(*o->maxWeightError)))
            throw Error(ExitCode::Usage, "", "--max-weight-error must be a non-negative number (a weight, 0.01)");
        job.maxWeightError = o->maxWeightError;
        if (!o->maxVertexError.empty()) {
            const retime::VertexDistance bound = retime::parseMaxVertexError(o->maxVertexError);
            job.maxVertexError = bound.value, job.maxVertexRelative = bound.relative;
        }

        if (job.maxWeightError && o->common.noMeasure)
            throw Error(ExitCode::Usage, "", "--no-measure leaves --max-weight-error nothing to check");
        return runFiles("resample", o->common, job);
    };
}

}  // namespace cli
