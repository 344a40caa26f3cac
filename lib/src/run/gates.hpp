#pragma once
// The gates (internal): --max-error on each angle channel (metric.hpp), --max-weight-error on each morph
// weights channel, --max-vertex-error on each skin, mesh and prop; and the one-line message naming the worst offender of each and how many exceed.
#include <string>

#include "retime/pipeline.hpp"

namespace retime {

// The per-channel gates: --max-error on an angle channel, --max-weight-error on a weights channel.
void applyRotationGate(ChannelReport& channel, const JobOptions& o);
// Compacted output against the tolerances given (compact.hpp): a channel's reduction deviation where the
// channel tolerances bound the reduction; a skin's compacted vertex deviation against a given vertex
// tolerance, or against the default bound when rotations are quantized.
void checkToleranceGate(ChannelReport& channel, const Track& unreduced, const JobOptions& o,
                        const std::vector<double>& worldScales, const CompactResult& done);
void checkVertexToleranceGate(AnimationReport& animation, const CompactResult& compaction, const JobOptions& o);
void checkVertexGate(AnimationReport& animation, const JobOptions& o);
std::string gateMessage(const FileReport& report, const JobOptions& o);

}  // namespace retime
