// Lexer::numbers (the trilist fast path) reads what next() would: the same values, then the
// same next token at the same place, the same messages, on awkward text and on runs long
// enough to be parsed in parallel pieces.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "renderer/mi/lexer.h"

namespace fbtrace::mi {
namespace {

struct Read {
    std::vector<double> values;
    int last_line = 0;  // of the last number
    TokenKind next = TokenKind::kEnd;
    std::string next_text;
    int line = 0, col = 0;
    std::string messages;
};

// Numbers through next() only (fast = false), or Lexer::numbers first and next() for the rest,
// as Parser::trilist_numbers does; then the token after them.
Read read(const std::string& text, bool fast) {
    Diagnostics diags;
    Lexer lexer({}, diags);
    lexer.start(text, "t.mi", ".", "t.mi");
    Read r;
    if (fast) {
        std::uint32_t file = 0;
        lexer.numbers(r.values, file, r.last_line);
    }
    Token t = lexer.next();
    while (t.kind == TokenKind::kNumber) {
        r.values.push_back(t.number);
        r.last_line = t.end_line;
        t = lexer.next();
    }
    r.next = t.kind;
    r.next_text = t.text;
    r.line = t.line;
    r.col = t.col;
    r.messages = diags.format();
    return r;
}

void expect_same_reading(const std::string& text) {
    const Read slow = read(text, false), fast = read(text, true);
    EXPECT_EQ(slow.values, fast.values) << text.substr(0, 80);
    EXPECT_EQ(slow.last_line, fast.last_line) << text.substr(0, 80);
    EXPECT_EQ(slow.next, fast.next) << text.substr(0, 80);
    EXPECT_EQ(slow.next_text, fast.next_text) << text.substr(0, 80);
    EXPECT_EQ(slow.line, fast.line) << text.substr(0, 80);
    EXPECT_EQ(slow.col, fast.col) << text.substr(0, 80);
    EXPECT_EQ(slow.messages, fast.messages) << text.substr(0, 80);
}

TEST(LexerNumbers, AwkwardTextReadsAsTokensDo) {
    for (const char* text : {
             "1 2 3 ]",
             "  1.5\t-2.25e+3\r\n+4 .5 -.5 5. 1e5 1E-5 ]",
             "1 2 3]",
             "1-2 3 ]",
             "1 12abc 3 ]",
             "1 1e 2 ]",
             "1 1e999 2 ]",
             "1 2 # a comment\n3 4 ]",
             "1 2\n$include \"x.mi\"\n3 ]",
             "1 - 2 ]",
             "1 . 2 ]",
             "1 +.5 -.e5 ]",
             "1 2 3",
             "",
             "   \n\n  ",
             "] 1 2",
             "0001 -0 00.000 ]",
             "1\r2\r\n3\f4\v5 end trilist",
             "1 2 3e",
         })
        expect_same_reading(text);
}

// Several megabytes of vertex lines, with a word next() must read somewhere in the middle, at
// a piece boundary, or nowhere.
TEST(LexerNumbers, LongRunsInPiecesReadAsTokensDo) {
    std::string lines;
    for (int i = 0; i < 120000; ++i)
        lines += "    " + std::to_string(i * 0.001234567) + " -" + std::to_string(i) + " " +
                 std::to_string(1.0 / (i + 1)) + " 1e-3 2.5E+2\n";
    expect_same_reading(lines + "]\nend trilist\n");
    expect_same_reading(lines.substr(0, lines.size() / 2) + " 7x " + lines + "]");
    expect_same_reading(lines.substr(0, std::size_t(1) << 20) + "# cut\n" + lines + "]");
    expect_same_reading(lines + "12]");
}

}  // namespace
}  // namespace fbtrace::mi
