#include "retime/impl/json_text.hpp"

#include <vector>

#include "retime/error.hpp"
#include "core/utf8.hpp"
#include "read/json_check.hpp"

namespace retime {

namespace {

// Inside the process a byte b that is not valid UTF-8 is held as two noncharacters, U+FDD0 + (b >> 4)
// and U+FDE0 + (b & 15) (b >= 0x80, so the first is U+FDD8..U+FDDF), which nlohmann::json carries as
// valid UTF-8; the serialized text turns each pair into "\udcXX".
void appendByte(std::string& out, unsigned char b) {
    out += "\xEF\xB7";
    out += char(0x90 + (b >> 4));  // U+FDD0 + hi: EF B7 (90 + hi)
    out += "\xEF\xB7";
    out += char(0xA0 + (b & 15));  // U+FDE0 + lo: EF B7 (A0 + lo)
}

std::string toInternal(const std::string& s) {
    std::string out;
    bool changed = false;
    for (std::size_t i = 0; i < s.size();) {
        char32_t cp = 0;
        const std::size_t n = utf8At(s, i, &cp);
        if (n && !(cp >= 0xFDD8 && cp <= 0xFDEF)) {
            out.append(s, i, n);
            i += n;
            continue;
        }
        const std::size_t bad = n ? n : 1;
        for (std::size_t k = 0; k < bad; ++k) appendByte(out, static_cast<unsigned char>(s[i + k]));
        i += bad, changed = true;
    }
    return changed ? out : s;
}

std::string fromInternal(const std::string& s) {
    if (s.find("\xEF\xB7") == std::string::npos) return s;
    std::string out;
    for (std::size_t i = 0; i < s.size();) {
        const auto u = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
        if (i + 6 <= s.size() && u(i) == 0xEF && u(i + 1) == 0xB7 && u(i + 2) >= 0x98 && u(i + 2) <= 0x9F &&
            u(i + 3) == 0xEF && u(i + 4) == 0xB7 && u(i + 5) >= 0xA0 && u(i + 5) <= 0xAF) {
            out += char((u(i + 2) - 0x90) << 4 | (u(i + 5) - 0xA0));
            i += 6;
        } else {
            out += s[i++];
        }
    }
    return out;
}

// Applies f to every string of the value, keys included (objects are rebuilt where a key changes).
template <class F>
void mapStrings(Json& root, F&& f) {
    std::vector<Json*> stack{&root};
    while (!stack.empty()) {
        Json* j = stack.back();
        stack.pop_back();
        if (j->is_string()) {
            *j = f(j->get_ref<const std::string&>());
        } else if (j->is_array()) {
            for (Json& v : *j) stack.push_back(&v);
        } else if (j->is_object()) {
            bool keysChange = false;
            for (auto& [k, v] : j->items()) keysChange = keysChange || f(k) != k;
            if (keysChange) {
                Json rebuilt = Json::object();
                for (auto& [k, v] : j->items()) rebuilt[f(k)] = std::move(v);
                *j = std::move(rebuilt);
            }
            for (auto& [k, v] : j->items()) stack.push_back(&v);
        }
    }
}

}  // namespace

std::string dumpJson(const Json& j, int indent) {
    Json copy = j;
    mapStrings(copy, toInternal);
    const std::string text = copy.dump(indent);
    if (text.find("\xEF\xB7") == std::string::npos) return text;
    static const char* hex = "0123456789abcdef";
    std::string out;
    for (std::size_t i = 0; i < text.size();) {
        const auto u = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
        if (i + 6 <= text.size() && u(i) == 0xEF && u(i + 1) == 0xB7 && u(i + 2) >= 0x98 && u(i + 2) <= 0x9F &&
            u(i + 3) == 0xEF && u(i + 4) == 0xB7 && u(i + 5) >= 0xA0 && u(i + 5) <= 0xAF) {
            out += "\\udc";
            out += hex[u(i + 2) - 0x90];
            out += hex[u(i + 5) - 0xA0];
            i += 6;
        } else {
            out += text[i++];
        }
    }
    return out;
}

Json parseJsonText(const std::string& text) {
    // "\udcXX" (a lone low surrogate, which a JSON parser refuses) becomes the internal pair first.
    std::string pre;
    pre.reserve(text.size());
    bool inString = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (!inString) {
            inString = c == '"';
            pre += c;
            continue;
        }
        if (c == '"') {
            inString = false;
            pre += c;
        } else if (c == '\\' && i + 1 < text.size()) {
            auto lowerAt = [&](std::size_t k) { return char(std::tolower(static_cast<unsigned char>(text[k]))); };
            if (i + 5 < text.size() && text[i + 1] == 'u' && lowerAt(i + 2) == 'd' && lowerAt(i + 3) == 'c' &&
                std::string("89abcdef").find(lowerAt(i + 4)) != std::string::npos &&
                std::isxdigit(static_cast<unsigned char>(text[i + 5]))) {
                pre += "\\ufdd";
                pre += lowerAt(i + 4);
                pre += "\\ufde";
                pre += lowerAt(i + 5);
                i += 5;
            } else {
                pre += c;
                pre += text[++i];
            }
        } else {
            pre += c;
        }
    }
    Json j = parseJson(pre);
    mapStrings(j, fromInternal);
    return j;
}

}  // namespace retime
