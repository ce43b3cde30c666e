// Output statements of the camera block (SPEC.md §3): type lists such as "+rgba,-z,fb2".
#include "output/statement.h"

#include <charconv>
#include <string_view>

#include "output/message.h"

namespace fbtrace::output {
namespace {

std::string_view trimmed(std::string_view s) {
    const auto space = [](char c) { return c == ' ' || c == '\t'; };
    while (!s.empty() && space(s.front()))
        s.remove_prefix(1);
    while (!s.empty() && space(s.back()))
        s.remove_suffix(1);
    return s;
}

/// N of "fbN" (any digits), or nullopt if `name` is not of that form.
std::optional<int> user_buffer_number(std::string_view name) {
    if (name.size() < 3 || name.substr(0, 2) != "fb") return std::nullopt;
    int n = 0;
    const char* end = name.data() + name.size();
    const auto [ptr, ec] = std::from_chars(name.data() + 2, end, n);
    if (ec == std::errc::result_out_of_range) return fb::kUserBufferCount;  // "does not exist"
    if (ec != std::errc() || ptr != end) return std::nullopt;
    return n;
}

/// Resolves one item (sign already taken off); false after reporting an error.
bool resolve_item(std::string_view name, const std::string& list, const fb::UserBufferDecls& user,
                  const SourceLoc& loc, Diagnostics& diags, TypeItem& item) {
    if (const std::optional<int> n = user_buffer_number(name)) {
        if (*n >= fb::kUserBufferCount) {
            std::string e = "user frame buffer ";
            e += name;
            e += " does not exist (fb0 to fb7)";
            diags.error(loc, e);
            return false;
        }
        const fb::UserBufferDecl& decl = user[static_cast<std::size_t>(*n)];
        if (!decl.declared) {
            std::string e = "user frame buffer ";
            e += name;
            e += " is not declared (options: frame buffer " + std::to_string(*n) + " \"type\")";
            diags.error(loc, e);
            return false;
        }
        item.buffer = fb::user_buffer(*n);
        item.type = decl.type;
        if (!item.explicit_mode) item.mode = decl.mode;
        return true;
    }
    const std::optional<fb::DataTypeId> t = fb::find_data_type(name);
    if (!t) {
        std::string e = "unknown data type " + in_quotes(name);
        e += " in type list " + in_quotes(list);
        diags.error(loc, e);
        return false;
    }
    item.buffer = fb::data_type(*t).buffer;
    item.type = *t;
    if (!item.explicit_mode) item.mode = default_mode(*t);
    return true;
}

}  // namespace

std::optional<std::vector<TypeItem>> parse_type_list(const std::string& text,
                                                     const fb::UserBufferDecls& user,
                                                     const SourceLoc& loc, Diagnostics& diags) {
    std::vector<TypeItem> items;
    if (trimmed(text).empty()) return items;
    bool ok = true;
    std::string_view rest = text;
    while (true) {
        const std::size_t comma = rest.find(',');
        const std::string_view piece = trimmed(rest.substr(0, comma));
        TypeItem item;
        item.text = std::string(piece);
        std::string_view name = piece;
        if (!name.empty() && (name.front() == '+' || name.front() == '-')) {
            item.explicit_mode = true;
            item.mode = name.front() == '+' ? fb::Interp::kInterpolate : fb::Interp::kLast;
            name.remove_prefix(1);
        }
        if (name.empty()) {
            diags.error(loc, "type list " + in_quotes(text) + " has an item without a type");
            ok = false;
        } else if (resolve_item(name, text, user, loc, diags, item)) {
            item.requested = item.type;
            items.push_back(std::move(item));
        } else {
            ok = false;
        }
        if (comma == std::string_view::npos) break;
        rest.remove_prefix(comma + 1);
    }
    if (!ok) return std::nullopt;
    return items;
}

fb::Interp default_mode(fb::DataTypeId type) {
    // Seed: "on by default for color frame buffers (including alpha and intensity frame
    // buffers) and off by default for depth, normal, motion vector, and label frame buffers".
    return fb::buffer_kind(fb::data_type(type).buffer).default_mode;
}

}  // namespace fbtrace::output
