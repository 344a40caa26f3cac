#include "retime/rate.hpp"

#include <charconv>
#include <cmath>
#include <numeric>

namespace retime {

std::string FrameRate::toString() const {
    return den == 1 ? std::to_string(num) : std::to_string(num) + "/" + std::to_string(den);
}

static std::optional<std::int64_t> parseInt(std::string_view s) {
    std::int64_t v = 0;
    if (s.empty()) return std::nullopt;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
    return v;
}

static std::optional<FrameRate> reduced(std::int64_t num, std::int64_t den) {
    if (num <= 0 || den <= 0) return std::nullopt;
    std::int64_t g = std::gcd(num, den);
    return FrameRate{num / g, den / g};
}

std::optional<FrameRate> parseFrameRate(std::string_view text) {
    if (auto slash = text.find('/'); slash != std::string_view::npos) {
        auto n = parseInt(text.substr(0, slash)), d = parseInt(text.substr(slash + 1));
        if (!n || !d) return std::nullopt;
        return reduced(*n, *d);
    }
    auto dot = text.find('.');
    if (dot == std::string_view::npos) {
        auto n = parseInt(text);
        return n ? reduced(*n, 1) : std::nullopt;
    }
    std::string_view whole = text.substr(0, dot), frac = text.substr(dot + 1);
    if (frac.empty() || frac.size() > 9 || frac.find_first_not_of("0123456789") != std::string_view::npos)
        return std::nullopt;
    auto w = whole.empty() ? std::optional<std::int64_t>(0) : parseInt(whole);
    auto f = parseInt(frac);
    if (!w || !f || *w < 0 || *w > 1000000000) return std::nullopt;
    std::int64_t scale = 1;
    for (std::size_t i = 0; i < frac.size(); ++i) scale *= 10;
    std::int64_t num = *w * scale + *f;
    // NTSC: N * 1000/1001 written to the digits given (29.97, 23.976, 59.94, ...).
    if (*f != 0) {
        double value = double(num) / double(scale);
        std::int64_t n = std::llround(value * 1.001);
        if (n > 0 && std::abs(double(n) * 1000.0 / 1001.0 - value) <= 0.5 / double(scale))
            return reduced(n * 1000, 1001);
    }
    return reduced(num, scale);
}

}  // namespace retime
