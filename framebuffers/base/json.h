// JSON strings: the one escaping rule of the files and pages fbtrace writes JSON into
// (Cryptomatte manifests, fbview's page data).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace fbtrace {

/// Appends `s` to `out` as a JSON string: quotes and backslashes escaped, control characters
/// as \uXXXX, UTF-8 as it is. `html_safe` also writes '<' as \u003c, so that the text can
/// stand inside an HTML <script> element without ending it.
inline void append_json_string(std::string& out, std::string_view s, bool html_safe = false) {
    out += '"';
    for (const char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += ch;
        } else if (c < 0x20 || (html_safe && ch == '<')) {
            char esc[7];
            std::snprintf(esc, sizeof esc, "\\u%04x", c);
            out += esc;
        } else {
            out += ch;
        }
    }
    out += '"';
}

}  // namespace fbtrace
