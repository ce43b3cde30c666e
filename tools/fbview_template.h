// The page template of fbview (tools/fbview/page.html), compiled in so that build/fbview
// needs no file beside it: the build turns the HTML into fbview_template.cpp.
#pragma once

#include <string_view>

namespace fbtrace::tools {

/// tools/fbview/page.html as it was when fbview was built.
extern const std::string_view kFbviewTemplate;

}  // namespace fbtrace::tools
