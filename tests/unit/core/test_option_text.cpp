// The option values both front ends take as text (the command line's flags, the Python module's keywords):
// what each accepts, what it refuses, and that a refusal names the option by its field for either front end
// to show as its own name.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>

#include "retime/error.hpp"
#include "retime/impl/option_text.hpp"

using namespace retime;

namespace {

// The message of the Usage error `parse` throws ("" when it throws none, or another kind).
std::string refusal(const std::function<void()>& parse) {
    try {
        parse();
    } catch (const Error& e) {
        return e.code == ExitCode::Usage ? e.what() : "";
    }
    return "";
}

TEST(OptionText, TrimTakesEitherSideAndRefusesWhatNamesNoRange) {
    const TrimRange both = parseTrimOption("0.25:1.5");
    EXPECT_EQ(both.start, 0.25);
    EXPECT_EQ(both.end, 1.5);
    EXPECT_EQ(parseTrimOption("-1:").start, -1.0);  // any finite seconds: the run says when a clip is missed
    EXPECT_FALSE(parseTrimOption("-1:").end);
    EXPECT_FALSE(parseTrimOption(":2").start);
    EXPECT_EQ(parseTrimOption(":2").end, 2.0);
    for (const char* text : {"1", "a:b", "1:2:3", "inf:", ":nan", "1x:2", ""})
        EXPECT_EQ(refusal([&] { parseTrimOption(text); }),
                  std::string("`timing.trim` '") + text + "' is not START:END in seconds")
            << text;
    EXPECT_EQ(refusal([] { parseTrimOption(":"); }), "`timing.trim` needs START, END or both");
    EXPECT_EQ(refusal([] { parseTrimOption("2:1"); }), "`timing.trim` range '2:1' is empty");
    EXPECT_EQ(refusal([] { parseTrimOption("1:1"); }), "`timing.trim` range '1:1' is empty");
}

TEST(OptionText, VertexDistancesAreUnitsOrPercentages) {
    const VertexDistance units = parseMaxVertexError("0.01"), percent = parseMaxVertexError("0.5%");
    EXPECT_EQ(units.value, 0.01);
    EXPECT_FALSE(units.relative);
    EXPECT_EQ(percent.value, 0.005);
    EXPECT_TRUE(percent.relative);
    EXPECT_EQ(parseMaxVertexError("0").value, 0.0);  // a bound of 0 is a gate nothing may pass
    for (const char* text : {"x", "-1", "-1%", "%", "", "1%%", "inf", "nan%", "0.1%x"})
        EXPECT_EQ(refusal([&] { parseMaxVertexError(text); }),
                  std::string("`maxVertexError` '") + text + "' is not a distance or a percentage (0.01, 0.5%)")
            << text;
    // a tolerance of 0 leaves compaction nothing to spend
    EXPECT_EQ(parseVertexTolerance("0.1%").value, 0.001);
    for (const char* text : {"0", "0%", "-0.1", "lots"})
        EXPECT_EQ(refusal([&] { parseVertexTolerance(text); }), std::string("`reduce.vertexTolerance` '") + text +
                                                                    "' is not a distance or a percentage (0.001, 0.1%)")
            << text;
}

TEST(OptionText, RatesAndByteCountsNameTheirOption) {
    EXPECT_EQ(parseRateOption("30000/1001", "timing.rate").num, 30000);
    EXPECT_EQ(parseRateOption("29.97", "repairTimes").den, 1001);
    EXPECT_EQ(refusal([] { parseRateOption("0", "repairTimes"); }),
              "`repairTimes` '0' is not a positive rate (try 30, 29.97, 30000/1001)");
    EXPECT_EQ(parseByteCount("100000", "maxMemory"), 100000u);
    EXPECT_EQ(parseByteCount("512k", "maxMemory"), 512u << 10);
    EXPECT_EQ(parseByteCount("2G", "read.maxResourceBytes"), std::uint64_t(2) << 30);
    // the largest count a unit allows, and one past it, which would wrap
    EXPECT_EQ(parseByteCount("17179869183G", "maxMemory"), std::uint64_t(17179869183) << 30);
    for (const char* text : {"0", "", "G", "1T", "1.5G", "-1", "1 G", "17179869184G", "1000000000000"})
        EXPECT_EQ(refusal([&] { parseByteCount(text, "maxMemory"); }),
                  std::string("`maxMemory` '") + text + "' is not a positive byte count (100000, 512M, 2G)")
            << text;
}

}  // namespace
