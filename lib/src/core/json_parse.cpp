#include "core/json_parse.hpp"

#include <algorithm>
#include <string>

#include "retime/error.hpp"

namespace retime {

Json parseJson(const std::uint8_t* p, std::size_t n, std::size_t fileOffset) {
    if (n >= 3 && p[0] == 0xEF && p[1] == 0xBB && p[2] == 0xBF) p += 3, n -= 3, fileOffset += 3;  // UTF-8 BOM
    while (n > 0 && p[n - 1] == 0) --n;  // some writers pad the GLB JSON chunk with NULs instead of spaces
    // One pass over the bytes: brackets outside strings (a backslash escapes the next byte inside one).
    std::size_t depth = 0;
    bool inString = false;
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t c = p[i];
        if (inString) {
            if (c == '\\') ++i;
            else if (c == '"') inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth)
                throw InputError("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels (at byte " +
                                 std::to_string(fileOffset + i) + ")");
        } else if ((c == ']' || c == '}') && depth) {
            --depth;
        }
    }
    try {
        return Json::parse(p, p + n);
    } catch (const Json::parse_error& e) {
        // nlohmann's e.byte is the 1-based index of the last byte it read (n + 1 at the end of the input):
        // the 0-based offset of the byte that broke the syntax, or the text's length when it ended early.
        const std::size_t at = fileOffset + (e.byte > 0 ? std::min<std::size_t>(e.byte - 1, n) : 0);
        // nlohmann's own words follow ("parse error at line 7, column 3: syntax error while parsing ..."),
        // their line and column counted within the text (a GLB's JSON chunk).
        std::string what = e.what();
        if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
        throw InputError("JSON syntax error at byte offset " + std::to_string(at) + ": " + what);
    } catch (const Json::exception& e) {
        std::string what = e.what();
        if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
        throw InputError("JSON syntax error: " + what);
    }
}

}  // namespace retime
