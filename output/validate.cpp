// Validation of the camera's output statements against the format registry and the user
// frame buffers (SPEC.md §3).
#include "output/validate.h"

#include <algorithm>
#include <cstdlib>
#include <tuple>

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

/// Bits a precision stands for, for the distance between types.
int precision_bits(const fb::DataTypeDesc& d) {
    return d.component == fb::ComponentType::kHalf ? 16 : d.bits;
}

/// The type of `f` nearest to `t` among those of the same frame buffer: same component
/// count first, then the nearest precision, a higher one on a tie (SPEC.md §3); nullopt if
/// the format holds no type of that buffer.
std::optional<fb::DataTypeId> nearest_type(const FormatDesc& f, fb::DataTypeId t) {
    const fb::DataTypeDesc& want = fb::data_type(t);
    std::optional<fb::DataTypeId> best;
    auto cost = [&](const fb::DataTypeDesc& d) {
        const int bits = precision_bits(d) - precision_bits(want);
        return std::tuple(d.components != want.components, std::abs(bits), bits < 0);
    };
    for (fb::DataTypeId c : f.types) {
        const fb::DataTypeDesc& d = fb::data_type(c);
        if (d.buffer != want.buffer) continue;
        if (!best || cost(d) < cost(fb::data_type(*best))) best = c;
    }
    return best;
}

/// The items of a file statement, checked against its format; false after reporting.
bool check_file_types(const OutputStatement& s, const FormatDesc& f, std::vector<TypeItem>& items,
                      Diagnostics& diags) {
    if (items.empty()) {
        TypeItem item;
        item.type = default_type(f);
        item.buffer = fb::data_type(item.type).buffer;
        item.mode = default_mode(item.type);
        item.requested = item.type;
        item.text = fb::data_type(item.type).name;
        items.push_back(item);
        return true;
    }
    bool ok = true;
    if (items.size() > 1 && !f.multi_type) {
        std::string e = "format " + in_quotes(f.keyword);
        e += " writes one type per file, but " + in_quotes(s.type_text);
        e += " names " + std::to_string(items.size());
        e += " (formats that hold several: " + multi_type_formats() + ")";
        diags.error(type_loc(s), e);
        ok = false;
    }
    // Items of `types`, and of each beside type, as a format with beside types counts them.
    std::size_t main_items = 0;
    std::vector<fb::DataTypeId> beside;
    for (TypeItem& item : items) {
        if (accepts(f, item.type)) {
            ++main_items;
            continue;
        }
        if (items.size() > 1 && f.multi_type && holds_beside(f, item.type)) {
            beside.push_back(fb::canonical_type(item.type));
            continue;
        }
        // A framebuffer block asks for a buffer's type; mental ray writes the nearest one the
        // format holds.
        if (const auto near = s.nearest_type ? nearest_type(f, item.type) : std::nullopt) {
            std::string w = "framebuffer " + in_quotes(s.framebuffer) + ": " +
                            in_quotes(f.keyword) + " cannot hold " +
                            in_quotes(fb::data_type(item.type).name) + "; writing " +
                            in_quotes(fb::data_type(*near).name) + " instead";
            diags.warning(s.loc, std::move(w));
            item.type = *near;
            ++main_items;
            continue;
        }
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
    // A deep file is deep throughout: its own statement, without flat items.
    const auto deep = [](const TypeItem& item) { return item.buffer == fb::BufferId::kDeep; };
    if (ok && items.size() > 1 && std::any_of(items.begin(), items.end(), deep)) {
        diags.error(type_loc(s), "type list " + in_quotes(s.type_text) +
                                     ": \"deep\" is written alone (a deep OpenEXR file holds "
                                     "deep samples only); give the other types a statement "
                                     "of their own");
        return false;
    }
    if (!ok || f.beside_types.empty()) return ok;
    std::sort(beside.begin(), beside.end());
    if (main_items != 1 || std::adjacent_find(beside.begin(), beside.end()) != beside.end()) {
        const auto names = [](const std::vector<fb::DataTypeId>& types, const char* last) {
            std::string n;
            for (std::size_t i = 0; i < types.size(); ++i) {
                if (i > 0) n += i + 1 == types.size() ? last : ", ";
                n += fb::data_type(types[i]).name;
            }
            return n;
        };
        std::string e = "format " + in_quotes(f.keyword) + " holds exactly one of ";
        e += names(f.types, " or ") + " and at most one " + names(f.beside_types, " and one ");
        e += " in a file, but " + in_quotes(s.type_text) + " names " + std::to_string(main_items);
        e += " of the former and " + std::to_string(beside.size()) + " of the latter";
        diags.error(type_loc(s), e);
        return false;
    }
    return true;
}

/// What each item holds: a user buffer's declared content, else the default.
std::vector<fb::UserContent> contents_of(const std::vector<TypeItem>& items,
                                         const fb::UserBufferDecls& user) {
    std::vector<fb::UserContent> contents;
    for (const TypeItem& item : items)
        contents.push_back(fb::is_user_buffer(item.buffer)
                               ? user[static_cast<std::size_t>(fb::user_index(item.buffer))].content
                               : fb::UserContent::kMaterial);
    return contents;
}

/// A multi-type file names each channel once: "+z,-z" would write two "Z" channels.
bool check_channels(const OutputStatement& s, const ResolvedStatement& r, Diagnostics& diags) {
    if (!r.format->channel_names) return true;
    std::vector<std::pair<std::string, std::size_t>> seen;  // channel, item
    for (std::size_t i = 0; i < r.items.size(); ++i)
        for (const std::string& ch :
             r.format->channel_names(r.items[i].buffer, r.items[i].type, r.contents[i],
                                     2 * s.ranks.value_or(fb::kDefaultRanks))) {
            for (const auto& [name, item] : seen)
                if (name == ch) {
                    std::string e = "items " + in_quotes(r.items[item].text);
                    e += " and " + in_quotes(r.items[i].text);
                    e += " would both write channel " + in_quotes(ch);
                    e += " of the " + in_quotes(r.format->keyword) + " file";
                    diags.error(type_loc(s), e);
                    return false;
                }
            seen.emplace_back(ch, i);
        }
    return true;
}

/// The image size, `quality` and `compress` against what the format can hold and knows.
bool check_settings(const OutputStatement& s, const ResolvedStatement& r, int width, int height,
                    Diagnostics& diags) {
    const FormatDesc& f = *r.format;
    bool ok = true;
    for (const TypeItem& item : r.items) {
        std::string why;
        if (!fits_size(f, width, height, item.type, why)) {
            diags.error(s.loc, why);
            ok = false;
            break;
        }
    }
    if (s.field != Field::kFrame && (height < 2 || f.frame_size.first != 0)) {
        diags.error(s.loc, std::string(s.field == Field::kEven ? "even" : "odd") + " field: " +
                               (height < 2 ? "an image of one row has no second field"
                                           : "format " + in_quotes(f.keyword) +
                                                 " holds only its whole frame"));
        ok = false;
    }
    if (s.dpi && !f.takes_dpi)
        diags.warning(s.loc,
                      "dpi ignored: format " + in_quotes(f.keyword) + " stores no resolution");
    if (s.infinite_depth && !f.takes_infinite)
        diags.warning(s.loc, "infinite ignored: format " + in_quotes(f.keyword) +
                                 " writes no-hit depth as mental ray does, 0");
    if ((s.ranks || s.rank_data) &&
        std::none_of(r.items.begin(), r.items.end(),
                     [](const TypeItem& item) { return fb::is_cryptomatte(item.buffer); }))
        diags.warning(s.loc, std::string(s.ranks ? "ranks" : "rankdata") +
                                 " ignored: the statement writes no Cryptomatte type "
                                 "(crypto_object, crypto_material, crypto_label)");
    if (s.dod)
        diags.warn_once("output:dod", s.loc,
                        "dod ignored: fbtrace writes the whole image, not a data window");
    if (s.quality) {
        if (!f.takes_quality) {
            diags.warning(s.loc, "quality ignored: format " + in_quotes(f.keyword) +
                                     " has no quality setting");
        } else if (*s.quality < 1 || *s.quality > 100) {
            diags.error(s.loc, "quality must be 1 to 100, not " + std::to_string(*s.quality));
            ok = false;
        }
    }
    if (!s.compress.empty()) {
        if (f.compress_modes.empty()) {
            diags.warning(s.loc, "compress " + in_quotes(s.compress) + " ignored: format " +
                                     in_quotes(f.keyword) + " has no compression modes");
        } else if (std::find(f.compress_modes.begin(), f.compress_modes.end(), s.compress) ==
                   f.compress_modes.end()) {
            std::string known;
            for (std::string_view m : f.compress_modes) {
                if (!known.empty()) known += ", ";
                known += m;
            }
            std::string e = in_quotes(f.keyword);
            e += " does not know compression " + in_quotes(s.compress);
            e += " (known: " + known + ")";
            diags.error(s.loc, e);
            ok = false;
        }
    }
    return ok;
}

}  // namespace

bool validate_statements(const std::vector<OutputStatement>& statements,
                         const fb::UserBufferDecls& user, int width, int height, Diagnostics& diags,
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
                const bool types_ok = check_file_types(s, *r.format, r.items, diags);
                r.contents = contents_of(r.items, user);
                ok = types_ok && check_channels(s, r, diags) &&
                     check_settings(s, r, width, height, diags) && ok;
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
