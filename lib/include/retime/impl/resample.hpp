#pragma once
// Retiming (speed, target duration, trim) and resampling onto a frame grid. Pure math on the track model.
//
// Time model: a clip's source time s and output time t are related by s = shift + t * speed. Trim keeps the
// source range [trimStart, trimEnd]; by default the kept range moves to start at 0 (shift = trimStart),
// `keepTrimTimes` keeps the source times instead. With a frame rate the output keys of each channel are the
// grid times k / rate strictly inside the channel's own output range plus that range's exact first and last
// times, so durations never change; without one the source keys are kept (times mapped, cut at the trim).
#include <optional>

#include "retime/impl/rate.hpp"
#include "retime/impl/track.hpp"

namespace retime {

struct RetimeOptions {
    std::optional<FrameRate> rate;
    std::optional<double> speed;      // 2 plays twice as fast; exclusive with duration
    std::optional<double> duration;   // seconds the clip's (trimmed) length should last
    std::optional<double> trimStart;  // source seconds; open side = the clip's own start / end
    std::optional<double> trimEnd;
    bool keepTrimTimes = false;
};

// Throws Error(Usage) (message fit for the user) when speed/duration are not positive and
// finite, when both are given, or when the trim range is empty or misses the clip.
RetimePlan planRetime(const Clip& clip, const RetimeOptions& options);
RetimePlan planRetime(double clipStart, double clipEnd, const RetimeOptions& options);

// The track over the plan's range. STEP stays STEP; with a rate LINEAR and CUBICSPLINE become LINEAR,
// without one the interpolation is kept (CUBICSPLINE tangents rescaled for the new timing, split exactly
// at trim points). Rotation values come out unit length; hemispheres are not touched here.
Track retimeTrack(const Track& source, const RetimePlan& plan);

// The output key times of one channel on a frame grid, as float32 like the file will hold them.
// Throws Error(Usage) when frame numbers there would not be exact in double (|t * rate| >= 2^52).
std::vector<float> frameGrid(double outStart, double outEnd, const FrameRate& rate);

// An upper bound on the keys retimeTrack writes for a channel with `sourceKeys` keys over source times
// [start, end], computed before any work so that absurd requests can be refused. Infinite when the
// output times would not fit float32.
double estimateOutputKeys(double start, double end, std::size_t sourceKeys, const RetimePlan& plan);

}  // namespace retime
