#pragma once
// The JSON report (--report) and the short human summary.
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/pipeline.hpp"

namespace retime {

struct RunInfo {
    std::string version;
    std::string command;  // "resample" / "convert"
    Json options;         // as the user gave them
};

// Totals per animation and per file are derived here from the channel entries.
Json fileReportJson(const FileReport& report);
Json runReportJson(const RunInfo& info, const std::vector<Json>& files);

// A few lines for stderr: what was done to each file and where it went.
std::string summary(const FileReport& report);

}  // namespace retime
