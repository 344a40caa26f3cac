#include "boundary_options.hpp"

#include <filesystem>

#include "retime/error.hpp"
#include "retime/retime.hpp"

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

retime::ReadBoundary boundaryFrom(const BoundaryOptions& o) {
    retime::ReadBoundary b;
    b.strict = o.strict;
    for (const std::string& r : o.allowRoots) {
        std::error_code ec;
        if (!std::filesystem::is_directory(r, ec))
            throw retime::Error(retime::ExitCode::Usage, r, "--allow-root must name an existing folder");
        b.allowRoots.push_back(r);
    }
    if (!o.maxResourceBytes.empty())
        b.maxResourceBytes = retime::parseByteCount(o.maxResourceBytes, "read.maxResourceBytes");
    return b;
}

}  // namespace cli
