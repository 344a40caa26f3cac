#include "boundary_options.hpp"

#include <cctype>
#include <filesystem>
#include <limits>

#include "retime/error.hpp"

namespace cli {

void addBoundaryOptions(CLI::App& cmd, BoundaryOptions& o) {
    cmd.add_option("--allow-root", o.allowRoots,
                   "a folder besides the input's own that its buffers and images may be read from (repeatable)")
        ->expected(1)
        ->allow_extra_args(false)
        ->take_all();
    cmd.add_option("--max-resource-bytes", o.maxResourceBytes,
                   "refuse a buffer or image file larger than this (bytes, or with K, M, G; default 2G)");
}

void addStrictOption(CLI::App& cmd, BoundaryOptions& o) {
    cmd.add_flag("--strict", o.strict,
                 "an image whose file is missing is an error (exit 4) instead of a warning with its URI kept");
}

std::uint64_t byteCount(const std::string& s, const char* flag) {
    std::size_t digits = 0;
    while (digits < s.size() && std::isdigit(static_cast<unsigned char>(s[digits]))) ++digits;
    const std::string unit = s.substr(digits);
    const int shift = unit.empty() ? 0 : unit == "K" || unit == "k" ? 10 : unit == "M" ? 20 : unit == "G" ? 30 : -1;
    std::uint64_t value = 0;
    bool ok = digits > 0 && digits <= 12 && shift >= 0;
    if (ok) value = std::stoull(s.substr(0, digits));
    // (12 digits and a G stay below 2^64 only up to about 1.7e10: beyond that the count would wrap)
    if (!ok || value == 0 || value > (std::numeric_limits<std::uint64_t>::max() >> shift))
        throw retime::Error(retime::ExitCode::Usage, "",
                            std::string(flag) + " '" + s + "' is not a positive byte count (100000, 512M, 2G)");
    return value << shift;
}

retime::ReadBoundary boundaryFrom(const BoundaryOptions& o) {
    retime::ReadBoundary b;
    b.strict = o.strict;
    for (const std::string& r : o.allowRoots) {
        std::error_code ec;
        if (!std::filesystem::is_directory(r, ec))
            throw retime::Error(retime::ExitCode::Usage, r, "--allow-root must name an existing folder");
        b.allowRoots.push_back(r);
    }
    if (!o.maxResourceBytes.empty()) b.maxResourceBytes = byteCount(o.maxResourceBytes, "--max-resource-bytes");
    return b;
}

}  // namespace cli
