// Small helpers for the text of error messages.
#pragma once

#include <string>
#include <string_view>

namespace fbtrace::output {

/// `s` in double quotes: the way messages name keywords, types and type lists.
inline std::string in_quotes(std::string_view s) {
    std::string q = "\"";
    q += s;
    q += '"';
    return q;
}

}  // namespace fbtrace::output
