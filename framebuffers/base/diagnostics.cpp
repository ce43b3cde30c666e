// Diagnostics: compiler-style errors and warnings collected from every module.
#include "framebuffers/base/diagnostics.h"

namespace fbtrace {

std::string to_string(const SourceLoc& loc) {
    std::string s = loc.file;
    if (loc.line > 0) {
        s += ':' + std::to_string(loc.line);
        if (loc.col > 0) s += ':' + std::to_string(loc.col);
    }
    return s;
}

void Diagnostics::error(const SourceLoc& loc, std::string message) {
    entries_.push_back({Severity::kError, loc, std::move(message)});
    ++errors_;
}

void Diagnostics::warning(const SourceLoc& loc, std::string message) {
    entries_.push_back({Severity::kWarning, loc, std::move(message)});
    ++warnings_;
}

void Diagnostics::warn_once(std::string_view kind, const SourceLoc& loc, std::string message) {
    auto it = once_index_.find(kind);
    if (it != once_index_.end()) {
        ++once_more_[it->second];
        return;
    }
    once_index_.emplace(std::string(kind), entries_.size());
    warning(loc, std::move(message));
}

void Diagnostics::note(const SourceLoc& loc, std::string message) {
    entries_.push_back({Severity::kNote, loc, std::move(message)});
}

bool Diagnostics::contains(std::string_view text) const {
    for (const Diagnostic& d : entries_)
        if (d.message.find(text) != std::string::npos) return true;
    return false;
}

std::string to_string(const Diagnostic& d) {
    std::string out = to_string(d.loc);
    if (!out.empty()) out += ": ";
    switch (d.severity) {
        case Severity::kError:
            out += "error: ";
            break;
        case Severity::kWarning:
            out += "warning: ";
            break;
        case Severity::kNote:
            out += "note: ";
            break;
    }
    return out + d.message;
}

std::string Diagnostics::format() const {
    std::string out;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
        out += to_string(entries_[i]);
        auto more = once_more_.find(i);
        if (more != once_more_.end())
            out += " (and " + std::to_string(more->second) + " more of this kind)";
        out += '\n';
    }
    return out;
}

void Diagnostics::merge(Diagnostics&& other) {
    std::size_t base = entries_.size();
    for (auto& [entry, count] : other.once_more_)
        once_more_[base + entry] += count;
    for (auto& [kind, entry] : other.once_index_)
        once_index_.emplace(kind, base + entry);
    for (Diagnostic& d : other.entries_)
        entries_.push_back(std::move(d));
    errors_ += other.errors_;
    warnings_ += other.warnings_;
    other.clear();
}

void Diagnostics::clear() {
    entries_.clear();
    once_index_.clear();
    once_more_.clear();
    errors_ = 0;
    warnings_ = 0;
}

}  // namespace fbtrace
