#pragma once
// Before any work on a file (internal): which animations the job selects, each one's retime plan, the
// output's estimated size, and the output paths checked against what the input reads.
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "retime/pipeline.hpp"

namespace retime {

// By name or index; Error(Usage) naming the animations there are (and the one meant when only the
// case differs) for one that does not exist. Empty `wanted`: all.
std::set<std::size_t> selectAnimations(const std::vector<std::string>& names, const std::vector<std::string>& wanted,
                                       const std::string& file);

// The selected animations' key times (clipTimes), per animation (those not selected left empty), checked
// against glTF's rule for them: without `repair`, Error(BadInput) naming every selected clip that breaks
// it and both ways out (`repair`, or when retiming `animations` selecting the others); with it, Error(BadInput) for a
// clip that would have no channel left.
std::vector<ClipTimes> checkClipTimes(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o,
                                      const std::filesystem::path& input);

// The plan for one animation: its range over every channel (as `repair` and `repairTimes` leave it), then the options applied to it.
RetimePlan planFor(const Document& doc, std::size_t animation, const RetimeOptions& timing,
                   const std::filesystem::path& input, bool repair = false,
                   const std::optional<FrameRate>& repairTimes = std::nullopt);

// Error(Usage) for a trim that leaves nothing of a selected clip, times beyond float32, or more keys than
// the job allows, estimated from the plans before any work.
void checkOutputSize(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o,
                     const std::filesystem::path& input);

// Error(Usage) when a file the output writes (its buffer, copied images) is one the input reads.
void checkOutputPaths(const Document& doc, const std::filesystem::path& output, const JobOptions& o);

// Bytes of the accessors the selected animations' samplers read now (before they are replaced).
std::size_t animationBytes(const Document& doc, const std::set<std::size_t>& chosen);

}  // namespace retime
