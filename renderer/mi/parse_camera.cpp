// The .mi camera block: output statements (SPEC.md §3), framebuffer blocks, the lens.
#include <algorithm>
#include <array>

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
    // Output statements in order; the framebuffer blocks' file outputs follow them and are
    // rebuilt at the end (an incremental camera keeps and extends both).
    std::vector<output::OutputStatement> outputs;
    for (output::OutputStatement& s : scene_.cameras[i].outputs)
        if (!s.from_framebuffer_block) outputs.push_back(std::move(s));
    while (!block_done("camera", b->name, b->loc, {})) {
        if (std::optional<Token> k = keyword("camera"))
            if (!camera_keyword(scene_.cameras[i], outputs, *k)) skip_line();
    }
    render::Camera& c = scene_.cameras[i];
    c.outputs = std::move(outputs);
    for (const render::FramebufferDecl& f : c.framebuffers) {
        if (f.filename.empty()) continue;
        output::OutputStatement s;
        s.kind = output::StatementKind::kFile;
        s.type_text = f.datatype;
        s.type_loc = f.loc;
        s.format = f.filetype;
        s.file = f.filename;
        s.quality = f.quality;
        s.compress = f.compression;
        s.from_framebuffer_block = true;
        s.loc = f.loc;
        c.outputs.push_back(std::move(s));
    }
}

bool Parser::camera_keyword(render::Camera& c, std::vector<output::OutputStatement>& outputs,
                            const Token& kw) {
    const std::string& k = kw.text;
    const SourceLoc where = loc(kw);
    auto positive = [&](double v, const char* what) {
        if (!(v > 0))
            diags_.error(where, std::string(what) + " must be positive, found " + format_number(v));
        return static_cast<float>(v);
    };
    if (k == "output") return output_statement(outputs, kw);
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

// Every form of SPEC.md §3, plus `output "shader" ( params )` without a type (Maya) and
// `output = "named_shader"`. A bare `output` (no string or `=` follows) clears the list.
bool Parser::output_statement(std::vector<output::OutputStatement>& outputs, const Token& kw) {
    output::OutputStatement st;
    st.loc = loc(kw);
    st.type_loc = st.loc;
    if (!at(TokenKind::kString) && !at(TokenKind::kEquals)) {
        st.kind = output::StatementKind::kClear;
        outputs.push_back(std::move(st));
        return true;
    }
    std::vector<Token> strings;
    for (;;) {
        if (at(TokenKind::kString) && strings.size() < 3) {
            strings.push_back(take());
        } else if (at_ident("quality") && same_line(peek())) {
            take();
            std::optional<int> q = integer("quality");
            if (!q) return false;
            st.quality = *q;
        } else if ((at_ident("compress") || at_ident("compression")) && same_line(peek())) {
            const Token c = take();
            std::optional<std::string> method = string(c.text);
            if (!method) return false;
            st.compress = *method;
        } else {
            break;
        }
    }
    if (at(TokenKind::kEquals)) {
        if (strings.size() > 1) {
            diags_.error(here(),
                         "an output statement naming a shader with \"=\" takes at most "
                         "a type list before it");
            return false;
        }
        take();
        std::optional<std::string> ref = string("=");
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

// A 3.6+ named frame buffer: attributes until the next camera keyword (there is no `end`).
void Parser::framebuffer_block(render::Camera& c, const Token& kw) {
    render::FramebufferDecl d;
    d.loc = loc(kw);
    std::optional<std::string> fb_name = name("framebuffer");
    if (!fb_name) return skip_line();
    d.name = *fb_name;
    using Decl = render::FramebufferDecl;
    static constexpr std::array<std::pair<std::string_view, std::string Decl::*>, 4> kText = {{
        {"datatype", &Decl::datatype},
        {"filename", &Decl::filename},
        {"filetype", &Decl::filetype},
        {"compression", &Decl::compression},
    }};
    static constexpr std::array<std::pair<std::string_view, bool Decl::*>, 3> kFlags = {{
        {"filtering", &Decl::filtering},
        {"primary", &Decl::primary},
        {"user", &Decl::user},
    }};
    while (at(TokenKind::kIdent) && !is_camera_keyword(peek().text) &&
           !starts_statement(peek().text)) {
        const Token a = take();
        auto text = std::find_if(kText.begin(), kText.end(),
                                 [&](const auto& e) { return e.first == a.text; });
        auto on = std::find_if(kFlags.begin(), kFlags.end(),
                               [&](const auto& e) { return e.first == a.text; });
        if (text != kText.end()) {
            std::optional<std::string> v = string(a.text);
            if (!v) {
                skip_line();
                continue;
            }
            d.*(text->second) = std::move(*v);
        } else if (on != kFlags.end()) {
            d.*(on->second) = flag();
        } else if (a.text == "quality") {
            std::optional<int> q = integer("quality");
            if (!q) {
                skip_line();
                continue;
            }
            d.quality = *q;
        } else {
            skip_unsupported("framebuffer", a);
        }
    }
    auto same_name = [&](const render::FramebufferDecl& f) { return f.name == d.name; };
    auto it = std::find_if(c.framebuffers.begin(), c.framebuffers.end(), same_name);
    if (it != c.framebuffers.end())
        *it = std::move(d);
    else
        c.framebuffers.push_back(std::move(d));
}

}  // namespace fbtrace::mi::detail
