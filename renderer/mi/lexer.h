// Lexer of the .mi scene language (SCENE.md "Lexical"): tokens with locations and $include.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "renderer/text_file.h"

namespace fbtrace::mi {

/// What a token is.
enum class TokenKind : std::uint8_t {
    kEnd,  // end of the main text
    kIdent,
    kString,
    kNumber,
    kLParen,
    kRParen,
    kLBracket,
    kRBracket,
    kLBrace,
    kRBrace,
    kComma,
    kEquals,
    kBinary,  // a back-quoted binary block, skipped by the parser
};

/// One token. `text` is the identifier, the string's contents with escapes resolved, the
/// number as written, or the punctuation character.
struct Token {
    TokenKind kind = TokenKind::kEnd;
    std::string text;
    double number = 0;
    std::uint32_t file = 0;  // index of the file it came from (Lexer::loc, Lexer::dir_of)
    int line = 0;            // where it starts (1-based)
    int col = 0;
    int end_line = 0;  // the line of its last character
};

/// Where `$include` finds and reads its files when not on disk: the fuzz target carries a
/// scene and its includes in one input (tests/fuzz/mi_fuzz.cpp). Paths are as the lexer builds
/// them (the including file's folder or an include folder, then the name), lexically normal.
class IncludeFiles {
  public:
    virtual ~IncludeFiles() = default;
    /// Is there a file at `path` (is_regular_file for the disk)?
    virtual bool exists(const std::filesystem::path& path) const = 0;
    /// Its bytes; nullopt with `reason` set if it cannot be read.
    virtual std::optional<std::string> read(const std::filesystem::path& path,
                                            std::string& reason) const = 0;
};

/// Include handling of the lexer.
struct LexerOptions {
    std::vector<std::filesystem::path> include_path;
    int max_include_depth = 32;
    std::string depth_note;  // appended to the depth error: how the limit was set
    /// Non-empty (--safe): include files must lie in one of these folders (real paths).
    std::vector<std::filesystem::path> confine_to;
    const IncludeFiles* files = nullptr;  // nullptr: the file system (renders)
};

/// Turns scene text into tokens, following `$include` into other files. Errors and warnings
/// go to the diagnostics; after an error it carries on with the next character.
class Lexer {
  public:
    Lexer(LexerOptions options, Diagnostics& diags);

    /// Starts on the main text; `name` appears in locations, includes resolve against `dir`.
    void start(std::string text, std::string name, std::filesystem::path dir,
               std::filesystem::path canonical);
    /// Confines include files to `roots` (real paths; see LexerOptions::confine_to).
    void confine(std::vector<std::filesystem::path> roots) {
        options_.confine_to = std::move(roots);
    }
    /// The next token; kEnd (located at the end of the main text) once everything is read.
    Token next();
    /// Reads the numbers that follow in the current file straight into `out`, without tokens,
    /// as next() would give them, up to the first text that is not a plain number (which next()
    /// then reads as ever). Returns how many; `file` and `last_line` get the last one's file
    /// and line. For big trilists: the text is cut at blanks and parsed in parallel.
    std::size_t numbers(std::vector<double>& out, std::uint32_t& file, int& last_line);
    /// The location of a token.
    SourceLoc loc(const Token& t) const;
    /// The folder of the file a token came from.
    const std::filesystem::path& dir_of(const Token& t) const;

  private:
    struct File {
        std::string name;
        std::filesystem::path dir;
        std::filesystem::path canonical;
    };
    struct Source {
        // The bytes: owned, or a mapped include file (big trilists: no zero-filled copy).
        std::shared_ptr<const std::string> owned;
        std::shared_ptr<const render::MappedText> mapped;
        std::string_view text;
        std::size_t pos = 0;
        int line = 1;
        int col = 1;
        std::uint32_t file = 0;
    };

    void push(Source s);
    bool skip_space_and_directives();
    void directive(Source& s);
    void include(Source& s, const SourceLoc& at);
    /// The file name after `$include` (quotes or <>), the rest of the line skipped; nullopt
    /// after an error.
    std::optional<std::string> include_name(Source& s, const SourceLoc& at);
    /// The first of the including file's folder and the include folders that holds `name`
    /// (lexically normal); nullopt after the warning that it was not found.
    std::optional<std::filesystem::path> find_include(const Source& s, const std::string& name,
                                                      const SourceLoc& at);
    /// Is there an include file at `path`?
    bool include_exists(const std::filesystem::path& path) const;
    /// The bytes of include file `path` into `inc` (mapped, else read); false with `reason`.
    bool load_include(const std::filesystem::path& path, Source& inc, std::string& reason) const;
    void skip_line(Source& s);
    bool lex(Source& s, Token& t);
    void lex_string(Source& s, Token& t);
    void lex_number(Source& s, Token& t);
    char peek_char(const Source& s, std::size_t ahead = 0) const;
    void advance(Source& s);
    SourceLoc here(const Source& s) const;

    LexerOptions options_;
    Diagnostics& diags_;
    std::vector<File> files_;
    std::vector<Source> stack_;
    int end_line_ = 1;
    int end_col_ = 1;
};

/// A token as messages quote it: "abc", string "abc", end of file.
std::string describe(const Token& t);

}  // namespace fbtrace::mi
