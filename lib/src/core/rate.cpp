#include "retime/impl/rate.hpp"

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

namespace {

// A decimal number ("12.5", "1e6", "2.997e1") as an exact ratio, or nothing when it is malformed, its
// numerator would not fit 64 bits or its denominator would pass 10^18.
struct Decimal {
    std::int64_t num = 0, den = 1;
    bool fractional = false;  // written with digits after the point (after applying the exponent)
};

std::optional<Decimal> parseDecimal(std::string_view s) {
    constexpr std::int64_t kLimit = 1000000000000000000;  // 10^18
    std::size_t i = 0;
    std::int64_t mantissa = 0;
    int digits = 0, fracDigits = 0;
    bool point = false;
    for (; i < s.size(); ++i) {
        char c = s[i];
        if (c == '.' && !point) {
            point = true;
            continue;
        }
        if (c < '0' || c > '9') break;
        if (__builtin_mul_overflow(mantissa, 10, &mantissa) || __builtin_add_overflow(mantissa, c - '0', &mantissa))
            return std::nullopt;
        ++digits;
        if (point) ++fracDigits;
    }
    if (digits == 0) return std::nullopt;
    int exponent = 0;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        bool negative = false;
        if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
        int e = 0, expDigits = 0;
        for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, ++expDigits)
            if ((e = e * 10 + (s[i] - '0')) > 40) return std::nullopt;
        if (expDigits == 0) return std::nullopt;
        exponent = negative ? -e : e;
    }
    if (i != s.size()) return std::nullopt;
    Decimal d;
    int scale = exponent - fracDigits;
    d.num = mantissa;
    for (; scale > 0; --scale) {
        if (__builtin_mul_overflow(d.num, 10, &d.num)) return std::nullopt;
    }
    for (; scale < 0; ++scale) {
        if (d.den > kLimit / 10) return std::nullopt;
        d.den *= 10;
    }
    std::int64_t g = std::gcd(d.num, d.den);
    if (g > 1) d.num /= g, d.den /= g;
    d.fractional = d.den != 1;
    return d;
}

}  // namespace

std::optional<FrameRate> parseFrameRate(std::string_view text) {
    if (auto slash = text.find('/'); slash != std::string_view::npos) {
        auto n = parseInt(text.substr(0, slash)), d = parseInt(text.substr(slash + 1));
        if (!n || !d) return std::nullopt;
        return reduced(*n, *d);
    }
    auto d = parseDecimal(text);
    if (!d) return std::nullopt;
    // NTSC: N * 1000/1001 written to the digits given (29.97, 23.976, 59.94, ...): within half a unit of
    // the last digit written.
    if (d->fractional) {
        const std::size_t point = text.find('.');
        const bool plain = point != std::string_view::npos && text.find_first_of("eE") == std::string_view::npos;
        const double value = double(d->num) / double(d->den);
        const double halfUnit = plain ? 0.5 * std::pow(10.0, -double(text.size() - point - 1)) : 0.0;
        std::int64_t n = std::llround(value * 1.001);
        if (plain && n > 0 && std::abs(double(n) * 1000.0 / 1001.0 - value) <= halfUnit) return reduced(n * 1000, 1001);
    }
    return reduced(d->num, d->den);
}

}  // namespace retime
