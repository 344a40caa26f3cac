// Tracks as tables and back, in code: every rotation representation through CSV and JSON text, merge and
// replace, and the rows a table may not hold. No file, no CLI.
#include <gtest/gtest.h>

#include "retime/error.hpp"
#include "retime/impl/metric.hpp"
#include "retime/table.hpp"
#include "test_util.hpp"

using namespace retime;
using namespace retime::test;

namespace {

Track swing() {
    std::vector<Quat> q;
    for (int k = 0; k <= 40; ++k)
        q.push_back(fromAxisAngle(glm::normalize(glm::dvec3(1, 2, 3)), k * 0.15) *
                    fromAxisAngle({0, 1, 0}, 0.4 * std::sin(k * 0.3)));
    Track t = rotationTrack(frameTimes(41, 24), q);
    t.node = 2;
    return t;
}

double largestAngle(const Track& a, const Track& b) {
    double worst = 0.0;
    const ChannelMetric m = metricOf(a);
    for (std::size_t k = 0; k < a.keyCount(); ++k) {
        double x[4], y[4];
        for (int c = 0; c < 4; ++c) x[c] = a.value(k)[c], y[c] = b.value(k)[c];
        worst = std::max(worst, difference(m, 4, x, y));
    }
    return worst;
}

TEST(Table, EveryRepresentationGoesBackAsItCameOut) {
    const Track t = swing();
    for (const char* as : {"quat", "euler:XYZ", "euler:ZXY", "euler:YZX", "axis-angle", "matrix"})
        for (const bool json : {false, true}) {
            ExportOptions o;
            o.format = *parseRepresentation(as);
            Table table{o.format, {exportTrack(t, o)}};
            table.channels[0].animation = "0", table.channels[0].node = "2";
            const std::string text = json ? writeJson(table) : writeCsv(table);
            const Table back = readTable(text, json);
            ASSERT_EQ(back.channels.size(), 1u) << as;
            EXPECT_EQ(toString(back.format), toString(o.format));
            const Track in = importChannel(back.channels[0], back.format, t);
            ASSERT_EQ(in.keyCount(), t.keyCount()) << as;
            EXPECT_EQ(in.times, t.times) << as;
            EXPECT_LT(largestAngle(t, in), 1e-4) << as << (json ? " json" : " csv");  // text keeps enough digits
        }
}

TEST(Table, EulerRowsAreContinuous) {
    // a steady spin about Z past +-180 degrees: the exported Z angle keeps growing instead of wrapping
    std::vector<Quat> q;
    for (int k = 0; k <= 30; ++k) q.push_back(fromAxisAngle({0, 0, 1}, k * 0.25));
    ExportOptions o;
    o.format = *parseRepresentation("euler:XYZ");
    const TableChannel rows = exportTrack(rotationTrack(frameTimes(31, 30), q), o);
    for (std::size_t k = 1; k < rows.rows.size(); ++k)
        EXPECT_NEAR(rows.rows[k].values[2] - rows.rows[k - 1].values[2], 0.25 * 180 / M_PI, 1e-4) << k;  // float32 keys
}

TEST(Table, MergeKeepsTheKeysNoRowTouches) {
    const Track t = swing();
    ExportOptions o;
    TableChannel one = exportTrack(t, o);
    one.rows = {one.rows[10]};
    one.rows[0].values = {0, 0, 0, 1};
    ChannelImport stats;
    const Track merged = mergeChannel(one, o.format, t, ImportMode::Merge, &stats);
    EXPECT_EQ(merged.keyCount(), t.keyCount());
    EXPECT_EQ(stats.replaced, 1u);
    EXPECT_EQ(stats.kept, t.keyCount() - 1);
    EXPECT_EQ(std::abs(merged.value(10)[3]), 1.0f);
    const Track replaced = mergeChannel(one, o.format, t, ImportMode::Replace, &stats);
    EXPECT_EQ(replaced.keyCount(), 1u);
}

TEST(Table, RowsNoFileCanHoldAreRefusedNamingTheLine) {
    const std::string header = "time,animation,node,path,interpolation,qx,qy,qz,qw\n0,0,2,rotation,LINEAR,0,0,0,1\n";
    for (const char* bad : {"1e39,0,2,rotation,LINEAR,0,0,0,1\n",  // beyond float32
                            "1,0,2,rotation,LINEAR,0,0,0,0\n",     // no rotation
                            "0,0,2,rotation,LINEAR,0,0,0,1\n",     // not after the previous row
                            "1,0,2,rotation,LINEAR,0,0,1e200,1\n"}) {
        try {
            readTable(header + bad, false);
            ADD_FAILURE() << "accepted: " << bad;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
        }
    }
}

// Names a spreadsheet would run as formulas, names that break CSV lines, and names that look like the
// guard against both: each comes back from CSV text exactly as it went in, and no cell of the text
// starts a formula.
TEST(Table, NamesOfEveryKindGoBackAsTheyCameOutOfCsv) {
    const std::vector<std::string> names = {"=HYPERLINK(\"http://x\")",
                                            "+1",
                                            "-1",
                                            "@SUM(A1)",
                                            "\tTab",
                                            "\rcr",
                                            "line\nbreak",
                                            "cr\rinside",
                                            "comma,name",
                                            "quote\"name",
                                            "'=already",
                                            "''",
                                            "'",
                                            "'plain",
                                            "plain'",
                                            " spaced ",
                                            "",
                                            "\r\n"};
    for (const std::string& name : names) {
        Table table;
        TableChannel ch;
        ch.animation = name, ch.node = name, ch.path = TargetPath::Rotation;
        for (const double time : {0.0, 1.0}) {
            TableRow row;
            row.time = time, row.values = {0, 0, 0, 1};
            ch.rows.push_back(row);
        }
        table.channels.push_back(ch);
        const std::string text = writeCsv(table);
        const Table back = readTable(text, false);
        ASSERT_EQ(back.channels.size(), 1u) << text;
        EXPECT_EQ(back.channels[0].animation, name) << text;
        EXPECT_EQ(back.channels[0].node, name) << text;
        EXPECT_EQ(back.channels[0].rows.size(), 2u) << text;
        // Every cell that a spreadsheet reads (a record's fields, quotes taken off) starts harmlessly.
        for (std::size_t at = 0; (at = text.find_first_of(",\n", at)) != std::string::npos; ++at) {
            std::size_t cell = at + 1;
            if (cell < text.size() && text[cell] == '"') ++cell;
            if (cell < text.size()) EXPECT_EQ(std::string("=+@\t\r").find(text[cell]), std::string::npos) << text;
        }
    }
}

TEST(Table, LineNumbersCountTheLinesInsideQuotedNames) {
    const std::string text =
        "time,animation,node,path,interpolation,qx,qy,qz,qw\n0,\"a\nb\",2,rotation,LINEAR,0,0,0,1\n"
        "1,\"a\nb\",2,rotation,LINEAR,0,0,0,0\n";
    try {
        readTable(text, false);
        ADD_FAILURE() << "accepted a zero rotation";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
    }
}

}  // namespace
