// Validation of the camera's output statements against the format registry and the user
// frame buffers (SPEC.md §3).
#include "output/validate.h"

#include "output/message.h"

namespace fbtrace::output {
namespace {

/// Where a type list's errors go: its own location if the parser recorded one.
const SourceLoc& type_loc(const OutputStatement& s) {
    return s.type_loc.line > 0 ? s.type_loc : s.loc;
}

std::string known_formats() {
    std::string s;
    for (const FormatDesc& f : formats()) {
        if (!s.empty()) s += ", ";
        s += f.keyword;
    }
    return s;
}

/// The items of a file statement, checked against its format; false after reporting.
bool check_file_types(const OutputStatement& s, const FormatDesc& f, std::vector<TypeItem>& items,
                      Diagnostics& diags) {
    if (items.empty()) {
        TypeItem item;
        item.type = default_type(f);
        item.buffer = fb::data_type(item.type).buffer;
        item.mode = default_mode(item.type);
        item.text = fb::data_type(item.type).name;
        items.push_back(item);
        return true;
    }
    bool ok = true;
    if (items.size() > 1 && !f.multi_type) {
        std::string e = "format " + in_quotes(f.keyword);
        e += " writes one type per file, but " + in_quotes(s.type_text);
        e += " names " + std::to_string(items.size());
        diags.error(type_loc(s), e);
        ok = false;
    }
    for (const TypeItem& item : items) {
        if (accepts(f, item.type)) continue;
        std::string e = in_quotes(f.keyword);
        e += " does not accept type ";
        e += in_quotes(fb::data_type(item.type).name);
        if (fb::is_user_buffer(item.buffer)) {
            e += " of ";
            e += fb::buffer_name(item.buffer);
        }
        e += " (accepted: " + accepted_list(f) + ")";
        diags.error(s.loc, e);
        ok = false;
    }
    return ok;
}

}  // namespace

bool validate_statements(const std::vector<OutputStatement>& statements,
                         const fb::UserBufferDecls& user, Diagnostics& diags,
                         std::vector<ResolvedStatement>& out) {
    const int errors_before = diags.error_count();
    out.clear();
    for (const OutputStatement& s : statements) {
        if (s.kind == StatementKind::kClear) {
            out.clear();
            continue;
        }
        ResolvedStatement r;
        r.statement = s;
        const std::optional<std::vector<TypeItem>> items =
            parse_type_list(s.type_text, user, type_loc(s), diags);
        bool ok = items.has_value();
        if (items) r.items = *items;
        if (s.kind == StatementKind::kFile) {
            r.format = find_format(s.format);
            if (!r.format) {
                std::string e = "unknown format " + in_quotes(s.format);
                e += " (known: " + known_formats() + ")";
                diags.error(s.loc, e);
                ok = false;
            } else if (items) {
                ok = check_file_types(s, *r.format, r.items, diags) && ok;
            }
            if (s.file.empty()) {
                diags.error(s.loc,
                            "output to format " + in_quotes(s.format) + " has an empty file name");
                ok = false;
            }
        }
        if (ok) out.push_back(std::move(r));
    }
    return diags.error_count() == errors_before;
}

}  // namespace fbtrace::output
