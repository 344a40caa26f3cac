// The library's one base64 (white-box: base64.hpp is internal), as data: URIs are written and read.
#include <gtest/gtest.h>

#include <random>

#include "boundary/base64.hpp"
#include "boundary/uri.hpp"

using namespace retime;

namespace {

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(Base64, KnownVectors) {
    // RFC 4648, section 10
    const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                           {"f", "Zg=="},
                                                           {"fo", "Zm8="},
                                                           {"foo", "Zm9v"},
                                                           {"foob", "Zm9vYg=="},
                                                           {"fooba", "Zm9vYmE="},
                                                           {"foobar", "Zm9vYmFy"}};
    for (const auto& [plain, coded] : vectors) {
        EXPECT_EQ(encodeBase64(bytes(plain)), coded);
        std::vector<std::uint8_t> back;
        ASSERT_TRUE(decodeBase64(coded, &back));
        EXPECT_EQ(back, bytes(plain));
    }
}

TEST(Base64, RoundTripsEveryLengthAndByte) {
    std::mt19937 rng(5);
    for (std::size_t n = 0; n < 300; ++n) {
        std::vector<std::uint8_t> d(n);
        for (auto& b : d) b = std::uint8_t(rng());
        std::vector<std::uint8_t> back;
        ASSERT_TRUE(decodeBase64(encodeBase64(d), &back));
        EXPECT_EQ(back, d) << n;
    }
}

TEST(Base64, ReadsWhatFilesInTheWildHold) {
    std::vector<std::uint8_t> out;
    // URL-safe alphabet, wrapped lines, missing padding
    ASSERT_TRUE(decodeBase64("-_-_\r\nZm9v YmE", &out));
    EXPECT_EQ(out, (std::vector<std::uint8_t>{0xfb, 0xff, 0xbf, 'f', 'o', 'o', 'b', 'a'}));
    EXPECT_FALSE(decodeBase64("Zm9v*", &out));
    ASSERT_TRUE(decodeDataUri("data:application/octet-stream;base64,Zm9vYmFy", &out));
    EXPECT_EQ(out, bytes("foobar"));
    ASSERT_TRUE(decodeDataUri("data:text/plain,a%20b", &out));
    EXPECT_EQ(out, bytes("a b"));
    EXPECT_FALSE(decodeDataUri("data:;base64,Zm9v!", &out));
    EXPECT_FALSE(decodeDataUri("data:no-comma", &out));
}

}  // namespace
