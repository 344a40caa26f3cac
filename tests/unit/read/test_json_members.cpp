// Member lookups of the library (white-box: json_check.hpp is internal): a member the structure check
// should have guaranteed but that is missing is an InputError naming it, never a read past the map; and
// normalized integers read the same in the float and the double path.
#include <gtest/gtest.h>

#include "read/component_type.hpp"
#include "read/json_check.hpp"
#include "retime/error.hpp"

using namespace retime;

namespace {

TEST(Required, APresentMemberIsReturned) {
    const Json j = Json::parse(R"({"accessors": [{"count": 3}]})");
    EXPECT_EQ(required(required(j, "accessors")[0], "count").get<int>(), 3);
}

TEST(Required, AMissingMemberIsAnInputErrorNamingIt) {
    const Json j = Json::parse(R"({"accessors": []})");
    try {
        required(j, "bufferViews");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("\"bufferViews\""), std::string::npos) << e.what();
    }
}

TEST(Required, ANonObjectIsAnInputError) {
    const Json j = Json::parse("[1, 2]");
    EXPECT_THROW(required(j, "count"), InputError);
}

TEST(NormalizedValue, TheSpecsFormulaInBothPrecisions) {
    EXPECT_EQ(normalizedValue(-128.0f, kByte), -1.0f);  // clamped: -128 / 127 is below -1
    EXPECT_EQ(normalizedValue(127.0f, kByte), 1.0f);
    EXPECT_EQ(normalizedValue(-32768.0, kShort), -1.0);
    EXPECT_EQ(normalizedValue(255.0, kUByte), 1.0);
    EXPECT_EQ(normalizedValue(65535.0f, kUShort), 1.0f);
    EXPECT_EQ(normalizedValue(1.0f, kShort), 1.0f / 32767.0f);  // one division in the reader's precision
    EXPECT_EQ(normalizedValue(1.0, kShort), 1.0 / 32767.0);
    EXPECT_EQ(normalizedValue(2.5f, kFloat), 2.5f);  // floats are not normalized
    EXPECT_EQ(componentSize(kUShort), 2);
    EXPECT_EQ(componentSize(1234), 0);
}

}  // namespace
