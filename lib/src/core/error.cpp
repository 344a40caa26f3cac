#include "retime/error.hpp"

namespace retime {

std::string withOptionNames(const std::string& text, const std::function<std::string(const std::string&)>& name) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
        // A doubled backtick is quoted text's (literalText): no mark is empty, so it never opens one.
        if (text[i] == '`' && i + 1 < text.size() && text[i + 1] == '`') {
            out += '`';
            ++i;
            continue;
        }
        const std::size_t close = text[i] == '`' ? text.find('`', i + 1) : std::string::npos;
        if (close == std::string::npos) {
            out += text[i];
            continue;
        }
        out += name(text.substr(i + 1, close - i - 1));
        i = close;
    }
    return out;
}

std::string literalText(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        out += c;
        if (c == '`') out += '`';
    }
    return out;
}

}  // namespace retime
