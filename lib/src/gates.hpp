#pragma once
// The gates (internal): --max-error on each angle channel (metric.hpp), --max-vertex-error on each skin
// and prop; and the one-line message naming the worst offender of each and how many exceed.
#include <string>

#include "retime/pipeline.hpp"

namespace retime {

void applyRotationGate(ChannelReport& channel, const JobOptions& o);
// Compacted output against the tolerances given (compact.hpp): a channel's reduction deviation, a skin's
// compacted vertex deviation.
void checkToleranceGate(ChannelReport& channel, const Track& unreduced, const JobOptions& o, const std::vector<double>& worldScales);
void checkVertexToleranceGate(AnimationReport& animation, const CompactResult& compaction);
void checkVertexGate(AnimationReport& animation, const JobOptions& o);
std::string gateMessage(const FileReport& report, const JobOptions& o);

}  // namespace retime
