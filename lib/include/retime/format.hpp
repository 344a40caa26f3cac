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

}  // namespace retime
