// The .mi parser: token helpers, skipping in sync, parameter lists, top-level statements.
#include "renderer/mi/parser.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>

#include "renderer/confine.h"
#include "renderer/mi/parser_impl.h"
#include "renderer/text_file.h"

namespace fbtrace::mi {
namespace detail {
namespace {

using render::SceneDesc;

bool is_open(TokenKind k) {
    return k == TokenKind::kLParen || k == TokenKind::kLBracket || k == TokenKind::kLBrace;
}
bool is_close(TokenKind k) {
    return k == TokenKind::kRParen || k == TokenKind::kRBracket || k == TokenKind::kRBrace;
}

template <std::size_t N>
bool contains(const std::array<std::string_view, N>& list, std::string_view word) {
    return std::find(list.begin(), list.end(), word) != list.end();
}

// Keywords that only start top-level statements: a block that meets one lost its `end`.
constexpr std::array<std::string_view, 13> kStatementStarts = {
    "options", "camera", "light", "material", "object",      "instance", "instgroup",
    "shader",  "render", "link",  "declare",  "incremental", "namespace"};

// Top-level statements that are read past: they carry nothing fbtrace models.
constexpr std::array<std::string_view, 14> kSkippedStatements = {
    "data",   "lightprofile", "gui", "delete", "registry", "userdata", "echo",
    "system", "memory",       "set", "touch",  "debug",    "assembly", "phenomenon"};

// The words that may begin a texture statement: [local] [filter [s]] [writable] color texture.
constexpr std::array<std::string_view, 7> kTextureWords = {"local",  "filter", "writable", "color",
                                                           "scalar", "vector", "texture"};

// Every keyword that starts a top-level statement; skipping an unknown one stops at these.
bool is_statement_keyword(std::string_view w) {
    return contains(kStatementStarts, w) || contains(kSkippedStatements, w) ||
           contains(kTextureWords, w) || w == "min" || w == "max" || w == "verbose";
}

}  // namespace

bool starts_statement(std::string_view word) {
    return contains(kStatementStarts, word);
}

std::string_view kind_name(SceneDesc::Kind kind) {
    switch (kind) {
        case SceneDesc::Kind::kOptions:
            return "options";
        case SceneDesc::Kind::kCamera:
            return "camera";
        case SceneDesc::Kind::kLight:
            return "light";
        case SceneDesc::Kind::kMaterial:
            return "material";
        case SceneDesc::Kind::kObject:
            return "object";
        case SceneDesc::Kind::kInstance:
            return "instance";
        case SceneDesc::Kind::kInstGroup:
            return "instgroup";
        case SceneDesc::Kind::kShader:
            return "shader";
    }
    return "element";
}

std::string format_number(double v) {
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

Parser::Parser(const ParseOptions& options, Diagnostics& diags)
    : diags_(diags),
      lexer_(
          LexerOptions{options.include_path,
                       options.limits.max_include_depth,
                       options.limits.lowered(std::to_string(render::Limits{}.max_include_depth)),
                       {},
                       options.include_files},
          diags),
      options_(options) {}

std::optional<render::SceneDesc> Parser::parse(std::string text, std::string name,
                                               std::filesystem::path dir,
                                               std::filesystem::path canonical) {
    const int errors_before = diags_.error_count();
    if (options_.confine) {
        roots_ = render::read_roots(dir, options_.include_path);
        lexer_.confine(roots_);
    }
    lexer_.start(std::move(text), std::move(name), std::move(dir), std::move(canonical));
    while (!at(TokenKind::kEnd))
        statement();
    report_open_namespaces();
    resolve_names();
    resolve_material_refs();
    validate();
    if (diags_.error_count() > errors_before) return std::nullopt;
    return std::move(scene_);
}

// ---- tokens

const Token& Parser::peek(std::size_t ahead) {
    while (ahead_.size() <= ahead)
        ahead_.push_back(lexer_.next());
    return ahead_[ahead];
}

Token Parser::take() {
    peek();
    Token t = std::move(ahead_.front());
    ahead_.pop_front();
    if (t.kind != TokenKind::kEnd) {
        last_file_ = t.file;
        last_line_ = t.end_line;
    }
    if (is_open(t.kind)) ++depth_;
    if (is_close(t.kind) && depth_ > 0) --depth_;
    return t;
}

void Parser::read_numbers(std::vector<double>& out) {
    if (!ahead_.empty()) return;  // tokens already lexed come first
    std::uint32_t file = 0;
    int line = 0;
    if (lexer_.numbers(out, file, line) == 0) return;
    last_file_ = file;
    last_line_ = line;
}

bool Parser::at(TokenKind kind, std::size_t ahead) {
    return peek(ahead).kind == kind;
}

bool Parser::at_ident(std::string_view word, std::size_t ahead) {
    const Token& t = peek(ahead);
    return t.kind == TokenKind::kIdent && t.text == word;
}

bool Parser::accept_ident(std::string_view word) {
    if (!at_ident(word)) return false;
    take();
    return true;
}

bool Parser::same_line(const Token& t) const {
    return t.kind != TokenKind::kEnd && t.file == last_file_ && t.line == last_line_;
}

// ---- expectations

void Parser::expected(std::string_view what, std::string_view after) {
    diags_.error(here(), "expected " + std::string(what) + " after \"" + std::string(after) +
                             "\", found " + describe(peek()));
}

std::optional<double> Parser::number(std::string_view after) {
    if (at(TokenKind::kNumber)) return take().number;
    expected("a number", after);
    return std::nullopt;
}

std::optional<int> Parser::integer(std::string_view after) {
    if (!at(TokenKind::kNumber)) {
        expected("a number", after);
        return std::nullopt;
    }
    const double v = peek().number;
    if (v == std::floor(v) && std::abs(v) <= std::numeric_limits<int>::max()) {
        take();
        return static_cast<int>(v);
    }
    expected("an integer", after);
    return std::nullopt;
}

std::optional<std::uint32_t> Parser::label(std::string_view after) {
    if (at(TokenKind::kNumber)) {
        const double v = peek().number;
        if (v == std::floor(v) && v >= 0 && v <= std::numeric_limits<std::uint32_t>::max()) {
            take();
            return static_cast<std::uint32_t>(v);
        }
    }
    expected("an integer from 0 to 4294967295", after);
    return std::nullopt;
}

std::optional<std::string> Parser::string(std::string_view after) {
    if (at(TokenKind::kString)) return take().text;
    expected("a string", after);
    return std::nullopt;
}

std::optional<std::string> Parser::name(std::string_view after) {
    if (at(TokenKind::kString) || at(TokenKind::kIdent)) return take().text;
    expected("a name", after);
    return std::nullopt;
}

std::optional<std::string> Parser::word(std::string_view after) {
    if (at(TokenKind::kIdent)) return take().text;
    expected("a keyword", after);
    return std::nullopt;
}

bool Parser::numbers(std::string_view after, std::span<double> out) {
    for (double& v : out) {
        std::optional<double> n = number(after);
        if (!n) return false;
        v = *n;
    }
    return true;
}

std::optional<glm::vec3> Parser::vec3(std::string_view after) {
    std::array<double, 3> v{};
    if (!numbers(after, v)) return std::nullopt;
    return glm::vec3(v[0], v[1], v[2]);
}

std::optional<glm::dmat4> Parser::matrix(std::string_view after) {
    std::array<double, 16> v{};
    if (!numbers(after, v)) return std::nullopt;
    // The file's rows (row vectors, translation in the fourth) become glm's columns.
    glm::dmat4 m(1.0);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            m[r][c] = v[static_cast<std::size_t>(r * 4 + c)];
    return m;
}

// A switch keyword's optional value: on|off|true|false, or a number on the same line
// (exporters write `shadow 3`); nothing means on.
bool Parser::flag() {
    if (at_ident("on") || at_ident("true")) {
        take();
        return true;
    }
    if (at_ident("off") || at_ident("false")) {
        take();
        return false;
    }
    if (at(TokenKind::kNumber) && same_line(peek())) return take().number != 0;
    return true;
}

// ---- skipping in sync

// The rest of the line of the last token, with any group opened on it; stops before `end`.
void Parser::skip_line() {
    const int base = depth_;
    for (;;) {
        const Token& t = peek();
        if (t.kind == TokenKind::kEnd) return;
        if (depth_ <= base) {
            if (!same_line(t) || is_close(t.kind)) return;
            if (t.kind == TokenKind::kIdent && t.text == "end") return;
        }
        take();
    }
}

void Parser::skip_group() {
    const int base = depth_;
    const Token open = take();
    skip_to_depth(base);
    if (depth_ > base)
        diags_.error(loc(open), "missing the closing bracket of this \"" + open.text + "\"");
}

void Parser::skip_to_depth(int depth) {
    while (depth_ > depth && !at(TokenKind::kEnd))
        take();
}

void Parser::skip_block(std::string_view kind, const SourceLoc& opened) {
    for (;;) {
        if (at(TokenKind::kEnd)) {
            diags_.error(here(), "missing \"end " + std::string(kind) + "\" for the " +
                                     std::string(kind) + " opened at " + to_string(opened));
            return;
        }
        if (at_ident("end") && at_ident(kind, 1)) {
            take();
            take();
            return;
        }
        take();
    }
}

void Parser::skip_statement(std::string_view keyword) {
    const int base = depth_;
    for (;;) {
        const Token& t = peek();
        if (t.kind == TokenKind::kEnd) return;
        if (depth_ <= base && t.kind == TokenKind::kIdent) {
            if (t.text == "end" && !keyword.empty() && at_ident(keyword, 1)) {
                take();
                take();
                return;
            }
            // A skipped statement never swallows the end of the namespace around it.
            if (t.text == "end" && at_ident("namespace", 1)) return;
            if (is_statement_keyword(t.text)) return;
        }
        take();
    }
}

void Parser::skip_unsupported(std::string_view block, const Token& keyword) {
    diags_.warn_once("mi:" + std::string(block) + ":" + keyword.text, loc(keyword),
                     "\"" + keyword.text + "\" in " + std::string(block) +
                         " blocks is not supported and is skipped");
    skip_line();
}

bool Parser::block_done(std::string_view kind, const std::string& name, const SourceLoc& opened,
                        std::initializer_list<std::string_view> own) {
    auto missing = [&] {
        return "missing \"end " + std::string(kind) + "\" for " + std::string(kind) + " \"" + name +
               "\" opened at " + to_string(opened);
    };
    const Token& t = peek();
    if (t.kind == TokenKind::kEnd) {
        diags_.error(loc(t), missing());
        return true;
    }
    if (t.kind != TokenKind::kIdent) return false;
    if (t.text == "end" && at_ident("namespace", 1)) {  // left for the namespace to close
        diags_.error(loc(t), missing());
        return true;
    }
    if (t.text == "end") {
        const Token end = take();
        if (at_ident(kind)) {
            take();
            return true;
        }
        diags_.error(loc(end), "expected \"end " + std::string(kind) + "\" to close " +
                                   std::string(kind) + " \"" + name + "\" opened at " +
                                   to_string(opened) + ", found \"end\" " + describe(peek()));
        if (at(TokenKind::kIdent)) take();
        return true;
    }
    if (starts_statement(t.text) && std::find(own.begin(), own.end(), t.text) == own.end()) {
        diags_.error(loc(t), missing());
        return true;
    }
    return false;
}

// The next keyword of a block, taken; anything else is reported and skipped (nullopt).
std::optional<Token> Parser::keyword(std::string_view kind) {
    if (at(TokenKind::kIdent)) return take();
    const bool vowel = std::string_view("aeiou").find(kind[0]) != std::string_view::npos;
    diags_.error(here(), std::string("expected ") + (vowel ? "an " : "a ") + std::string(kind) +
                             " keyword or \"end " + std::string(kind) + "\", found " +
                             describe(peek()));
    take();
    skip_line();
    return std::nullopt;
}

// ---- parameter lists

std::optional<std::vector<output::Param>> Parser::param_list() {
    std::vector<output::Param> params;
    const int base = depth_;
    take();  // (
    if (!fields(TokenKind::kRParen, params)) {
        skip_to_depth(base);
        return std::nullopt;
    }
    return params;
}

// Fields up to and including `close`: "name" value…, "name" value…
bool Parser::fields(TokenKind close, std::vector<output::Param>& out) {
    for (;;) {
        if (at(close)) {
            take();
            return true;
        }
        if (!at(TokenKind::kString) && !at(TokenKind::kIdent)) {
            diags_.error(here(), "expected a parameter name, found " + describe(peek()));
            return false;
        }
        output::Param p;
        p.loc = here();
        p.name = take().text;
        while (!at(TokenKind::kComma) && !at(close)) {
            output::ParamValue v;
            if (!value(v)) return false;
            p.values.push_back(std::move(v));
        }
        out.push_back(std::move(p));
        if (at(TokenKind::kComma)) take();
    }
}

bool Parser::value(output::ParamValue& out) {
    using Kind = output::ParamValue::Kind;
    const Token& t = peek();
    switch (t.kind) {
        case TokenKind::kNumber:
            out.kind = Kind::kNumber;
            out.number = take().number;
            return true;
        case TokenKind::kString:
            out.kind = Kind::kString;
            out.text = take().text;
            return true;
        case TokenKind::kIdent:
            if (t.text == "on" || t.text == "true" || t.text == "off" || t.text == "false") {
                out.kind = Kind::kBool;
                out.boolean = t.text == "on" || t.text == "true";
                take();
                return true;
            }
            break;
        case TokenKind::kEquals: {
            take();
            out.kind = accept_ident("interface") ? Kind::kInterfaceRef : Kind::kShaderRef;
            std::optional<std::string> ref = string("=");
            if (!ref) return false;
            out.text = std::move(*ref);
            return true;
        }
        case TokenKind::kLBracket: {
            // Elements are separated by commas; one with several values (a colour, say)
            // becomes a nested array of them.
            out.kind = Kind::kArray;
            take();
            for (;;) {
                if (at(TokenKind::kRBracket)) {
                    take();
                    return true;
                }
                output::ParamValue element;
                element.kind = Kind::kArray;
                while (!at(TokenKind::kComma) && !at(TokenKind::kRBracket)) {
                    output::ParamValue v;
                    if (!value(v)) return false;
                    element.elements.push_back(std::move(v));
                }
                if (element.elements.size() == 1) {
                    output::ParamValue single = std::move(element.elements.front());
                    element = std::move(single);
                }
                if (!element.elements.empty() || element.kind != Kind::kArray)
                    out.elements.push_back(std::move(element));
                if (at(TokenKind::kComma)) take();
            }
        }
        case TokenKind::kLBrace:
            out.kind = Kind::kStruct;
            take();
            return fields(TokenKind::kRBrace, out.fields);
        default:
            break;
    }
    diags_.error(loc(t), "unexpected " + describe(t) + " in a parameter list");
    return false;
}

// `"declaration" ( params )` or `= "named_shader"`; nullopt (nothing reported) if neither
// starts here, or after an error inside.
std::optional<ShaderCall> Parser::shader_call(std::string_view after) {
    ShaderCall call;
    call.loc = here();
    if (at(TokenKind::kString)) {
        call.declaration = take().text;
        if (!at(TokenKind::kLParen)) {
            expected("\"(\"", call.declaration);
            return std::nullopt;
        }
        std::optional<std::vector<output::Param>> params = param_list();
        if (!params) return std::nullopt;
        call.params = std::move(*params);
        return call;
    }
    if (!at(TokenKind::kEquals)) return std::nullopt;
    take();
    std::optional<std::string> ref = string(after);
    if (!ref) return std::nullopt;
    call.reference = *ref;
    // Shaders are defined before use, so the name resolves here, in the current namespace.
    if (const SceneDesc::Ref* r = scene_.find(resolve(*ref, scope(), {SceneDesc::Kind::kShader}),
                                              SceneDesc::Kind::kShader)) {
        call.declaration = scene_.shaders[r->index].declaration;
        call.params = scene_.shaders[r->index].params;
    }
    // Further shaders of a shader list (= "a" = "b") are not modelled.
    while (at(TokenKind::kEquals) && at(TokenKind::kString, 1)) {
        diags_.warn_once("mi:shader-list", here(),
                         "shader lists are not supported: only the first shader is used");
        take();
        take();
    }
    return call;
}

// ---- top level

void Parser::statement() {
    const Token& t = peek();
    if (t.kind != TokenKind::kIdent) {
        diags_.error(loc(t), "expected a statement keyword, found " + describe(t));
        take();
        skip_statement("");
        return;
    }
    bool incremental = false;
    if (t.text == "incremental") {
        take();
        if (!at(TokenKind::kIdent)) {
            expected("an element keyword", "incremental");
            skip_statement("");
            return;
        }
        incremental = true;
    }
    const std::string kw = peek().text;
    if (kw == "options") return parse_options(incremental);
    if (kw == "camera") return parse_camera(incremental);
    if (kw == "light") return parse_light(incremental);
    if (kw == "material") return parse_material(incremental);
    if (kw == "object") return parse_object(incremental);
    if (kw == "instance") return parse_instance(incremental);
    if (kw == "instgroup") return parse_instgroup(incremental);
    if (kw == "shader") return parse_shader(incremental);
    if (kw == "link" && !incremental) return parse_link();
    if (kw == "render" && !incremental) return parse_render();
    if (kw == "namespace" && !incremental) return parse_namespace();
    if (kw == "end" && at_ident("namespace", 1)) return end_namespace(take());

    const Token first = take();
    if (kw == "declare") {
        diags_.warn_once("mi:declare", loc(first),
                         "declarations (\"declare … end declare\") are not needed and are "
                         "skipped");
        skip_block("declare", loc(first));
    } else if ((kw == "min" || kw == "max") && at_ident("version")) {
        take();
        string("version");
    } else if (kw == "verbose") {
        if ((at(TokenKind::kIdent) || at(TokenKind::kNumber)) && same_line(peek())) take();
    } else if (kw == "end") {
        const std::string what = at(TokenKind::kIdent) ? take().text : std::string();
        diags_.error(loc(first), "\"end " + what + "\" outside of any block");
    } else if (contains(kTextureWords, kw)) {
        diags_.warn_once("mi:texture", loc(first),
                         "texture statements are not supported and are skipped");
        while (at(TokenKind::kIdent) && contains(kTextureWords, peek().text) &&
               !at_ident("texture")) {
            take();
            if (at(TokenKind::kNumber)) take();  // filter scale
        }
        accept_ident("texture");
        skip_statement("texture");
    } else if (contains(kSkippedStatements, kw)) {
        diags_.warn_once("mi:" + kw, loc(first),
                         "\"" + kw + "\" statements are not supported and are skipped");
        skip_statement(kw);
    } else {
        diags_.warn_once("mi:unknown:" + kw, loc(first),
                         "unknown statement \"" + std::string(incremental ? "incremental " : "") +
                             kw + "\" skipped");
        skip_statement(kw);
    }
}

void Parser::parse_link() {
    const Token kw = take();
    std::optional<std::string> path = string("link");
    if (!path) return skip_line();
    scene_.links.push_back({*path, loc(kw)});
}

void Parser::parse_shader(bool incremental) {
    named_shader(take(), incremental);
}

std::optional<std::string> Parser::named_shader(const Token& kw, bool incremental) {
    std::optional<std::string> shader_name = name("shader");
    if (!shader_name) {
        skip_statement("");
        return std::nullopt;
    }
    const SourceLoc where = loc(kw);
    std::optional<std::string> declaration = string(*shader_name);
    if (!declaration) {
        skip_statement("");
        return std::nullopt;
    }
    if (!at(TokenKind::kLParen)) {
        expected("\"(\"", *declaration);
        skip_statement("");
        return std::nullopt;
    }
    std::optional<std::vector<output::Param>> params = param_list();
    if (!params) return std::nullopt;
    const std::size_t i =
        define(scene_.shaders, SceneDesc::Kind::kShader, *shader_name, where, incremental);
    render::NamedShader& s = scene_.shaders[i];
    s.declaration = std::move(*declaration);
    s.params = std::move(*params);
    return shader_name;
}

void Parser::parse_render() {
    const Token kw = take();
    render::RenderStatement r;
    r.loc = loc(kw);
    std::string* args[3] = {&r.root, &r.camera_instance, &r.options};
    for (int i = 0; i < 3; ++i) {
        r.arg_locs[static_cast<std::size_t>(i)] = here();
        std::optional<std::string> n = name("render");
        if (!n) return skip_line();
        *args[i] = std::move(*n);
    }
    scene_.renders.push_back(std::move(r));
    render_scopes_.push_back(scope());
}

void Parser::parse_instgroup(bool incremental) {
    const std::optional<Opened> b =
        open_block(scene_.instgroups, SceneDesc::Kind::kInstGroup, incremental);
    if (!b) return;
    const std::size_t i = b->index;
    scene_.instgroups[i].members.clear();
    scene_.instgroups[i].member_locs.clear();
    while (!block_done("instgroup", b->name, b->loc, {})) {
        if (at(TokenKind::kString)) {
            render::InstGroup& g = scene_.instgroups[i];
            g.member_locs.push_back(here());
            g.members.push_back(take().text);
        } else if (at(TokenKind::kComma)) {
            take();
        } else if (at(TokenKind::kIdent)) {
            skip_unsupported("instgroup", take());
        } else {
            diags_.error(here(), "expected an instance name or \"end instgroup\", found " +
                                     describe(peek()));
            take();
            skip_line();
        }
    }
}

}  // namespace detail

std::optional<render::SceneDesc> parse_scene_file(const std::filesystem::path& path,
                                                  const ParseOptions& options, Diagnostics& diags) {
    std::string reason;
    std::optional<std::string> text = render::read_text_file(path, reason);
    if (!text) {
        diags.error(SourceLoc{path.string()}, "cannot read scene file: " + reason);
        return std::nullopt;
    }
    std::error_code ec;
    std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
    if (ec) canonical = path;
    detail::Parser parser(options, diags);
    std::optional<render::SceneDesc> scene =
        parser.parse(std::move(*text), path.string(), path.parent_path(), canonical);
    if (scene) scene->path = path;
    return scene;
}

std::optional<render::SceneDesc> parse_scene_text(std::string_view text, const std::string& name,
                                                  const std::filesystem::path& base_dir,
                                                  const ParseOptions& options, Diagnostics& diags) {
    const std::filesystem::path file = base_dir / std::filesystem::path(name).filename();
    std::error_code ec;
    std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
    if (ec) canonical = file;
    detail::Parser parser(options, diags);
    std::optional<render::SceneDesc> scene =
        parser.parse(std::string(text), name, base_dir, canonical);
    if (scene) scene->path = file;
    return scene;
}

}  // namespace fbtrace::mi
