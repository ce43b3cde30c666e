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

bool Parser::camera_keyword(render::Camera& c, const Token& kw) {
    const std::string& k = kw.text;
    const SourceLoc where = loc(kw);
    auto positive = [&](double v, const char* what) {
        if (!(v > 0))
            diags_.error(where, std::string(what) + " must be positive, found " + format_number(v));
        return static_cast<float>(v);
    };
    if (k == "output") return output_statement(c.outputs, kw);
    if (k == "framebuffer") {
        framebuffer_block(c, kw);
        return true;
    }
    if (k == "focal") {
        if (accept_ident("infinity")) {
            c.orthographic = true;
            return true;
        }
        std::optional<double> f = number(k);
        if (!f) return false;
        c.focal = positive(*f, "focal");
        c.orthographic = false;
        return true;
    }
    if (k == "aperture" || k == "aspect") {
        std::optional<double> v = number(k);
        if (!v) return false;
        (k == "aperture" ? c.aperture : c.aspect) = positive(*v, k.c_str());
        return true;
    }
    if (k == "resolution") {
        std::optional<int> w = integer(k);
        if (!w) return false;
        std::optional<int> h = integer(k);
        if (!h) return false;
        c.width = *w;
        c.height = *h;
        c.resolution_loc = where;
        return true;
    }
    if (k == "offset") {
        std::array<double, 2> v{};
        if (!numbers(k, v)) return false;
        c.offset_x = static_cast<float>(v[0]);
        c.offset_y = static_cast<float>(v[1]);
        return true;
    }
    if (k == "window") {
        for (int& w : c.window) {
            std::optional<int> v = integer(k);
            if (!v) return false;
            w = *v;
        }
        c.has_window = true;
        return true;
    }
    if (k == "clip") {
        std::array<double, 2> v{};
        if (!numbers(k, v)) return false;
        if (!(v[0] >= 0 && v[1] > v[0]))
            diags_.error(where, "clip needs 0 <= near < far, found " + format_number(v[0]) + " " +
                                    format_number(v[1]));
        c.clip_near = static_cast<float>(v[0]);
        c.clip_far = static_cast<float>(v[1]);
        return true;
    }
    if (k == "frame") {
        std::optional<int> n = integer(k);
        if (!n) return false;
        c.frame = *n;
        if (at(TokenKind::kNumber) && same_line(peek()))
            c.frame_time = static_cast<float>(take().number);
        return true;
    }
    if (k == "data" && (at(TokenKind::kString) || at_ident("null"))) {
        take();  // user data attached to the camera: nothing to render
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
    if (at(TokenKind::kEquals)) {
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
        if (!strings.empty()) {
            st.type_text = strings[0].text;
            st.type_loc = loc(strings[0]);
        }
        st.shader = *ref;
        st.named_shader = true;
        outputs.push_back(std::move(st));
        return true;
    }
    if (at(TokenKind::kLParen)) {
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
        if (strings.size() == 2) {
            st.type_text = strings[0].text;
            st.type_loc = loc(strings[0]);
        }
        st.shader = strings.back().text;
        st.params = std::move(*params);
        outputs.push_back(std::move(st));
        return true;
    }
    if (strings.size() < 2) {
        expected("a file name", "output \"" + strings[0].text + "\"");
        return false;
    }
    st.kind = output::StatementKind::kFile;
    if (strings.size() == 3) {
        st.type_text = strings[0].text;
        st.type_loc = loc(strings[0]);
    }
    st.format = strings[strings.size() - 2].text;
    st.file = strings.back().text;
    outputs.push_back(std::move(st));
    return true;
}

// One option of an output statement (SPEC.md §3: quality, even, odd, dod, dpi, compress,
// colorprofile); an unknown word is skipped with a warning, with any numbers after it.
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
    render::FramebufferDecl& d = *it;
    using Decl = render::FramebufferDecl;
    static constexpr std::array<std::pair<std::string_view, std::string Decl::*>, 5> kText = {{
        {"datatype", &Decl::datatype},
        {"filename", &Decl::filename},
        {"filetype", &Decl::filetype},
        {"compression", &Decl::compression},
        {"colorprofile", &Decl::colorprofile},
    }};
    static constexpr std::array<std::pair<std::string_view, bool Decl::*>, 5> kFlags = {{
        {"primary", &Decl::primary},
        {"user", &Decl::user},
        {"dod", &Decl::dod},
        {"tiled", &Decl::tiled},
        {"useopacity", &Decl::useopacity},
    }};
    static constexpr std::array<std::pair<std::string_view, std::optional<bool> Decl::*>, 2>
        kOptionalFlags = {{
            {"filtering", &Decl::filtering},
            {"premultiplied", &Decl::premultiplied},
        }};
    auto find = [](const auto& table, std::string_view word) {
        return std::find_if(table.begin(), table.end(),
                            [&](const auto& e) { return e.first == word; });
    };
    while (at(TokenKind::kIdent) && !is_camera_keyword(peek().text) &&
           !starts_statement(peek().text)) {
        const Token a = take();
        if (auto text = find(kText, a.text); text != kText.end()) {
            std::optional<std::string> v = string(a.text);
            if (!v) {
                skip_line();
                continue;
            }
            d.*(text->second) = std::move(*v);
            if (a.text == "colorprofile") colorprofile_ignored(loc(a), d.colorprofile);
        } else if (auto on = find(kFlags, a.text); on != kFlags.end()) {
            d.*(on->second) = flag();
        } else if (auto opt = find(kOptionalFlags, a.text); opt != kOptionalFlags.end()) {
            d.*(opt->second) = flag();
        } else if (a.text == "quality" || a.text == "dpi") {
            // mental ray writes both as numbers; some exporters quote them.
            std::optional<double> v;
            if (at(TokenKind::kString)) {
                const Token q = take();
                char* end = nullptr;
                const double n = std::strtod(q.text.c_str(), &end);
                if (!q.text.empty() && end == q.text.c_str() + q.text.size())
                    v = n;
                else
                    diags_.error(
                        loc(q), "expected a number after \"" + a.text + "\", found " + describe(q));
            } else {
                v = number(a.text);
            }
            if (!v) {
                skip_line();
                continue;
            }
            if (a.text == "quality") {
                d.quality = static_cast<int>(*v);
            } else if (*v > 0) {
                d.dpi = *v;
            } else {
                diags_.error(loc(a), "dpi must be positive, found " + format_number(*v));
            }
        } else if (a.text == "field") {
            std::optional<std::string> v = name("field");
            if (!v) {
                skip_line();
                continue;
            }
            if (*v == "even" || *v == "odd")
                d.field = *v == "even" ? output::Field::kEven : output::Field::kOdd;
            else if (*v == "none" || v->empty())
                d.field = output::Field::kFrame;
            else
                diags_.error(loc(a), "field must be \"even\" or \"odd\", found \"" + *v + "\"");
        } else {
            skip_unsupported("framebuffer", a);
        }
    }
}

}  // namespace fbtrace::mi::detail
