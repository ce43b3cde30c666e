// Tests of the .mi lexer: numbers, strings, comments, CRLF, punctuation, directives, includes.
#include "renderer/mi/lexer.h"

#include <gtest/gtest.h>

#include <map>
#include <optional>

#include "tests/support/test_support.h"

namespace fbtrace::mi {
namespace {

struct Lexed {
    std::vector<Token> tokens;  // without the final kEnd
    Token end;
    std::vector<SourceLoc> locs;
};

Lexed lex_all(const std::string& text, Diagnostics& diags, LexerOptions options = {},
              const std::string& name = "t.mi", const std::filesystem::path& dir = {}) {
    Lexer lexer(std::move(options), diags);
    lexer.start(text, name, dir, {});
    Lexed out;
    for (;;) {
        Token t = lexer.next();
        if (t.kind == TokenKind::kEnd) {
            out.end = t;
            break;
        }
        out.locs.push_back(lexer.loc(t));
        out.tokens.push_back(std::move(t));
    }
    return out;
}

Lexed lex_file(const std::filesystem::path& path, Diagnostics& diags, LexerOptions options = {}) {
    Lexer lexer(std::move(options), diags);
    lexer.start(test::read_text(path), path.string(), path.parent_path(),
                std::filesystem::weakly_canonical(path));
    Lexed out;
    for (Token t = lexer.next(); t.kind != TokenKind::kEnd; t = lexer.next()) {
        out.locs.push_back(lexer.loc(t));
        out.tokens.push_back(std::move(t));
    }
    return out;
}

std::vector<std::string> texts(const Lexed& l) {
    std::vector<std::string> out;
    for (const Token& t : l.tokens)
        out.push_back(t.text);
    return out;
}

TEST(Lexer, EveryNumberForm) {
    Diagnostics diags;
    Lexed l = lex_all("1 -2 1. .5 1.38778e-17 +3 -.25 2E3 0.5e+2 -7e-1 10000.", diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    const std::vector<double> expected = {1,     -2,   1,  0.5,  1.38778e-17, 3,
                                          -0.25, 2000, 50, -0.7, 10000};
    ASSERT_EQ(l.tokens.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(l.tokens[i].kind, TokenKind::kNumber) << i;
        EXPECT_DOUBLE_EQ(l.tokens[i].number, expected[i]) << i;
    }
    EXPECT_EQ(l.tokens[2].text, "1.");
    EXPECT_EQ(l.tokens[5].text, "+3");
}

TEST(Lexer, NumberFollowedByPunctuation) {
    Diagnostics diags;
    Lexed l = lex_all("[1,2]( -3)", diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    EXPECT_EQ(texts(l), (std::vector<std::string>{"[", "1", ",", "2", "]", "(", "-3", ")"}));
}

TEST(Lexer, MalformedNumbersAreErrors) {
    Diagnostics diags;
    lex_all("x 1.2.3\n  12abc", diags);
    EXPECT_EQ(diags.error_count(), 2);
    EXPECT_EQ(diags.format(),
              "t.mi:1:3: error: malformed number \"1.2.3\"\n"
              "t.mi:2:3: error: malformed number \"12abc\"\n");
}

TEST(Lexer, SignWithoutDigitsIsUnexpected) {
    Diagnostics diags;
    Lexed l = lex_all("a - b", diags);
    EXPECT_EQ(diags.format(), "t.mi:1:3: error: unexpected character '-'\n");
    EXPECT_EQ(texts(l), (std::vector<std::string>{"a", "b"}));
}

TEST(Lexer, IdentifiersAndStrings) {
    Diagnostics diags;
    Lexed l = lex_all("options \"miDefaultOptions\" bsp2 _x9", diags);
    ASSERT_EQ(l.tokens.size(), 4u);
    EXPECT_EQ(l.tokens[0].kind, TokenKind::kIdent);
    EXPECT_EQ(l.tokens[1].kind, TokenKind::kString);
    EXPECT_EQ(l.tokens[1].text, "miDefaultOptions");
    EXPECT_EQ(l.tokens[2].text, "bsp2");
    EXPECT_EQ(l.tokens[3].text, "_x9");
}

TEST(Lexer, StringEscapes) {
    Diagnostics diags;
    Lexed l = lex_all(R"("a\"b\\c\nd\te\q")", diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    ASSERT_EQ(l.tokens.size(), 1u);
    EXPECT_EQ(l.tokens[0].text, "a\"b\\c\nd\te\\q");
}

TEST(Lexer, StringsSpanLines) {
    Diagnostics diags;
    Lexed l = lex_all("\"<a id=\\\"1\\\">\n  <b/>\n</a>\" next", diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    ASSERT_EQ(l.tokens.size(), 2u);
    EXPECT_EQ(l.tokens[0].text, "<a id=\"1\">\n  <b/>\n</a>");
    EXPECT_EQ(l.tokens[0].line, 1);
    EXPECT_EQ(l.tokens[0].end_line, 3);
    EXPECT_EQ(l.tokens[1].line, 3);
    EXPECT_EQ(l.tokens[1].col, 7);
}

TEST(Lexer, UnterminatedStringIsReportedAtItsQuote) {
    Diagnostics diags;
    lex_all("link \"base.so\"\nlink \"oops\n\nmore text", diags);
    EXPECT_EQ(diags.format(), "t.mi:2:6: error: unterminated string\n");
}

TEST(Lexer, CommentsIncludingAnnotations) {
    Diagnostics diags;
    Lexed l = lex_all("a # comment \"not a string\n#: nodeid 3\n\tb #: shortname \"x\"\n", diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    EXPECT_EQ(texts(l), (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(l.locs[1].line, 3);
    EXPECT_EQ(l.locs[1].col, 2);  // a tab is one column
}

TEST(Lexer, HashInsideStringIsText) {
    Diagnostics diags;
    Lexed l = lex_all("\"a # b\"", diags);
    ASSERT_EQ(l.tokens.size(), 1u);
    EXPECT_EQ(l.tokens[0].text, "a # b");
}

TEST(Lexer, CrlfLineEndings) {
    Diagnostics diags;
    Lexed l = lex_all("a\r\n  b # c\r\n\"x\r\ny\"\r\nz\r\n", diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    ASSERT_EQ(l.tokens.size(), 4u);
    EXPECT_EQ(l.tokens[1].line, 2);
    EXPECT_EQ(l.tokens[1].col, 3);
    EXPECT_EQ(l.tokens[2].text, "x\ny");
    EXPECT_EQ(l.tokens[3].line, 5);
    EXPECT_EQ(l.tokens[3].col, 1);
}

TEST(Lexer, ByteOrderMarkIsSkipped) {
    Diagnostics diags;
    Lexed l = lex_all("\xEF\xBB\xBFoptions", diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    ASSERT_EQ(l.tokens.size(), 1u);
    EXPECT_EQ(l.tokens[0].text, "options");
    EXPECT_EQ(l.tokens[0].col, 1);
}

TEST(Lexer, Punctuation) {
    Diagnostics diags;
    Lexed l = lex_all("( ) [ ] { } , =", diags);
    const std::vector<TokenKind> kinds = {
        TokenKind::kLParen, TokenKind::kRParen, TokenKind::kLBracket, TokenKind::kRBracket,
        TokenKind::kLBrace, TokenKind::kRBrace, TokenKind::kComma,    TokenKind::kEquals};
    ASSERT_EQ(l.tokens.size(), kinds.size());
    for (std::size_t i = 0; i < kinds.size(); ++i)
        EXPECT_EQ(l.tokens[i].kind, kinds[i]);
}

TEST(Lexer, BinaryBlocksAreOneToken) {
    Diagnostics diags;
    Lexed l = lex_all(std::string("a `\x01\x02\n\xff` b"), diags);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    ASSERT_EQ(l.tokens.size(), 3u);
    EXPECT_EQ(l.tokens[1].kind, TokenKind::kBinary);
    EXPECT_EQ(l.tokens[2].line, 2);
    lex_all("`abc", diags);
    EXPECT_TRUE(diags.contains("unterminated binary block"));
}

TEST(Lexer, StrayCharactersAreOneErrorPerRun) {
    Diagnostics diags;
    Lexed l = lex_all("a %%%% b ; c", diags);
    EXPECT_EQ(diags.format(),
              "t.mi:1:3: error: unexpected character '%'\n"
              "t.mi:1:10: error: unexpected character ';'\n");
    EXPECT_EQ(texts(l), (std::vector<std::string>{"a", "b", "c"}));
}

TEST(Lexer, EndTokenSitsAtTheEndOfTheText) {
    Diagnostics diags;
    Lexed l = lex_all("a\nbb", diags);
    EXPECT_EQ(l.end.line, 2);
    EXPECT_EQ(l.end.col, 3);
    EXPECT_EQ(describe(l.end), "end of file");
    EXPECT_EQ(describe(l.tokens[0]), "\"a\"");
}

TEST(Lexer, DescribeQuotesStrings) {
    Token t;
    t.kind = TokenKind::kString;
    t.text = "abc";
    EXPECT_EQ(describe(t), "string \"abc\"");
}

TEST(Lexer, ConditionalDirectivesWarnOnce) {
    Diagnostics diags;
    Lexed l = lex_all("$ifdef \"x\"\na\n$else\nb\n$endif\n", diags);
    EXPECT_FALSE(diags.has_errors());
    EXPECT_EQ(diags.warning_count(), 1);
    EXPECT_EQ(texts(l), (std::vector<std::string>{"a", "b"}));
    EXPECT_NE(diags.format().find("t.mi:1:1: warning: $ifdef"), std::string::npos);
}

TEST(Lexer, DirectiveOnlyInColumnOne) {
    Diagnostics diags;
    lex_all(" $include \"x.mi\"", diags);
    EXPECT_TRUE(diags.contains("unexpected character '$'"));
}

TEST(Lexer, IncludesRelativeToTheIncludingFileThenThePath) {
    test::TempDir dir;
    std::filesystem::create_directories(dir / "sub");
    std::filesystem::create_directories(dir / "lib");
    test::write_text(dir / "main.mi", "a\n$include \"sub/b.mi\"\n$include <d.mi>\nz\n");
    test::write_text(dir / "sub" / "b.mi", "b1\n$include \"c.mi\"\nb2\n");
    test::write_text(dir / "sub" / "c.mi", "c\n");
    test::write_text(dir / "lib" / "d.mi", "d\n");
    Diagnostics diags;
    LexerOptions options;
    options.include_path = {dir / "lib"};
    Lexed l = lex_file(dir / "main.mi", diags, options);
    ASSERT_FALSE(diags.has_errors()) << diags.format();
    EXPECT_EQ(diags.warning_count(), 0);
    EXPECT_EQ(texts(l), (std::vector<std::string>{"a", "b1", "c", "b2", "d", "z"}));
    EXPECT_EQ(l.locs[2].file, (dir / "sub" / "c.mi").string());
    EXPECT_EQ(l.locs[2].line, 1);
    EXPECT_EQ(l.locs[5].file, (dir / "main.mi").string());
    EXPECT_EQ(l.locs[5].line, 4);
}

TEST(Lexer, MissingIncludeIsAWarning) {
    Diagnostics diags;
    Lexed l = lex_all("a\n$include \"AdskShaderSDK.mi\"\n$include <architectural.mi>\nb\n", diags);
    EXPECT_FALSE(diags.has_errors());
    EXPECT_EQ(diags.warning_count(), 2);
    EXPECT_NE(
        diags.format().find("t.mi:2:1: warning: cannot find include file \"AdskShaderSDK.mi\""),
        std::string::npos);
    EXPECT_EQ(texts(l), (std::vector<std::string>{"a", "b"}));
}

TEST(Lexer, IncludeCycleIsAnError) {
    test::TempDir dir;
    test::write_text(dir / "a.mi", "x\n$include \"b.mi\"\n");
    test::write_text(dir / "b.mi", "y\n$include \"a.mi\"\n");
    Diagnostics diags;
    lex_file(dir / "a.mi", diags);
    const std::string a = (dir / "a.mi").string(), b = (dir / "b.mi").string();
    EXPECT_EQ(diags.format(),
              b + ":2:1: error: include cycle: " + a + " -> " + b + " -> " + a + "\n");
}

TEST(Lexer, IncludeDepthIsBounded) {
    test::TempDir dir;
    auto name = [](int i) {
        std::string n = "f";
        n += std::to_string(i);
        n += ".mi";
        return n;
    };
    for (int i = 0; i < 5; ++i)
        test::write_text(dir / name(i), "$include \"" + name(i + 1) + "\"\n");
    test::write_text(dir / "f5.mi", "leaf\n");
    Diagnostics diags;
    LexerOptions options;
    options.max_include_depth = 3;
    Lexed l = lex_file(dir / "f0.mi", diags, options);
    EXPECT_EQ(diags.error_count(), 1);
    EXPECT_TRUE(diags.contains("includes nested deeper than 3 levels")) << diags.format();
    EXPECT_TRUE(l.tokens.empty());
    Diagnostics ok;
    lex_file(dir / "f0.mi", ok);
    EXPECT_FALSE(ok.has_errors()) << ok.format();
}

// The fuzz target's in-memory files (tests/fuzz/mi_fuzz.cpp): includes resolve as on disk,
// cycles are found by path, and a name only on disk is not read.
class MemoryFiles : public IncludeFiles {
  public:
    std::map<std::string, std::string> files;
    bool exists(const std::filesystem::path& path) const override {
        return files.count(path.string()) > 0;
    }
    std::optional<std::string> read(const std::filesystem::path& path,
                                    std::string& reason) const override {
        const auto it = files.find(path.string());
        if (it != files.end()) return it->second;
        reason = "gone";
        return std::nullopt;
    }
};

TEST(Lexer, IncludesComeFromTheFileProviderWhenGiven) {
    test::TempDir dir;
    test::write_text(dir / "disk.mi", "disk\n");
    MemoryFiles memory;
    memory.files["/m/sub/b.mi"] = "b1\n$include \"../c.mi\"\nb2\n";
    memory.files["/m/c.mi"] = "c\n";
    memory.files["/m/lib/d.mi"] = "d\n$include \"/m/sub/b.mi\"\n";
    LexerOptions options;
    options.include_path = {"/m/lib"};
    options.files = &memory;
    Diagnostics diags;
    const std::string text = "a\n$include \"sub/b.mi\"\n$include <d.mi>\n$include \"" +
                             (dir / "disk.mi").string() + "\"\nz\n";
    Lexed l = lex_all(text, diags, options, "/m/main.mi", "/m");
    EXPECT_FALSE(diags.has_errors()) << diags.format();
    EXPECT_EQ(texts(l),
              (std::vector<std::string>{"a", "b1", "c", "b2", "d", "b1", "c", "b2", "z"}));
    EXPECT_EQ(l.locs[2].file, "/m/c.mi");
    EXPECT_TRUE(diags.contains("cannot find include file \"" + (dir / "disk.mi").string()))
        << diags.format();

    memory.files["/m/c.mi"] = "$include \"sub/b.mi\"\n";
    Diagnostics cycle;
    lex_all("$include \"c.mi\"\n", cycle, options, "/m/main.mi", "/m");
    EXPECT_TRUE(cycle.contains("include cycle: /m/c.mi -> /m/sub/b.mi -> /m/c.mi"))
        << cycle.format();
}

}  // namespace
}  // namespace fbtrace::mi
