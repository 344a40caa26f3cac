#pragma once
// Numbers in messages and summaries: as short as they can be while keeping `significant` digits
// ("1.5", not "1.500000"; "0.000123"; "2.5e+07").
#include <cstdio>
#include <string>

namespace retime {

inline std::string formatNumber(double v, int significant = 6) {
    char b[40];
    std::snprintf(b, sizeof b, "%.*g", significant, v);
    return b;
}

// Byte counts for people: "812 B", "41 KB", "5.64 MB" (powers of 1024).
inline std::string formatBytes(double bytes) {
    if (bytes < 1024) return formatNumber(bytes, 4) + " B";
    if (bytes < 1024.0 * 1024.0) return formatNumber(bytes / 1024.0, 3) + " KB";
    return formatNumber(bytes / (1024.0 * 1024.0), 3) + " MB";
}

}  // namespace retime
