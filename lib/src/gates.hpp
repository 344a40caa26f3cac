#pragma once
// The gates (internal): --max-error on each angle channel (metric.hpp), --max-vertex-error on each skin
// and prop; and the one-line message naming the worst offender of each and how many exceed.
#include <string>

#include "retime/pipeline.hpp"

namespace retime {

void applyRotationGate(ChannelReport& channel, const JobOptions& o);
void checkVertexGate(AnimationReport& animation, const JobOptions& o);
std::string gateMessage(const FileReport& report, const JobOptions& o);

}  // namespace retime
