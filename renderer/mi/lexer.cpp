// Lexer of the .mi scene language: comments, strings, numbers, punctuation, $include.
#include "renderer/mi/lexer.h"

#include <cctype>
#include <charconv>
#include <cmath>

#include "renderer/text_file.h"

namespace fbtrace::mi {
namespace {

bool is_ident_start(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_digit(char c) {
    return c >= '0' && c <= '9';
}
bool is_ident_char(char c) {
    return is_ident_start(c) || is_digit(c);
}

std::string printable(char c) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) return std::string("'") + c + "'";
    static const char* kHex = "0123456789abcdef";
    return std::string("\\x") + kHex[u >> 4] + kHex[u & 15];
}

}  // namespace

Lexer::Lexer(LexerOptions options, Diagnostics& diags)
    : options_(std::move(options)), diags_(diags) {}

void Lexer::start(std::string text, std::string name, std::filesystem::path dir,
                  std::filesystem::path canonical) {
    files_.push_back({std::move(name), std::move(dir), std::move(canonical)});
    Source s;
    s.text = std::move(text);
    s.file = static_cast<std::uint32_t>(files_.size() - 1);
    push(std::move(s));
}

// Files saved by some Windows tools start with a UTF-8 byte order mark: not a token.
void Lexer::push(Source s) {
    if (s.text.compare(0, 3, "\xEF\xBB\xBF") == 0) s.pos = 3;
    stack_.push_back(std::move(s));
}

SourceLoc Lexer::loc(const Token& t) const {
    if (files_.empty()) return {};
    return {files_[t.file].name, t.line, t.col};
}

const std::filesystem::path& Lexer::dir_of(const Token& t) const {
    return files_[t.file].dir;
}

char Lexer::peek_char(const Source& s, std::size_t ahead) const {
    return s.pos + ahead < s.text.size() ? s.text[s.pos + ahead] : '\0';
}

void Lexer::advance(Source& s) {
    if (s.text[s.pos] == '\n') {
        ++s.line;
        s.col = 1;
    } else {
        ++s.col;
    }
    ++s.pos;
}

SourceLoc Lexer::here(const Source& s) const {
    return {files_[s.file].name, s.line, s.col};
}

void Lexer::skip_line(Source& s) {
    while (s.pos < s.text.size() && s.text[s.pos] != '\n')
        advance(s);
}

Token Lexer::next() {
    while (!stack_.empty()) {
        if (!skip_space_and_directives()) continue;  // an include was pushed or a file ended
        Token t;
        if (lex(stack_.back(), t)) return t;
    }
    Token t;
    t.line = t.end_line = end_line_;
    t.col = end_col_;
    return t;
}

// Skips blanks, comments and directives; false when the source stack changed instead.
bool Lexer::skip_space_and_directives() {
    Source& s = stack_.back();
    for (;;) {
        if (s.pos >= s.text.size()) {
            if (stack_.size() == 1) {
                end_line_ = s.line;
                end_col_ = s.col;
            }
            stack_.pop_back();
            return false;
        }
        const char c = s.text[s.pos];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
            advance(s);
        } else if (c == '#') {
            skip_line(s);
        } else if (c == '$' && s.col == 1) {
            const std::size_t depth = stack_.size();
            directive(s);
            if (stack_.size() != depth) return false;
        } else {
            return true;
        }
    }
}

void Lexer::directive(Source& s) {
    const SourceLoc at = here(s);
    advance(s);
    std::string name;
    while (is_ident_char(peek_char(s))) {
        name += peek_char(s);
        advance(s);
    }
    if (name == "include") {
        include(s, at);
    } else if (name == "ifdef" || name == "ifndef" || name == "else" || name == "endif") {
        diags_.warn_once("mi:conditional", at,
                         "$ifdef, $ifndef, $else and $endif are not supported: their lines "
                         "are ignored and the text of every branch is read");
        skip_line(s);
    } else if (name == "code") {
        // C code to compile at load time: skipped up to its "$end code" line.
        diags_.warn_once("mi:code", at, "$code blocks are not supported and are skipped");
        for (;;) {
            skip_line(s);
            if (s.pos >= s.text.size()) {
                diags_.error(at, "missing \"$end code\" for this $code block");
                return;
            }
            advance(s);
            if (s.text.compare(s.pos, 4, "$end") == 0) {
                skip_line(s);
                return;
            }
        }
    } else {
        diags_.warn_once("mi:directive:" + name, at,
                         "unknown directive \"$" + name + "\": line skipped");
        skip_line(s);
    }
}

void Lexer::include(Source& s, const SourceLoc& at) {
    while (peek_char(s) == ' ' || peek_char(s) == '\t')
        advance(s);
    const char open = peek_char(s);
    const char close = open == '"' ? '"' : (open == '<' ? '>' : '\0');
    if (close == '\0') {
        diags_.error(here(s), "expected a file name in quotes or <> after $include");
        skip_line(s);
        return;
    }
    advance(s);
    std::string name;
    while (s.pos < s.text.size() && peek_char(s) != close && peek_char(s) != '\n') {
        name += peek_char(s);
        advance(s);
    }
    if (peek_char(s) != close) {
        diags_.error(at, "unterminated file name after $include");
        return;
    }
    advance(s);
    skip_line(s);

    const std::filesystem::path rel(name);
    std::vector<std::filesystem::path> candidates;
    if (rel.is_absolute()) {
        candidates.push_back(rel);
    } else {
        candidates.push_back(files_[s.file].dir / rel);
        for (const std::filesystem::path& dir : options_.include_path)
            candidates.push_back(dir / rel);
    }
    std::error_code ec;
    const std::filesystem::path* found = nullptr;
    for (const std::filesystem::path& c : candidates) {
        if (std::filesystem::is_regular_file(c, ec)) {
            found = &c;
            break;
        }
    }
    if (!found) {
        std::string searched;
        for (const std::filesystem::path& c : candidates)
            searched += (searched.empty() ? "" : ", ") + c.parent_path().string();
        diags_.warning(at, "cannot find include file \"" + name + "\" (searched: " +
                               (searched.empty() ? "." : searched) + "); skipped");
        return;
    }
    const std::filesystem::path path = found->lexically_normal();
    std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
    if (ec) canonical = path;
    for (std::size_t i = 0; i < stack_.size(); ++i) {
        if (files_[stack_[i].file].canonical != canonical) continue;
        std::string chain;
        for (std::size_t j = i; j < stack_.size(); ++j)
            chain += files_[stack_[j].file].name + " -> ";
        diags_.error(at, "include cycle: " + chain + path.string());
        return;
    }
    if (static_cast<int>(stack_.size()) > options_.max_include_depth) {
        diags_.error(at, "includes nested deeper than " +
                             std::to_string(options_.max_include_depth) + " levels");
        return;
    }
    std::string reason;
    std::optional<std::string> text = render::read_text_file(path, reason);
    if (!text) {
        diags_.error(at, "cannot read include file \"" + path.string() + "\": " + reason);
        return;
    }
    files_.push_back({path.string(), path.parent_path(), canonical});
    Source inc;
    inc.text = std::move(*text);
    inc.file = static_cast<std::uint32_t>(files_.size() - 1);
    push(std::move(inc));
}

bool Lexer::lex(Source& s, Token& t) {
    t.file = s.file;
    t.line = s.line;
    t.col = s.col;
    const char c = peek_char(s);
    auto punct = [&](TokenKind kind) {
        t.kind = kind;
        t.text = c;
        advance(s);
    };
    switch (c) {
        case '(':
            punct(TokenKind::kLParen);
            break;
        case ')':
            punct(TokenKind::kRParen);
            break;
        case '[':
            punct(TokenKind::kLBracket);
            break;
        case ']':
            punct(TokenKind::kRBracket);
            break;
        case '{':
            punct(TokenKind::kLBrace);
            break;
        case '}':
            punct(TokenKind::kRBrace);
            break;
        case ',':
            punct(TokenKind::kComma);
            break;
        case '=':
            punct(TokenKind::kEquals);
            break;
        case '"':
            lex_string(s, t);
            break;
        case '`': {
            t.kind = TokenKind::kBinary;
            advance(s);
            while (s.pos < s.text.size() && peek_char(s) != '`')
                advance(s);
            if (s.pos >= s.text.size())
                diags_.error(loc(t), "unterminated binary block (no closing back quote)");
            else
                advance(s);
            break;
        }
        default: {
            const char d = peek_char(s, 1);
            const bool sign = c == '+' || c == '-';
            const bool number_start =
                is_digit(c) || (c == '.' && is_digit(d)) ||
                (sign && (is_digit(d) || (d == '.' && is_digit(peek_char(s, 2)))));
            if (number_start) {
                lex_number(s, t);
            } else if (is_ident_start(c)) {
                t.kind = TokenKind::kIdent;
                while (is_ident_char(peek_char(s))) {
                    t.text += peek_char(s);
                    advance(s);
                }
            } else {
                // One message for a run of stray characters (a binary file, say).
                diags_.error(loc(t), "unexpected character " + printable(c));
                while (s.pos < s.text.size() &&
                       !std::isspace(static_cast<unsigned char>(peek_char(s))))
                    advance(s);
                return false;
            }
        }
    }
    t.end_line = s.line;
    return true;
}

void Lexer::lex_string(Source& s, Token& t) {
    t.kind = TokenKind::kString;
    advance(s);
    for (;;) {
        if (s.pos >= s.text.size()) {
            diags_.error(loc(t), "unterminated string");
            return;
        }
        const char c = peek_char(s);
        if (c == '"') {
            advance(s);
            return;
        }
        if (c == '\\') {
            const char e = peek_char(s, 1);
            if (e == '"' || e == '\\' || e == 'n' || e == 't') {
                t.text += e == 'n' ? '\n' : (e == 't' ? '\t' : e);
                advance(s);
                advance(s);
                continue;
            }
        }
        // CRLF inside a string is one newline.
        if (!(c == '\r' && peek_char(s, 1) == '\n')) t.text += c;
        advance(s);
    }
}

void Lexer::lex_number(Source& s, Token& t) {
    t.kind = TokenKind::kNumber;
    auto take = [&] {
        t.text += peek_char(s);
        advance(s);
    };
    if (peek_char(s) == '+' || peek_char(s) == '-') take();
    while (is_digit(peek_char(s)))
        take();
    if (peek_char(s) == '.') {
        take();
        while (is_digit(peek_char(s)))
            take();
    }
    const char e = peek_char(s);
    if (e == 'e' || e == 'E') {
        const char d = peek_char(s, 1);
        if (is_digit(d) || ((d == '+' || d == '-') && is_digit(peek_char(s, 2)))) {
            take();
            take();
            while (is_digit(peek_char(s)))
                take();
        }
    }
    if (is_ident_char(peek_char(s)) || peek_char(s) == '.') {
        while (is_ident_char(peek_char(s)) || peek_char(s) == '.')
            take();
        diags_.error(loc(t), "malformed number \"" + t.text + "\"");
        return;
    }
    const char* first = t.text.data() + (t.text[0] == '+' ? 1 : 0);
    const char* last = t.text.data() + t.text.size();
    const auto [ptr, ec] = std::from_chars(first, last, t.number);
    if (ec != std::errc() || ptr != last || !std::isfinite(t.number))
        diags_.error(loc(t), "number \"" + t.text + "\" is out of range");
}

std::string describe(const Token& t) {
    switch (t.kind) {
        case TokenKind::kEnd:
            return "end of file";
        case TokenKind::kBinary:
            return "binary data";
        case TokenKind::kString: {
            std::string text = t.text.size() > 40 ? t.text.substr(0, 40) + "..." : t.text;
            return "string \"" + text + "\"";
        }
        default:
            return "\"" + t.text + "\"";
    }
}

}  // namespace fbtrace::mi
