// Server text made safe for a terminal: no byte of it can start an escape sequence.
#include "tessera/client/terminal_text.h"

#include <gtest/gtest.h>

namespace tessera::client {
namespace {

TEST(TerminalText, PlainTextAndUtf8AreKept) {
    EXPECT_EQ(escape_for_terminal("/objects/0/radius: must be > 0"),
              "/objects/0/radius: must be > 0");
    EXPECT_EQ(escape_for_terminal("sph\xC3\xA8re \xE2\x82\xAC \xF0\x9F\x99\x82"),
              "sph\xC3\xA8re \xE2\x82\xAC \xF0\x9F\x99\x82");
}

TEST(TerminalText, AnsiEscapesAndControlsBecomeVisible) {
    EXPECT_EQ(escape_for_terminal("\x1b]0;pwned\x07\x1b[2Jred\x1b[31m"),
              "\\x1B]0;pwned\\x07\\x1B[2Jred\\x1B[31m");
    EXPECT_EQ(escape_for_terminal("a\nb\rc\td\x7f"), "a\\x0Ab\\x0Dc\\x09d\\x7F");
    EXPECT_EQ(escape_for_terminal(std::string("nul\0here", 8)), "nul\\x00here");
}

TEST(TerminalText, C1ControlsBidiOverridesAndBrokenUtf8AreEscaped) {
    EXPECT_EQ(escape_for_terminal("\xC2\x9B"
                                  "2J"),
              "\\x9B2J");  // CSI as UTF-8
    EXPECT_EQ(escape_for_terminal("\x9B"
                                  "2J"),
              "\\x9B2J");  // CSI as one byte
    EXPECT_EQ(escape_for_terminal("ab\xE2\x80\xAE"
                                  "cd"),
              "ab\\u202Ecd");                                           // right-to-left override
    EXPECT_EQ(escape_for_terminal("\xC0\xAF"), "\\xC0\\xAF");           // overlong '/'
    EXPECT_EQ(escape_for_terminal("\xED\xA0\x80"), "\\xED\\xA0\\x80");  // a surrogate
    EXPECT_EQ(escape_for_terminal("\xE2\x82"), "\\xE2\\x82");           // cut short
}

TEST(TerminalText, LongTextIsCut) {
    const std::string long_text(5000, 'x');
    EXPECT_EQ(escape_for_terminal(long_text, 10), std::string(10, 'x') + "...");
    EXPECT_EQ(escape_for_terminal(long_text).size(), 1003u);
}

}  // namespace
}  // namespace tessera::client
