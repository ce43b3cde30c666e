# Writes OUT, a C++ file defining fbtrace::tools::kFbviewTemplate as the text of IN (the page
# template), as a raw string literal cut into pieces the compiler accepts in any size.
file(READ "${IN}" page)
string(FIND "${page}" ")FBVIEW\"" clash)
if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${IN} contains the raw string's delimiter )FBVIEW\"")
endif()
set(body "")
string(LENGTH "${page}" size)
set(at 0)
while(at LESS size)
    string(SUBSTRING "${page}" ${at} 8000 piece)
    string(APPEND body "R\"FBVIEW(${piece})FBVIEW\"\n")
    math(EXPR at "${at} + 8000")
endwhile()
file(WRITE "${OUT}.tmp"
     "// Generated from tools/fbview/page.html by tools/fbview/embed.cmake: do not edit.\n"
     "#include \"tools/fbview_template.h\"\n\n"
     "namespace fbtrace::tools {\n\n"
     "namespace {\nconstexpr char kPage[] =\n${body};\n}  // namespace\n\n"
     "const std::string_view kFbviewTemplate(kPage, sizeof kPage - 1);\n\n"
     "}  // namespace fbtrace::tools\n")
file(RENAME "${OUT}.tmp" "${OUT}")
