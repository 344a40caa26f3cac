#pragma once
// Option values written as text, parsed the one way every front end reads them: the command line's flags
// and the Python module's keywords (a number there is written as its text first). Each refusal is an
// Error(Usage) naming the option by its JobOptions field in backticks (`timing.trim`), which each front
// end shows as its own name for it (withOptionNames: "--trim", "trim").
#include <cstdint>
#include <optional>
#include <string_view>

#include "retime/impl/rate.hpp"

namespace retime {

// A frame rate as parseFrameRate reads it, for the option `field` ("timing.rate", "repairTimes").
FrameRate parseRateOption(std::string_view text, std::string_view field);

// A source range in seconds (RetimeOptions::trimStart, trimEnd).
struct TrimRange {
    std::optional<double> start, end;
};
// `timing.trim` as "START:END", finite seconds, either side empty but not both, START < END.
TrimRange parseTrimOption(std::string_view text);

// A distance in scene units, or with `relative` a fraction of the skin's size (its rest diagonal; a prop's
// shell diameter), from "0.01" or "0.5%".
struct VertexDistance {
    double value = 0.0;
    bool relative = false;
};
// `maxVertexError`: a distance or a percentage, 0 or more.
VertexDistance parseMaxVertexError(std::string_view text);
// `reduce.vertexTolerance`: a distance or a percentage, more than 0.
VertexDistance parseVertexTolerance(std::string_view text);

// A byte count for the option `field` ("maxMemory", "read.maxResourceBytes"): digits, then K, M or G
// (powers of 1024), more than 0 and at most 2^64 - 1.
std::uint64_t parseByteCount(std::string_view text, std::string_view field);

}  // namespace retime
