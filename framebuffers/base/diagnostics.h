// Diagnostics: compiler-style errors and warnings collected from every module.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace fbtrace {

/// A position in a scene file (1-based line and column; 0 = unknown).
struct SourceLoc {
    std::string file;
    int line = 0;
    int col = 0;
};

/// Formats a location as "file:line:col" (parts that are unknown are left out).
std::string to_string(const SourceLoc& loc);

enum class Severity { kNote, kWarning, kError };

/// One message with its location.
struct Diagnostic {
    Severity severity = Severity::kError;
    SourceLoc loc;
    std::string message;
};

/// One diagnostic as it prints: "file:line:col: error: message" (no newline).
std::string to_string(const Diagnostic& d);

/// Collects diagnostics; nothing here prints or exits: tools decide what to do with them.
class Diagnostics {
  public:
    /// Records an error.
    void error(const SourceLoc& loc, std::string message);
    /// Records a warning.
    void warning(const SourceLoc& loc, std::string message);
    /// Records a warning only the first time `kind` is seen; later ones are counted and
    /// summarised by format() as "(and N more)".
    void warn_once(std::string_view kind, const SourceLoc& loc, std::string message);
    /// Records a note.
    void note(const SourceLoc& loc, std::string message);

    bool has_errors() const { return errors_ > 0; }
    int error_count() const { return errors_; }
    int warning_count() const { return warnings_; }
    const std::vector<Diagnostic>& entries() const { return entries_; }

    /// True if some entry's message contains `text` (tests).
    bool contains(std::string_view text) const;

    /// All entries, one per line: "file:line:col: error: message".
    std::string format() const;

    /// Moves the entries of `other` into this one.
    void merge(Diagnostics&& other);

    void clear();

  private:
    std::vector<Diagnostic> entries_;
    std::map<std::string, std::size_t, std::less<>> once_index_;  // kind -> entry
    std::map<std::size_t, int> once_more_;                        // entry -> further count
    int errors_ = 0;
    int warnings_ = 0;
};

}  // namespace fbtrace
