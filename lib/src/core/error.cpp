#include "retime/error.hpp"

namespace retime {

std::string withOptionNames(const std::string& text, const std::function<std::string(const std::string&)>& name) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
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

}  // namespace retime
