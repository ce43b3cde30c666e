// The .mi camera block: output statements (SPEC.md §3), framebuffer blocks, the lens.
#include <algorithm>
#include <array>
#include <cstdlib>
#include <iterator>

#include "renderer/mi/parser_impl.h"

namespace fbtrace::mi::detail {
namespace {

// Camera keywords: a `framebuffer` block's attributes run until one of these.
constexpr std::array<std::string_view, 16> kCameraKeywords = {
    "output", "framebuffer", "focal", "aperture", "aspect", "resolution",  "offset", "window",
    "clip",   "frame",       "data",  "volume",   "lens",   "environment", "pass",   "end"};

bool is_camera_keyword(std::string_view w) {
    return std::find(kCameraKeywords.begin(), kCameraKeywords.end(), w) != kCameraKeywords.end();
}

// The framebuffer attributes that are a string, an on/off flag, or a flag that may be unset.
using Decl = render::FramebufferDecl;
constexpr std::array<std::pair<std::string_view, std::string Decl::*>, 5> kFramebufferText = {{
    {"datatype", &Decl::datatype},
    {"filename", &Decl::filename},
    {"filetype", &Decl::filetype},
    {"compression", &Decl::compression},
    {"colorprofile", &Decl::colorprofile},
}};
constexpr std::array<std::pair<std::string_view, bool Decl::*>, 6> kFramebufferFlags = {{
    {"primary", &Decl::primary},
    {"user", &Decl::user},
    {"dod", &Decl::dod},
    {"infinite", &Decl::infinite_depth},
    {"tiled", &Decl::tiled},
    {"useopacity", &Decl::useopacity},
}};
constexpr std::array<std::pair<std::string_view, std::optional<bool> Decl::*>, 2>
    kFramebufferOptionalFlags = {{
        {"filtering", &Decl::filtering},
        {"premultiplied", &Decl::premultiplied},
    }};

}  // namespace

void Parser::parse_camera(bool incremental) {
    const std::optional<Opened> b =
        open_block(scene_.cameras, render::SceneDesc::Kind::kCamera, incremental);
    if (!b) return;
    const std::size_t i = b->index;
    // An incremental camera keeps its statements and blocks and extends them.
    while (!block_done("camera", b->name, b->loc, {})) {
        if (std::optional<Token> k = keyword("camera"))
            if (!camera_keyword(scene_.cameras[i], *k)) skip_line();
    }
}

// The camera keywords and their readers, one row each. Each reader takes the values after
// its keyword and returns false when the rest of the line must be skipped.
bool Parser::camera_keyword(render::Camera& c, const Token& kw) {
    using Reader = bool (Parser::*)(render::Camera&, const Token&);
    static constexpr std::array<std::pair<std::string_view, Reader>, 11> kCameraReaders = {{
        {"output", &Parser::camera_output},
        {"framebuffer", &Parser::camera_framebuffer},
        {"focal", &Parser::camera_focal},
        {"aperture", &Parser::camera_aperture},
        {"aspect", &Parser::camera_aspect},
        {"resolution", &Parser::camera_resolution},
        {"offset", &Parser::camera_offset},
        {"window", &Parser::camera_window},
        {"clip", &Parser::camera_clip},
        {"frame", &Parser::camera_frame},
        {"data", &Parser::camera_data},
    }};
    if (const std::optional<Reader> reader = find_keyword(kCameraReaders, kw.text))
        return (this->*(*reader))(c, kw);
    skip_unsupported("camera", kw);
    return true;
}

// `value`, reported at the keyword `at` when it is not positive.
float Parser::positive(double value, const Token& at) {
    if (!(value > 0))
        diags_.error(loc(at), at.text + " must be positive, found " + format_number(value));
    return static_cast<float>(value);
}

bool Parser::camera_output(render::Camera& c, const Token& kw) {
    return output_statement(c.outputs, kw);
}

bool Parser::camera_framebuffer(render::Camera& c, const Token& kw) {
    framebuffer_block(c, kw);
    return true;
}

// `focal distance`, or `focal infinity` for an orthographic camera.
bool Parser::camera_focal(render::Camera& c, const Token& kw) {
    if (accept_ident("infinity")) {
        c.orthographic = true;
        return true;
    }
    std::optional<double> focal = number(kw.text);
    if (!focal) return false;
    c.focal = positive(*focal, kw);
    c.orthographic = false;
    return true;
}

bool Parser::camera_aperture(render::Camera& c, const Token& kw) {
    std::optional<double> aperture = number(kw.text);
    if (!aperture) return false;
    c.aperture = positive(*aperture, kw);
    return true;
}

bool Parser::camera_aspect(render::Camera& c, const Token& kw) {
    std::optional<double> aspect = number(kw.text);
    if (!aspect) return false;
    c.aspect = positive(*aspect, kw);
    return true;
}

bool Parser::camera_resolution(render::Camera& c, const Token& kw) {
    std::optional<int> width = integer(kw.text);
    if (!width) return false;
    std::optional<int> height = integer(kw.text);
    if (!height) return false;
    c.width = *width;
    c.height = *height;
    c.resolution_loc = loc(kw);
    return true;
}

bool Parser::camera_offset(render::Camera& c, const Token& kw) {
    std::array<double, 2> offset{};
    if (!numbers(kw.text, offset)) return false;
    c.offset_x = static_cast<float>(offset[0]);
    c.offset_y = static_cast<float>(offset[1]);
    return true;
}

bool Parser::camera_window(render::Camera& c, const Token& kw) {
    for (int& bound : c.window) {
        std::optional<int> v = integer(kw.text);
        if (!v) return false;
        bound = *v;
    }
    c.has_window = true;
    return true;
}

bool Parser::camera_clip(render::Camera& c, const Token& kw) {
    std::array<double, 2> planes{};
    if (!numbers(kw.text, planes)) return false;
    if (!(planes[0] >= 0 && planes[1] > planes[0]))
        diags_.error(loc(kw), "clip needs 0 <= near < far, found " + format_number(planes[0]) +
                                  " " + format_number(planes[1]));
    c.clip_near = static_cast<float>(planes[0]);
    c.clip_far = static_cast<float>(planes[1]);
    return true;
}

// `frame number [time]`.
bool Parser::camera_frame(render::Camera& c, const Token& kw) {
    std::optional<int> frame = integer(kw.text);
    if (!frame) return false;
    c.frame = *frame;
    if (at(TokenKind::kNumber) && same_line(peek()))
        c.frame_time = static_cast<float>(take().number);
    return true;
}

// `data "name"` or `data null`: user data attached to the camera, nothing to render.
bool Parser::camera_data(render::Camera&, const Token& kw) {
    if (at(TokenKind::kString) || at_ident("null")) {
        take();
        return true;
    }
    skip_unsupported("camera", kw);
    return true;
}

// Every form of SPEC.md §3: `output [colorprofile "cp"] ["types"] "fmt" [opt …] "file"`,
// `… ["types"] "shader" ( params )` (Maya writes it without a type), `… ["types"] = "named"` and
// `… ["types"] = [incremental] shader "name" "declaration" ( params )`. Options may stand in any
// order among the strings, on the statement's line. A bare `output` clears the list.
bool Parser::output_statement(std::vector<output::OutputStatement>& outputs, const Token& kw) {
    output::OutputStatement st;
    st.loc = loc(kw);
    st.type_loc = st.loc;
    std::vector<Token> strings;
    bool options = false;
    for (;;) {
        if (at(TokenKind::kString) && strings.size() < 3) {
            strings.push_back(take());
        } else if (at(TokenKind::kIdent) && same_line(peek()) && !is_camera_keyword(peek().text) &&
                   !starts_statement(peek().text)) {
            options = true;
            if (!output_option(st)) return false;
        } else {
            break;
        }
    }
    if (strings.empty() && !at(TokenKind::kEquals) && !at(TokenKind::kLParen)) {
        if (!options) {
            st.kind = output::StatementKind::kClear;
            outputs.push_back(std::move(st));
            return true;
        }
        expected("a format and a file name, or a shader", "output");
        return false;
    }
    if (at(TokenKind::kEquals)) return output_named_shader(std::move(st), strings, outputs);
    if (at(TokenKind::kLParen)) return output_shader_call(std::move(st), strings, outputs);
    if (strings.size() < 2) {
        expected("a file name", "output \"" + strings[0].text + "\"");
        return false;
    }
    st.kind = output::StatementKind::kFile;
    if (strings.size() == 3) output_types(st, strings[0]);
    st.format = strings[strings.size() - 2].text;
    st.file = strings.back().text;
    outputs.push_back(std::move(st));
    return true;
}

// The statement's type list, as written and where.
void Parser::output_types(output::OutputStatement& st, const Token& types) {
    st.type_text = types.text;
    st.type_loc = loc(types);
}

// `… ["types"] = "named"` or `… ["types"] = [incremental] shader "name" "declaration" (…)`,
// at the `=`.
bool Parser::output_named_shader(output::OutputStatement st, const std::vector<Token>& strings,
                                 std::vector<output::OutputStatement>& outputs) {
    if (strings.size() > 1) {
        diags_.error(loc(strings[1]),
                     "an output statement naming a shader with \"=\" takes at most "
                     "a type list before it");
        return false;
    }
    take();
    std::optional<std::string> ref;
    if (at_ident("shader") || at_ident("incremental")) {
        const bool incremental = accept_ident("incremental");
        if (!at_ident("shader")) {
            expected("\"shader\"", "incremental");
            return false;
        }
        ref = named_shader(take(), incremental);  // defined here, used by this statement
    } else {
        ref = string("=");
    }
    if (!ref) return false;
    st.kind = output::StatementKind::kShader;
    if (!strings.empty()) output_types(st, strings[0]);
    st.shader = *ref;
    st.named_shader = true;
    outputs.push_back(std::move(st));
    return true;
}

// `… ["types"] "shader" ( params )`, at the `(`.
bool Parser::output_shader_call(output::OutputStatement st, const std::vector<Token>& strings,
                                std::vector<output::OutputStatement>& outputs) {
    if (strings.size() > 2) {
        diags_.error(loc(strings[2]),
                     "an output shader statement takes a type list and a "
                     "shader name, found a third string");
        return false;
    }
    if (strings.empty()) {
        expected("a shader name", "output");
        return false;
    }
    std::optional<std::vector<output::Param>> params = param_list();
    if (!params) return true;
    st.kind = output::StatementKind::kShader;
    if (strings.size() == 2) output_types(st, strings[0]);
    st.shader = strings.back().text;
    st.params = std::move(*params);
    outputs.push_back(std::move(st));
    return true;
}

// One option of an output statement (SPEC.md §3: quality, even, odd, dod, dpi, compress,
// colorprofile; fbtrace's `infinite`, `ranks` and `rankdata`); an unknown word is skipped with a
// warning, with any numbers after it.
bool Parser::output_option(output::OutputStatement& st) {
    const Token k = take();
    const std::string& w = k.text;
    if (w == "quality") {
        std::optional<int> q = integer(w);
        if (!q) return false;
        st.quality = *q;
    } else if (w == "compress" || w == "compression") {
        std::optional<std::string> method = string(w);
        if (!method) return false;
        st.compress = *method;
    } else if (w == "colorprofile") {
        std::optional<std::string> profile = string(w);
        if (!profile) return false;
        st.colorprofile = *profile;
        colorprofile_ignored(loc(k), *profile);
    } else if (w == "even" || w == "odd") {
        st.field = w == "even" ? output::Field::kEven : output::Field::kOdd;
    } else if (w == "dod") {
        st.dod = true;
    } else if (w == "infinite") {
        st.infinite_depth = true;
    } else if (w == "rankdata") {
        st.rank_data = true;
    } else if (w == "ranks") {
        std::optional<int> r = integer(w);
        if (!r) return false;
        if (*r < 1 || *r > fb::kMaxRanks) {
            diags_.error(loc(k), "ranks must be 1 to " + std::to_string(fb::kMaxRanks) +
                                     ", found " + std::to_string(*r));
            return false;
        }
        st.ranks = *r;
    } else if (w == "dpi") {
        std::optional<double> dpi = number(w);
        if (!dpi) return false;
        if (!(*dpi > 0)) {
            diags_.error(loc(k), "dpi must be positive, found " + format_number(*dpi));
            return false;
        }
        st.dpi = *dpi;
    } else {
        diags_.warn_once("mi:output:" + w, loc(k),
                         "\"" + w + "\" in output statements is not supported and is skipped");
        while (at(TokenKind::kNumber) && same_line(peek()))
            take();
    }
    return true;
}

void Parser::colorprofile_ignored(const SourceLoc& at, const std::string& profile) {
    diags_.warn_once("mi:colorprofile", at,
                     "colorprofile \"" + profile +
                         "\" is not applied: files hold the values as rendered (the statement "
                         "still runs)");
}

// A 3.6+ named frame buffer: attributes until the next camera keyword (there is no `end`).
// A block of a name already defined edits that block.
void Parser::framebuffer_block(render::Camera& c, const Token& kw) {
    std::optional<std::string> fb_name = name("framebuffer");
    if (!fb_name) return skip_line();
    auto same_name = [&](const render::FramebufferDecl& f) { return f.name == *fb_name; };
    auto it = std::find_if(c.framebuffers.begin(), c.framebuffers.end(), same_name);
    if (it == c.framebuffers.end()) {
        c.framebuffers.emplace_back();
        it = std::prev(c.framebuffers.end());
        it->name = *fb_name;
        it->loc = loc(kw);
    }
    while (at(TokenKind::kIdent) && !is_camera_keyword(peek().text) &&
           !starts_statement(peek().text)) {
        if (!framebuffer_attribute(*it, take())) skip_line();
    }
}

// One attribute `a` of a framebuffer block and its value. False when the rest of the line
// must be skipped.
bool Parser::framebuffer_attribute(render::FramebufferDecl& decl, const Token& attribute) {
    const std::string& word = attribute.text;
    if (const auto text = find_keyword(kFramebufferText, word)) {
        std::optional<std::string> v = string(word);
        if (!v) return false;
        decl.*(*text) = std::move(*v);
        if (attribute.text == "colorprofile")
            colorprofile_ignored(loc(attribute), decl.colorprofile);
    } else if (const auto on = find_keyword(kFramebufferFlags, word)) {
        decl.*(*on) = flag();
    } else if (const auto optional_on = find_keyword(kFramebufferOptionalFlags, word)) {
        decl.*(*optional_on) = flag();
    } else if (attribute.text == "quality" || attribute.text == "dpi") {
        return framebuffer_number(decl, attribute);
    } else if (attribute.text == "field") {
        return framebuffer_field(decl, attribute);
    } else {
        skip_unsupported("framebuffer", attribute);
    }
    return true;
}

// `quality n` or `dpi n`: mental ray writes both as numbers; some exporters quote them.
bool Parser::framebuffer_number(render::FramebufferDecl& decl, const Token& attribute) {
    std::optional<double> value;
    if (at(TokenKind::kString)) {
        const Token quoted = take();
        char* end = nullptr;
        const double n = std::strtod(quoted.text.c_str(), &end);
        if (!quoted.text.empty() && end == quoted.text.c_str() + quoted.text.size())
            value = n;
        else
            diags_.error(loc(quoted), "expected a number after \"" + attribute.text + "\", found " +
                                          describe(quoted));
    } else {
        value = number(attribute.text);
    }
    if (!value) return false;
    if (attribute.text == "quality") {
        decl.quality = static_cast<int>(*value);
    } else if (*value > 0) {
        decl.dpi = *value;
    } else {
        diags_.error(loc(attribute), "dpi must be positive, found " + format_number(*value));
    }
    return true;
}

// `field "even"|"odd"|"none"|""`.
bool Parser::framebuffer_field(render::FramebufferDecl& decl, const Token& attribute) {
    std::optional<std::string> v = name("field");
    if (!v) return false;
    if (*v == "even" || *v == "odd")
        decl.field = *v == "even" ? output::Field::kEven : output::Field::kOdd;
    else if (*v == "none" || v->empty())
        decl.field = output::Field::kFrame;
    else
        diags_.error(loc(attribute), "field must be \"even\" or \"odd\", found \"" + *v + "\"");
    return true;
}

}  // namespace fbtrace::mi::detail
