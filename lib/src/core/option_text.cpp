#include "retime/impl/option_text.hpp"

#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "retime/error.hpp"

namespace retime {

namespace {

[[noreturn]] void refuse(std::string_view field, std::string_view text, const std::string& problem) {
    throw Error(ExitCode::Usage, "", "`" + std::string(field) + "` '" + literalText(text) + "' " + problem);
}

// One side of a trim range: empty is no bound; anything but a whole finite number throws.
std::optional<double> trimSeconds(const std::string& side) {
    if (side.empty()) return std::nullopt;
    std::size_t used = 0;
    const double v = std::stod(side, &used);
    if (used != side.size() || !std::isfinite(v)) throw std::invalid_argument(side);
    return v;
}

// "VALUE" or "VALUE%", VALUE a finite number above 0 (or 0 too with `zeroAllowed`); `examples` ends the
// refusal's message.
VertexDistance vertexDistance(std::string_view text, std::string_view field, bool zeroAllowed, const char* examples) {
    std::string number(text);
    VertexDistance out;
    out.relative = !number.empty() && number.back() == '%';
    if (out.relative) number.pop_back();
    std::size_t used = 0;
    double value = -1;
    try {
        value = std::stod(number, &used);
    } catch (const std::exception&) {}
    if (used != number.size() || !(zeroAllowed ? value >= 0 : value > 0) || !std::isfinite(value))
        refuse(field, text, std::string("is not a distance or a percentage ") + examples);
    out.value = out.relative ? value / 100.0 : value;
    return out;
}

}  // namespace

FrameRate parseRateOption(std::string_view text, std::string_view field) {
    const std::optional<FrameRate> rate = parseFrameRate(text);
    if (!rate) refuse(field, text, "is not a positive rate (try 30, 29.97, 30000/1001)");
    return *rate;
}

TrimRange parseTrimOption(std::string_view text) {
    const std::string range(text);
    const std::size_t colon = range.find(':');
    TrimRange out;
    try {
        if (colon == std::string::npos) throw std::invalid_argument(range);
        out.start = trimSeconds(range.substr(0, colon));
        out.end = trimSeconds(range.substr(colon + 1));
    } catch (const std::exception&) {
        refuse("timing.trim", text, "is not START:END in seconds");
    }
    if (!out.start && !out.end) throw Error(ExitCode::Usage, "", "`timing.trim` needs START, END or both");
    if (out.start && out.end && !(*out.start < *out.end))
        throw Error(ExitCode::Usage, "", "`timing.trim` range '" + literalText(range) + "' is empty");
    return out;
}

VertexDistance parseMaxVertexError(std::string_view text) {
    return vertexDistance(text, "maxVertexError", true, "(0.01, 0.5%)");
}

VertexDistance parseVertexTolerance(std::string_view text) {
    return vertexDistance(text, "reduce.vertexTolerance", false, "(0.001, 0.1%)");
}

std::uint64_t parseByteCount(std::string_view text, std::string_view field) {
    std::size_t digits = 0;
    while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) ++digits;
    const std::string_view unit = text.substr(digits);
    const int shift = unit.empty() ? 0 : unit == "K" || unit == "k" ? 10 : unit == "M" ? 20 : unit == "G" ? 30 : -1;
    std::uint64_t value = 0;
    // (12 digits stoull reads without overflow; with K, M or G a value above 2^64 >> shift would wrap)
    const bool ok = digits > 0 && digits <= 12 && shift >= 0;
    if (ok) value = std::stoull(std::string(text.substr(0, digits)));
    if (!ok || value == 0 || value > (std::numeric_limits<std::uint64_t>::max() >> shift))
        refuse(field, text, "is not a positive byte count (100000, 512M, 2G)");
    return value << shift;
}

}  // namespace retime
