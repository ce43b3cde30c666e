// Lexer of the .mi scene language: comments, strings, numbers, punctuation, $include.
#include "renderer/mi/lexer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>

#include "renderer/confine.h"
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

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

// Characters of a run of numbers and blanks (anything else ends Lexer::numbers' fast path), as
// a table: the run is found by one pass over megabytes.
struct NumberTextTable {
    bool member[256] = {};
    NumberTextTable() {
        for (const char c : std::string_view("0123456789.+-eE \t\r\n\f\v"))
            member[static_cast<unsigned char>(c)] = true;
    }
};

bool is_number_text(char c) {
    static const NumberTextTable table;
    return table.member[static_cast<unsigned char>(c)];
}

// `word`'s value when lex() would read the whole of it as one good number token: the same
// start rule and grammar as lex_number, the same from_chars call, finite.
bool plain_number(std::string_view word, double& value) {
    const auto at = [&](std::size_t i) { return i < word.size() ? word[i] : '\0'; };
    const bool sign = at(0) == '+' || at(0) == '-';
    if (!(is_digit(at(0)) || (at(0) == '.' && is_digit(at(1))) ||
          (sign && (is_digit(at(1)) || (at(1) == '.' && is_digit(at(2)))))))
        return false;
    std::size_t i = sign ? 1 : 0;
    while (is_digit(at(i)))
        ++i;
    if (at(i) == '.') {
        ++i;
        while (is_digit(at(i)))
            ++i;
    }
    if ((at(i) == 'e' || at(i) == 'E') &&
        (is_digit(at(i + 1)) || ((at(i + 1) == '+' || at(i + 1) == '-') && is_digit(at(i + 2))))) {
        i += 2;
        while (is_digit(at(i)))
            ++i;
    }
    if (i != word.size()) return false;
    const char* first = word.data() + (word[0] == '+' ? 1 : 0);
    const char* last = word.data() + word.size();
    const auto [ptr, ec] = std::from_chars(first, last, value);
    return ec == std::errc() && ptr == last && std::isfinite(value);
}

// How many words `text` (numbers and blanks only) holds.
std::size_t count_words(std::string_view text) {
    std::size_t words = 0;
    bool in_word = false;
    for (char c : text) {
        const bool blank = is_space(c);
        words += !blank && !in_word;
        in_word = !blank;
    }
    return words;
}

// A piece of a run of numbers parsed on its own, into out[first, first + words).
struct NumberPiece {
    std::string_view text;
    std::size_t first = 0, words = 0;
    std::size_t parsed = 0;    // words that are plain numbers before the first that is not
    std::size_t bad = 0;       // offset of that word (text.size() if none)
    std::size_t last_end = 0;  // end of the last plain number
};

// The piece's plain numbers in order into `out`, up to the first word that is not one.
void parse_piece(NumberPiece& piece, double* out) {
    const std::string_view text = piece.text;
    piece.bad = text.size();
    std::size_t p = 0;
    for (;;) {
        while (p < text.size() && is_space(text[p]))
            ++p;
        if (p >= text.size()) return;
        std::size_t q = p;
        while (q < text.size() && !is_space(text[q]))
            ++q;
        if (!plain_number(text.substr(p, q - p), out[piece.parsed])) {
            piece.bad = p;
            return;
        }
        ++piece.parsed;
        piece.last_end = q;
        p = q;
    }
}

// `run` cut after a blank at or past every kPieceBytes; the pieces' words counted, then parsed
// straight into `out` after what it holds (in parallel, both), up to the first word that is
// not a plain number.
std::vector<NumberPiece> parse_pieces(std::string_view run, std::vector<double>& out) {
    constexpr std::size_t kPieceBytes = std::size_t(1) << 20;
    std::vector<NumberPiece> pieces;
    for (std::size_t start = 0; start < run.size();) {
        std::size_t end = std::min(run.size(), start + kPieceBytes);
        while (end < run.size() && !is_space(run[end - 1]))
            ++end;
        pieces.emplace_back().text = run.substr(start, end - start);
        start = end;
    }
    tbb::parallel_for(std::size_t(0), pieces.size(),
                      [&](std::size_t i) { pieces[i].words = count_words(pieces[i].text); });
    std::size_t total = out.size();
    for (NumberPiece& piece : pieces) {
        piece.first = total;
        total += piece.words;
    }
    out.resize(total);
    tbb::parallel_for(std::size_t(0), pieces.size(),
                      [&](std::size_t i) { parse_piece(pieces[i], out.data() + pieces[i].first); });
    return pieces;
}

// Moves `s` (its line and column as advance() counts them) over `count` characters.
void advance_over(const char* text, std::size_t count, int& line, int& col) {
    const char* last_newline = nullptr;
    for (const char* p = text; (p = static_cast<const char*>(std::memchr(
                                    p, '\n', count - static_cast<std::size_t>(p - text))));
         ++p) {
        ++line;
        last_newline = p;
    }
    col = last_newline ? static_cast<int>(text + count - last_newline)
                       : col + static_cast<int>(count);
}

}  // namespace

Lexer::Lexer(LexerOptions options, Diagnostics& diags)
    : options_(std::move(options)), diags_(diags) {}

void Lexer::start(std::string text, std::string name, std::filesystem::path dir,
                  std::filesystem::path canonical) {
    files_.push_back({std::move(name), std::move(dir), std::move(canonical)});
    Source s;
    s.owned = std::make_shared<const std::string>(std::move(text));
    s.text = *s.owned;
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

std::optional<std::string> Lexer::include_name(Source& s, const SourceLoc& at) {
    while (peek_char(s) == ' ' || peek_char(s) == '\t')
        advance(s);
    const char open = peek_char(s);
    const char close = open == '"' ? '"' : (open == '<' ? '>' : '\0');
    if (close == '\0') {
        diags_.error(here(s), "expected a file name in quotes or <> after $include");
        skip_line(s);
        return std::nullopt;
    }
    advance(s);
    std::string name;
    while (s.pos < s.text.size() && peek_char(s) != close && peek_char(s) != '\n') {
        name += peek_char(s);
        advance(s);
    }
    if (peek_char(s) != close) {
        diags_.error(at, "unterminated file name after $include");
        return std::nullopt;
    }
    advance(s);
    skip_line(s);
    return name;
}

std::optional<std::filesystem::path> Lexer::find_include(const Source& s, const std::string& name,
                                                         const SourceLoc& at) {
    const std::filesystem::path rel(name);
    std::vector<std::filesystem::path> candidates;
    if (rel.is_absolute()) {
        candidates.push_back(rel);
    } else {
        candidates.push_back(files_[s.file].dir / rel);
        for (const std::filesystem::path& dir : options_.include_path)
            candidates.push_back(dir / rel);
    }
    for (const std::filesystem::path& c : candidates)
        if (include_exists(c)) return c.lexically_normal();
    std::string searched;
    for (const std::filesystem::path& c : candidates)
        searched += (searched.empty() ? "" : ", ") + c.parent_path().string();
    diags_.warning(at, "cannot find include file \"" + name + "\" (searched: " +
                           (searched.empty() ? "." : searched) + "); skipped");
    return std::nullopt;
}

void Lexer::include(Source& s, const SourceLoc& at) {
    const std::optional<std::string> name = include_name(s, at);
    if (!name) return;
    const std::optional<std::filesystem::path> found = find_include(s, *name, at);
    if (!found) return;
    const std::filesystem::path& path = *found;
    std::error_code ec;
    std::filesystem::path canonical =
        options_.files ? path : std::filesystem::weakly_canonical(path, ec);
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
                             std::to_string(options_.max_include_depth) + " levels" +
                             options_.depth_note);
        return;
    }
    if (!options_.confine_to.empty() && !render::inside_any(path, options_.confine_to)) {
        diags_.error(at, "--safe: include file \"" + *name + "\" (" +
                             render::real_path(path).string() +
                             ") is outside the scene's folder and the --include folders");
        return;
    }
    Source inc;
    if (std::string reason; !load_include(path, inc, reason)) {
        diags_.error(at, "cannot read include file \"" + path.string() + "\": " + reason);
        return;
    }
    files_.push_back({path.string(), path.parent_path(), canonical});
    inc.file = static_cast<std::uint32_t>(files_.size() - 1);
    push(std::move(inc));
}

bool Lexer::include_exists(const std::filesystem::path& path) const {
    if (options_.files) return options_.files->exists(path.lexically_normal());
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}

bool Lexer::load_include(const std::filesystem::path& path, Source& inc,
                         std::string& reason) const {
    if (options_.files) {
        std::optional<std::string> text = options_.files->read(path, reason);
        if (!text) return false;
        inc.owned = std::make_shared<const std::string>(std::move(*text));
        inc.text = *inc.owned;
        return true;
    }
    if (std::optional<render::MappedText> mapped = render::MappedText::map(path)) {
        inc.mapped = std::make_shared<const render::MappedText>(std::move(*mapped));
        inc.text = inc.mapped->text();
        return true;
    }
    std::optional<std::string> text = render::read_text_file(path, reason);
    if (!text) return false;
    inc.owned = std::make_shared<const std::string>(std::move(*text));
    inc.text = *inc.owned;
    return true;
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

std::size_t Lexer::numbers(std::vector<double>& out, std::uint32_t& file, int& last_line) {
    if (stack_.empty()) return 0;
    Source& s = stack_.back();
    std::size_t stop = s.pos;
    while (stop < s.text.size() && is_number_text(s.text[stop]))
        ++stop;
    // A word touching what ends the run (`12abc`, `3]`) is left to next().
    while (stop > s.pos && stop < s.text.size() && !is_space(s.text[stop - 1]))
        --stop;
    const std::string_view run(s.text.data() + s.pos, stop - s.pos);
    const std::size_t before = out.size();
    const std::vector<NumberPiece> pieces = parse_pieces(run, out);
    std::size_t count = 0, offset = 0, consumed = 0, last_end = 0;
    for (const NumberPiece& piece : pieces) {
        count += piece.parsed;
        if (piece.parsed > 0) last_end = offset + piece.last_end;
        consumed = offset + piece.bad;
        if (piece.bad < piece.text.size()) break;
        offset += piece.text.size();
    }
    out.resize(before + count);  // the numbers of the pieces after a word next() must read
    if (count == 0) return 0;
    // Up to the last number, then the blanks after it (the next token starts at `consumed`).
    int line = s.line, col = s.col;
    advance_over(s.text.data() + s.pos, last_end, line, col);
    file = s.file;
    last_line = line;
    advance_over(s.text.data() + s.pos + last_end, consumed - last_end, line, col);
    s.pos += consumed;
    s.line = line;
    s.col = col;
    return count;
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
