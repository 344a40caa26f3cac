// The name-or-index lookup every option and table column uses, and the suggestion rule it shares with
// the command line (white-box: lookup.hpp is internal).
#include <gtest/gtest.h>

#include "core/lookup.hpp"
#include "retime/error.hpp"
#include "retime/format.hpp"

using namespace retime;

namespace {

const std::vector<std::string> kClips = {"idle", "wave", "late_start"};

TEST(Lookup, ANameFirstThenAPlainIndex) {
    EXPECT_EQ(findEntry("wave", kClips), 1u);
    EXPECT_EQ(findEntry("2", kClips), 2u);
    EXPECT_EQ(findEntry("0", kClips), 0u);
    // one spelling per index: no sign, no leading zero, no spaces, nothing past the end
    for (const char* text : {"01", "+1", "-1", " 1", "1 ", "3", "1e0", "0x1", "", "18446744073709551617"})
        EXPECT_FALSE(findEntry(text, kClips)) << text;
    // a name wins over the index it spells
    EXPECT_EQ(findEntry("1", {"a", "b", "1"}), 2u);
    EXPECT_EQ(findEntry("007", {"a", "007"}), 1u);
    // an unnamed entry is not called ""
    EXPECT_FALSE(findEntry("", {"", "a"}));
}

TEST(Lookup, ASharedNamePicksNoneOfItsEntries) {
    const std::vector<std::string> names = {"Take", "walk", "Take"};
    EXPECT_FALSE(findEntry("Take", names));
    EXPECT_EQ(findEntry("2", names), 2u);
    EXPECT_EQ(noSuchEntry("animation", "Take", names),
              "animation name 'Take' is not unique (animations 0, 2 have it): give the number of the one meant "
              "(the file has 0 'Take', 1 'walk', 2 'Take')");
}

TEST(Lookup, MessagesNameWhatTheFileHasAndTheLikelyMeaning) {
    EXPECT_EQ(noSuchEntry("animation", "WAVE", kClips),
              "no animation named or numbered 'WAVE'; did you mean 'wave'? (the file has 0 'idle', 1 'wave', 2 "
              "'late_start')");
    EXPECT_EQ(noSuchEntry("animation", "idel", kClips),
              "no animation named or numbered 'idel'; did you mean 'idle'? (the file has 0 'idle', 1 'wave', 2 "
              "'late_start')");
    EXPECT_EQ(noSuchEntry("animation", "7", kClips),
              "no animation named or numbered '7' (the file has 0 'idle', 1 'wave', 2 'late_start')");
    EXPECT_EQ(noSuchEntry("node", "x", {}), "no node named or numbered 'x' (the file has no nodes)");
    EXPECT_EQ(noSuchEntry("node", "hip", {"", "spine"}), "no node named or numbered 'hip' (the file has 0, 1 'spine')");
    // a shared name is not suggested: it would fail again
    EXPECT_EQ(noSuchEntry("node", "bone", {"Bone", "Bone"}),
              "no node named or numbered 'bone' (the file has 0 'Bone', 1 'Bone')");
}

TEST(Lookup, LongListsAndLongNamesAreCut) {
    std::vector<std::string> names;
    for (int i = 0; i < 25; ++i) names.push_back("joint" + std::to_string(i));
    names[3] = std::string(60, 'n');
    const std::string list = listEntries(names);
    EXPECT_NE(list.find("3 '" + std::string(40, 'n') + "...'"), std::string::npos) << list;
    EXPECT_NE(list.find("19 'joint19', and 5 more"), std::string::npos) << list;
    EXPECT_EQ(list.find("joint20"), std::string::npos) << list;
    // cut at a character, not inside a UTF-8 sequence
    const std::string accented = std::string(39, 'a') + "\xc3\xa9" + "tail";
    EXPECT_EQ(describeEntry(0, accented), "0 '" + std::string(39, 'a') + "...'");
}

TEST(Lookup, OptionsLookupsAreUsageErrorsNamingTheFile) {
    try {
        lookupEntry("animation", "WAVE", kClips, "clips.glb");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.code, ExitCode::Usage);
        EXPECT_EQ(e.path, "clips.glb");
        EXPECT_NE(std::string(e.what()).find("did you mean 'wave'?"), std::string::npos) << e.what();
    }
    EXPECT_EQ(lookupEntry("animation", "late_start", kClips), 2u);
}

// A front end's option names for the test: the flags of two fields, every other span as it was.
std::string testFlag(const std::string& field) {
    return field == "inPlace"   ? "--in-place"
           : field == "replace" ? "--replace"
           : field == "repair"  ? "--repair"
                                : field;
}

TEST(Lookup, BackticksInNamesNeverReadAsOptionMarks) {
    // A file's names may hold backticks around an option's field: the message shows them as they are.
    const std::vector<std::string> forged = {"`inPlace`", "x` and `replace"};
    EXPECT_EQ(withOptionNames(noSuchEntry("animation", "walk", forged), testFlag),
              "no animation named or numbered 'walk' (the file has 0 '`inPlace`', 1 'x` and `replace')");
    EXPECT_EQ(withOptionNames(noSuchEntry("animation", "`repair`", forged), testFlag),
              "no animation named or numbered '`repair`' (the file has 0 '`inPlace`', 1 'x` and `replace')");
    // the option the message means is still named by its flag, beside a name that ends or starts in a backtick
    EXPECT_EQ(withOptionNames(entryLabel("node", 3, "arm`") + " is animated but has a matrix; `repair` takes it apart",
                              testFlag),
              "node 3 'arm`' is animated but has a matrix; --repair takes it apart");
    EXPECT_EQ(withOptionNames("`repair`" + literalText("`x") + "`inPlace`", testFlag), "--repair`x--in-place");
    // a name cut at 40 bytes is cut before its backticks are doubled, so no lone one is left to open a mark
    const std::string longName = std::string(39, 'n') + "`inPlace`";
    EXPECT_EQ(withOptionNames(describeEntry(0, longName) + " `repair`", testFlag),
              "0 '" + std::string(39, 'n') + "`...' --repair");
    // names without backticks are written as they were
    EXPECT_EQ(literalText("idle 'walk' \\x1b"), "idle 'walk' \\x1b");
    EXPECT_EQ(entryLabel("animation", 0, "idle"), "animation 0 'idle'");
    EXPECT_EQ(withOptionNames("`inPlace` or `unknown.field`", testFlag), "--in-place or unknown.field");
}

TEST(Lookup, LabelsReadBackAsTheirEntries) {
    const std::vector<std::string> names = {"hip", "", "arm", "arm", "7", "spine"};
    const std::vector<std::string> labels = entryLabels(names);
    EXPECT_EQ(labels, (std::vector<std::string>{"hip", "1", "2", "3", "7", "spine"}));
    for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(findEntry(labels[i], names), i) << labels[i];
    // an unnamed entry 1 beside an entry named "1": no text reads back as entry 1
    EXPECT_EQ(entryLabels({"a", "", "1"}), (std::vector<std::string>{"a", "", "1"}));
}

TEST(Suggest, TyposSwapsCaseAndPrefixes) {
    const std::vector<std::string> commands = {"convert", "inspect", "plot", "preview", "resample", "tracks"};
    EXPECT_EQ(closestName("resampel", commands), "resample");
    EXPECT_EQ(closestName("resampl", commands), "resample");
    EXPECT_EQ(closestName("RESAMPLE", commands), "resample");
    EXPECT_EQ(closestName("insp", commands), "inspect");
    EXPECT_EQ(closestName("tarcks", commands), "tracks");
    EXPECT_EQ(closestName("frobnicate", commands), "");
    EXPECT_EQ(closestName("-v", {"--help", "--version"}), "--version");
    EXPECT_EQ(closestName("--fsp", {"--speed", "--fps", "--trim"}), "--fps");
    // short words do not suggest whatever is two edits away
    EXPECT_EQ(closestName("0x", {"a", "b"}), "");
    EXPECT_EQ(didYouMean("wlak", {"idle", "walk"}), "; did you mean 'walk'?");
    EXPECT_EQ(didYouMean("run", {"idle", "walk"}), "");
}

TEST(Suggest, DistanceCountsASwapOnceAndIgnoresCase) {
    EXPECT_EQ(typoDistance("idel", "idle"), 1u);
    EXPECT_EQ(typoDistance("Wave", "wAVE"), 0u);
    EXPECT_EQ(typoDistance("", "abc"), 3u);
    EXPECT_EQ(typoDistance("kitten", "sitting"), 3u);
}

}  // namespace
