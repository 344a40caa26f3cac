// The report page and the preview through the built tool: the page's cap on panels (--max-panels, stated
// on the page, the rest listed), and one skin size for the report, the page and the player (a rig in
// centimetres under a x0.01 skin, whose stored POSITION box is 100 times its skinned rest pose).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>

#include "../../../samples/builder.hpp"

#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "support.hpp"

using namespace support;
using retime::Json;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

// `channels` nodes turning about X, each a rotation channel of one shared sampler of `keys` keys.
fs::path writeSharedSampler(const fs::path& dir, int channels, int keys) {
    samples::Builder b;
    Json scene = Json::array(), chans = Json::array();
    for (int n = 0; n < channels; ++n) {
        b.push("nodes", {{"name", "bone" + std::to_string(n)}});
        scene.push_back(n);
        chans.push_back({{"sampler", 0}, {"target", {{"node", n}, {"path", "rotation"}}}});
    }
    b.json["scenes"] = {{{"nodes", scene}}};
    std::vector<float> times, quats;
    for (int k = 0; k < keys; ++k) {
        times.push_back(float(k) / 30.0f);
        const double a = 0.6 * std::sin(k * 0.37);
        quats.insert(quats.end(), {float(std::sin(a / 2)), 0.0f, 0.0f, float(std::cos(a / 2))});
    }
    const int in = b.floats(times, "SCALAR", true), out = b.floats(quats, "VEC4");
    b.push("animations", {{"name", "crowd"}, {"samplers", {{{"input", in}, {"output", out}}}}, {"channels", chans}});
    const fs::path gltf = dir / "crowd.gltf";
    retime::writeDocument(b.finish("crowd.bin"), gltf, {true});
    return gltf;
}

TEST(ReportPage, HoldsAtMostMaxPanelsPanelsAndListsTheRest) {
    const fs::path dir = freshDir("page-cap");
    const fs::path crowd = writeSharedSampler(dir, 260, 40);
    const fs::path page = dir / "page.html";
    ToolRun r = runTool({"resample", crowd.string(), "--fps", "7", "-o", (dir / "out.glb").string(), "--report-html",
                         page.string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::string html = slurp(page);
    EXPECT_EQ(count(html, "<details class=\"channel\""), 200u) << "the default cap";
    EXPECT_EQ(count(html, "<svg xmlns"), 200u);
    EXPECT_NE(html.find("data-plots=\"200\" data-max-panels=\"200\" data-channels=\"260\""), std::string::npos);
    EXPECT_NE(html.find("This page draws at most 200 panels (--max-panels 200): 200 of the 260 channels have one"),
              std::string::npos);
    // the 60 others, each a row of the table, with its figure
    const std::size_t table = html.find("<table class=\"sortable unpanelled\">");
    ASSERT_NE(table, std::string::npos);
    const std::string rows = html.substr(table, html.find("</table>", table) - table);
    EXPECT_EQ(count(rows, "<tr id=\"f0-a0-c"), 60u);
    EXPECT_EQ(count(rows, " deg</td>"), 60u);
    // every link of the worst table leads to a panel or a row
    const std::regex link("class=\"channel-link\" href=\"#([^\"]+)\"");
    std::size_t links = 0;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator(); ++it, ++links)
        EXPECT_NE(html.find("id=\"" + (*it)[1].str() + "\""), std::string::npos) << (*it)[1].str();
    EXPECT_EQ(links, 10u);

    // A smaller cap, stated as given; the worst channels keep their panels.
    r = runTool({"resample", crowd.string(), "--fps", "7", "-o", (dir / "out.glb").string(), "--report-html",
                 page.string(), "--max-panels", "12", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    html = slurp(page);
    EXPECT_EQ(count(html, "<details class=\"channel\""), 12u);
    EXPECT_NE(html.find("This page draws at most 12 panels (--max-panels 12): 12 of the 260 channels"),
              std::string::npos);
    for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator(); ++it)
        EXPECT_NE(html.find("<details class=\"channel\" id=\"" + (*it)[1].str() + "\""), std::string::npos)
            << "a worst channel without its panel: " << (*it)[1].str();

    // Under the cap: every channel drawn, the cap still stated.
    r = runTool({"resample", crowd.string(), "--fps", "7", "-o", (dir / "out.glb").string(), "--report-html",
                 page.string(), "--max-panels", "1000", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    html = slurp(page);
    EXPECT_EQ(count(html, "<details class=\"channel\""), 260u);
    EXPECT_NE(html.find("This page draws at most 1000 panels (--max-panels 1000): every one of the 260 channels"),
              std::string::npos);
    EXPECT_EQ(html.find("class=\"sortable unpanelled\""), std::string::npos);

    for (const std::vector<std::string>& bad :
         {std::vector<std::string>{"--max-panels", "0", "--report-html", (dir / "never.html").string()},
          std::vector<std::string>{"--max-panels", "5"}}) {
        std::vector<std::string> args = {"resample", crowd.string(), "--fps", "7", "-o", (dir / "never.glb").string()};
        args.insert(args.end(), bad.begin(), bad.end());
        r = runTool(args);
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_NE(r.err.find("--max-panels"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(dir / "never.glb"));
        EXPECT_FALSE(fs::exists(dir / "never.html"));
    }
}

// The page's size follows its cap, not the channels: a thousand channels sharing a sampler of 600 keys.
TEST(ReportPage, ItsSizeIsBoundedByTheCap) {
    const fs::path dir = freshDir("page-cap-size");
    const fs::path crowd = writeSharedSampler(dir, 1000, 600);
    std::size_t sizes[2] = {};
    const char* caps[2] = {"20", "200"};
    for (int k = 0; k < 2; ++k) {
        const fs::path page = dir / (std::string("p") + caps[k] + ".html");
        ToolRun r = runTool({"resample", crowd.string(), "--fps", "7", "-o", (dir / "out.glb").string(),
                             "--report-html", page.string(), "--max-panels", caps[k], "-q"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        sizes[k] = fs::file_size(page);
        EXPECT_EQ(count(slurp(page), "<details class=\"channel\""), std::size_t(std::stoi(caps[k])));
    }
    // 180 more panels, each bounded; the listed rows are a small part of it
    const double perPanel = double(sizes[1] - sizes[0]) / 180.0;
    EXPECT_GT(perPanel, 2000.0);
    EXPECT_LT(perPanel, 64.0 * 1024);
    EXPECT_LT(sizes[1], 201 * 64 * 1024u);
}

// --- one panel renderer --------------------------------------------------------------------------------

// The numbers of the <text> elements of the first <g class="value-ticks"> after `from`.
std::vector<double> valueTicks(const std::string& svg, std::size_t from = 0) {
    const std::size_t at = svg.find("<g class=\"value-ticks\"", from);
    if (at == std::string::npos) return {};
    const std::string group = svg.substr(at, svg.find("</g>", at) - at);
    std::vector<double> v;
    const std::regex text(">([-0-9.e+]+)</text>");
    for (auto it = std::sregex_iterator(group.begin(), group.end(), text); it != std::sregex_iterator(); ++it)
        v.push_back(std::stod((*it)[1].str()));
    return v;
}

bool niceSteps(const std::vector<double>& ticks) {
    if (ticks.size() < 3) return false;
    const double step = ticks[1] - ticks[0];
    for (std::size_t i = 1; i < ticks.size(); ++i)
        if (std::abs(ticks[i] - ticks[i - 1] - step) > step * 1e-6) return false;
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    return std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 || std::abs(mantissa - 5) < 1e-6;
}

// `plot --compare` and the report page of the same run draw the same panels: a legend, nice ticks, and
// the strip's label the report's figure.
TEST(ReportPage, PlotAndPageDrawOnePanel) {
    const fs::path dir = freshDir("one-panel");
    const fs::path arm = samplesDir() / "arm.gltf", out = dir / "arm_7.glb";
    ToolRun r = runTool({"resample", arm.string(), "--fps", "7", "-o", out.string(), "--report",
                         (dir / "r.json").string(), "--report-html", (dir / "page.html").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runTool({"plot", arm.string(), "--compare", out.string(), "--node", "elbow", "-o", (dir / "p.svg").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string svg = slurp(dir / "p.svg"), page = slurp(dir / "page.html");
    for (const std::string* text : {&svg, &page}) {
        const char* what = text == &svg ? "plot" : "page";
        EXPECT_NE(text->find("source (solid)"), std::string::npos) << what;
        EXPECT_NE(text->find("output (dashed)"), std::string::npos) << what;
        EXPECT_NE(text->find("output keys"), std::string::npos) << what;
        EXPECT_TRUE(niceSteps(valueTicks(*text))) << what;
        EXPECT_NE(text->find("class=\"strip-ticks\""), std::string::npos) << what;
    }
    // the elbow's rotation, as the report measured it, labels both strips
    const Json report = Json::parse(slurp(dir / "r.json"));
    double elbow = -1;
    for (const Json& c : report["files"][0]["animations"][0]["channels"])
        if (c.value("nodeName", "") == "elbow" && c["path"] == "rotation") elbow = c["maxDeviation"]["value"];
    ASSERT_GE(elbow, 0.0);
    char label[64];
    std::snprintf(label, sizeof label, "max %.4g deg at", elbow);
    EXPECT_NE(svg.find(label), std::string::npos) << label;
    EXPECT_NE(page.find(label), std::string::npos) << label;
}

// --- one skin size -------------------------------------------------------------------------------------

// samples/arm.gltf with its mesh in centimetres (POSITION x 100) under a x0.01 skin (each inverse bind
// matrix scaling by 0.01 first): the same skinned rest pose, a stored box 100 times larger.
fs::path writeCentimetreArm(const fs::path& dir) {
    retime::Document doc = retime::readDocument(samplesDir() / "arm.gltf");
    std::vector<std::uint8_t> bytes(doc.buffers[0].begin(), doc.buffers[0].end());
    auto floatsOf = [&](int accessor) {
        const Json& a = doc.json["accessors"][std::size_t(accessor)];
        const Json& v = doc.json["bufferViews"][a["bufferView"].get<std::size_t>()];
        EXPECT_FALSE(v.contains("byteStride"));
        return reinterpret_cast<float*>(bytes.data() + v.value("byteOffset", std::size_t(0)) +
                                        a.value("byteOffset", std::size_t(0)));
    };
    const int position = doc.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>();
    Json& accessor = doc.json["accessors"][std::size_t(position)];
    float* p = floatsOf(position);
    for (std::size_t i = 0; i < 3 * accessor["count"].get<std::size_t>(); ++i) p[i] *= 100.0f;
    for (const char* bound : {"min", "max"})
        for (Json& v : accessor[bound]) v = double(float(v.get<double>() * 100.0));
    const int ibm = doc.json["skins"][0]["inverseBindMatrices"].get<int>();
    float* m = floatsOf(ibm);
    for (std::size_t j = 0; j < doc.json["accessors"][std::size_t(ibm)]["count"].get<std::size_t>(); ++j)
        for (int e = 0; e < 12; ++e) m[16 * j + std::size_t(e)] *= 0.01f;  // columns 0-2 (column-major)
    doc.buffers[0] = retime::Bytes(std::move(bytes));
    doc.json["buffers"][0]["uri"] = "arm_cm.bin";
    const fs::path out = dir / "arm_cm.gltf";
    retime::writeDocument(doc, out, {true});
    fs::copy_file(samplesDir() / "arm_albedo.png", dir / "arm_albedo.png");  // its texture, beside it
    return out;
}

// The JSON a page embeds for its player.
Json playerData(const std::string& html) {
    const std::string open = "<script type=\"application/json\" class=\"retime-preview-data\">";
    const std::size_t at = html.find(open);
    if (at == std::string::npos) return Json();
    const std::size_t from = at + open.size();
    return Json::parse(html.substr(from, html.find("</script>", from) - from));
}

TEST(PreviewSkinSize, IsTheReportsForARigInCentimetres) {
    const fs::path dir = freshDir("skin-size-cm");
    const fs::path arm = writeCentimetreArm(dir);
    ToolRun r = runTool({"resample", arm.string(), "--fps", "7", "-o", (dir / "out.glb").string(), "--report",
                         (dir / "r.json").string(), "--report-html", (dir / "page.html").string(), "--preview", "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json report = Json::parse(slurp(dir / "r.json"));
    const Json& skin = report["files"][0]["animations"][0]["skins"][0];
    const double diagonal = skin["maxDisplacement"]["diagonal"].get<double>();
    // the arm in metres: 0.4 x 4 x 0.4 at rest, not the stored 40 x 400 x 40
    EXPECT_NEAR(diagonal, std::sqrt(0.4 * 0.4 + 16 + 0.4 * 0.4), 1e-4);

    r = runTool({"preview", arm.string(), "--compare", (dir / "out.glb").string(), "-o", (dir / "view.html").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (const char* page : {"view.html", "page.html"}) {
        const Json data = playerData(slurp(dir / page));
        ASSERT_TRUE(data.contains("skinSizes")) << page;
        ASSERT_EQ(data["skinSizes"].size(), 1u) << page;
        EXPECT_EQ(data["skinSizes"][0]["node"], skin["node"]) << page;
        EXPECT_EQ(data["skinSizes"][0]["skin"], 0) << page;
        EXPECT_NEAR(data["skinSizes"][0]["diagonal"].get<double>(), diagonal, 1e-12 * diagonal) << page;
    }
    // the page's own table: the same figure of the same size
    const std::string html = slurp(dir / "page.html");
    char expected[128];
    std::snprintf(expected, sizeof expected, " %% of %.4g</td>", diagonal);
    EXPECT_NE(html.find(expected), std::string::npos) << expected;
}

// A pivot child carrying a box 10 units out from a turning node, as assimp writes FBX and Collada files:
// the report's `meshes` entry and the page's meshes table show one figure, the node's name escaped.
TEST(ReportPage, ShowsTheMeshesFiguresTheReportHas) {
    const fs::path dir = freshDir("page-meshes");
    samples::Builder b;
    std::vector<float> box;
    for (int c = 0; c < 8; ++c)
        box.insert(box.end(), {c & 1 ? 0.5f : -0.5f, c & 2 ? 0.5f : -0.5f, c & 4 ? 0.5f : -0.5f});
    b.push("meshes", {{"primitives", {{{"attributes", {{"POSITION", b.floats(box, "VEC3", true)}}}}}}});
    b.push("nodes", {{"name", "Box"}, {"children", {1}}});
    b.push("nodes", {{"name", "Box-Pivot <&\"'>"}, {"mesh", 0}, {"translation", {10, 0, 0}}});
    b.json["scenes"] = {{{"nodes", {0}}}};
    std::vector<float> times, quats;
    for (int k = 0; k < 31; ++k) {
        times.push_back(float(k) / 30.0f);
        const double a = 0.8 * std::sin(k * 0.9);
        quats.insert(quats.end(), {0.0f, float(std::sin(a / 2)), 0.0f, float(std::cos(a / 2))});
    }
    const int in = b.floats(times, "SCALAR", true), out = b.floats(quats, "VEC4");
    b.push("animations", {{"samplers", {{{"input", in}, {"output", out}}}},
                          {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}});
    const fs::path gltf = dir / "pivot.gltf";
    retime::writeDocument(b.finish("pivot.bin"), gltf, {true});
    ToolRun r = runTool({"resample", gltf.string(), "--fps", "7", "-o", (dir / "out.glb").string(), "--report",
                         (dir / "r.json").string(), "--report-html", (dir / "page.html").string(), "-q"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json report = Json::parse(slurp(dir / "r.json"));
    const Json& mesh = report["files"][0]["animations"][0]["meshes"][0];
    const Json& d = mesh["maxDisplacement"];
    ASSERT_GT(d["value"].get<double>(), 0.01);
    const std::string html = slurp(dir / "page.html");
    const std::size_t table = html.find("<table class=\"meshes\">");
    ASSERT_NE(table, std::string::npos);
    const std::string rows = html.substr(table, html.find("</table>", table) - table);
    EXPECT_NE(rows.find("<td>1 'Box-Pivot &lt;&amp;&quot;&#39;&gt;'</td>"), std::string::npos) << rows;
    char expected[160];
    std::snprintf(expected, sizeof expected, "<td class=\"n\">%.4g units</td><td class=\"n\">%.4g %% of %.4g</td>",
                  d["value"].get<double>(), 100 * d["relative"].get<double>(), d["diagonal"].get<double>());
    EXPECT_NE(rows.find(expected), std::string::npos) << expected << "\n" << rows;
    EXPECT_NE(rows.find("<td>node 0</td>"), std::string::npos) << "moved by the turning node";
    // the files table's vertex column: the mesh's figure, where the file has no skin
    std::snprintf(expected, sizeof expected, "data-v=\"%.9g\">%.4g</td>", d["value"].get<double>(),
                  d["value"].get<double>());
    EXPECT_NE(html.find(expected), std::string::npos) << expected;
}

}  // namespace
