// The escapes of text from files: for a terminal or a log (escapeForTerminal, public) and for HTML and
// SVG (escapeHtml, internal to the report stage).
#include <gtest/gtest.h>

#include "report/html_escape.hpp"
#include "retime/format.hpp"

using namespace retime;

namespace {

TEST(TerminalEscape, ControlsBecomeEscapesAndTextStaysAsItIs) {
    EXPECT_EQ(escapeForTerminal("idle walk_01 caf\xC3\xA9 \xE6\xAD\xA9\xE3\x81\x8D \xF0\x9F\x8F\x83"),
              "idle walk_01 caf\xC3\xA9 \xE6\xAD\xA9\xE3\x81\x8D \xF0\x9F\x8F\x83");
    EXPECT_EQ(escapeForTerminal("a\x1b[2Kb\rc\nd\te\x07\x7f"), "a\\x1b[2Kb\\x0dc\\x0ad\\x09e\\x07\\x7f");
    EXPECT_EQ(escapeForTerminal(std::string("nul\0end", 7)), "nul\\x00end");
    EXPECT_EQ(escapeForTerminal("csi\xC2\x9B"
                                "31m nel\xC2\x85"),
              "csi\\u{009b}31m nel\\u{0085}");
    EXPECT_EQ(escapeForTerminal("rlo\xE2\x80\xAE lri\xE2\x81\xA6 pdi\xE2\x81\xA9 ls\xE2\x80\xA8 ps\xE2\x80\xA9"),
              "rlo\\u{202e} lri\\u{2066} pdi\\u{2069} ls\\u{2028} ps\\u{2029}");
    // the marks next to the overrides are shown: they reorder nothing after them
    EXPECT_EQ(escapeForTerminal("lrm\xE2\x80\x8E"), "lrm\xE2\x80\x8E");
}

TEST(TerminalEscape, BytesThatAreNotUtf8AreEscapedOneByOne) {
    EXPECT_EQ(escapeForTerminal("caf\xE9"), "caf\\xe9");
    EXPECT_EQ(escapeForTerminal("\xC0\xAF"), "\\xc0\\xaf");           // overlong '/'
    EXPECT_EQ(escapeForTerminal("\xED\xA0\x80"), "\\xed\\xa0\\x80");  // a surrogate
    EXPECT_EQ(escapeForTerminal("cut\xE2\x80"), "cut\\xe2\\x80");
    EXPECT_EQ(escapeForTerminal("\xF4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // past U+10FFFF
}

TEST(TerminalEscape, ABackslashIsDoubledSoThatEscapesCanBeToldFromText) {
    EXPECT_EQ(escapeForTerminal("a\\x1b"), "a\\\\x1b");
    EXPECT_NE(escapeForTerminal("\x1b"), escapeForTerminal("\\x1b"));
}

TEST(HtmlEscape, CharactersXmlForbidsBecomeTheReplacementCharacter) {
    const std::string fffd = "\xEF\xBF\xBD";
    EXPECT_EQ(escapeHtml(std::string("a\0b\x01\x0c", 5)), "a" + fffd + "b" + fffd + fffd);
    EXPECT_EQ(escapeHtml("tab\tlf\ncr\r"), "tab\tlf\ncr\r");
    EXPECT_EQ(escapeHtml("\xEF\xBF\xBE\xEF\xBF\xBF"), fffd + fffd);  // U+FFFE, U+FFFF
    EXPECT_EQ(escapeHtml("\xED\xB0\x80"), fffd + fffd + fffd);       // a lone surrogate, byte by byte
    EXPECT_EQ(escapeHtml("caf\xE9"), "caf" + fffd);
    EXPECT_EQ(escapeHtml("<a href=\"x\">&'\xC3\xA9\xF0\x9F\x8F\x83"),
              "&lt;a href=&quot;x&quot;&gt;&amp;&#39;\xC3\xA9\xF0\x9F\x8F\x83");
    // C1 controls and DEL are XML Chars: kept
    EXPECT_EQ(escapeHtml("\x7f\xC2\x85"), "\x7f\xC2\x85");
}

}  // namespace
