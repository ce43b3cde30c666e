// mental ray's `namespace "n" … end namespace`: names defined inside are prefixed with "n::",
// and a name used inside resolves in the innermost namespace first (docs/scene-language.md).
#include "renderer/mi/parser_impl.h"

namespace fbtrace::mi::detail {
namespace {

using Kind = render::SceneDesc::Kind;

constexpr std::string_view kSeparator = "::";

bool qualified_from_root(std::string_view written) {
    return written.find(kSeparator) != std::string_view::npos;
}

}  // namespace

const std::string& Parser::scope() const {
    static const std::string kGlobal;
    return namespaces_.empty() ? kGlobal : namespaces_.back().prefix;
}

// A leading "::" defines the element in the global scope, as mental ray's "::mtl" names it.
std::string Parser::qualified(const std::string& written) const {
    if (written.starts_with(kSeparator)) return written.substr(kSeparator.size());
    return scope() + written;
}

// The names a reference may mean, innermost first: "x" in scope "a::b::" is "a::b::x", "a::x",
// then "x". A name holding "::" is already qualified from the global scope; a leading "::"
// names the global scope itself.
std::vector<std::string> Parser::lookup_names(const std::string& written,
                                              const std::string& scope) const {
    if (written.starts_with(kSeparator)) return {written.substr(kSeparator.size())};
    if (qualified_from_root(written)) return {written};
    std::vector<std::string> names;
    std::string_view prefix = scope;
    for (;;) {
        names.push_back(std::string(prefix) + written);
        if (prefix.empty()) return names;
        prefix.remove_suffix(kSeparator.size());
        const std::size_t last = prefix.rfind(kSeparator);
        prefix = last == std::string_view::npos ? std::string_view()
                                                : prefix.substr(0, last + kSeparator.size());
    }
}

// The innermost name that is an element of one of `kinds`; failing that the innermost name
// of any element (so that the checks can say what it is); failing that the name as written.
std::string Parser::resolve(const std::string& written, const std::string& scope,
                            std::initializer_list<Kind> kinds) const {
    const std::vector<std::string> names = lookup_names(written, scope);
    for (const std::string& n : names)
        for (Kind k : kinds)
            if (scene_.find(n, k)) return n;
    for (const std::string& n : names)
        if (scene_.find_any(n)) return n;
    return written;
}

// What an "is not defined" message adds: where a name was looked up, unless that is just
// the name as written.
std::string Parser::looked_up(const std::string& written, const std::string& scope) const {
    const std::vector<std::string> names = lookup_names(written, scope);
    if (names.size() == 1 && names.front() == written) return {};
    std::string text = " (looked up as ";
    for (std::size_t i = 0; i < names.size(); ++i)
        text += (i ? ", \"" : "\"") + names[i] + "\"";
    return text + ")";
}

const std::string& Parser::scope_of(Kind kind, std::size_t index) const {
    static const std::string kGlobal;
    const std::vector<std::string>& scopes = element_scopes_[static_cast<std::size_t>(kind)];
    return index < scopes.size() ? scopes[index] : kGlobal;
}

void Parser::parse_namespace() {
    const Token kw = take();
    std::optional<std::string> ns = name("namespace");
    if (!ns) return skip_line();
    if (ns->empty() || ns->starts_with(kSeparator) || ns->ends_with(kSeparator))
        diags_.error(loc(kw), "namespace name \"" + *ns +
                                  "\" must not be empty or begin or end with \"::\"");
    // Opening a namespace again reopens it: the prefix is all there is to it. A bad name
    // still opens one, so that its `end namespace` closes it.
    namespaces_.push_back({scope() + *ns + std::string(kSeparator), loc(kw)});
}

void Parser::end_namespace(const Token& end) {
    take();  // namespace
    if (namespaces_.empty()) {
        diags_.error(loc(end), "\"end namespace\" without an open namespace");
        return;
    }
    namespaces_.pop_back();
}

void Parser::report_open_namespaces() {
    for (auto n = namespaces_.rbegin(); n != namespaces_.rend(); ++n)
        diags_.error(here(), "missing \"end namespace\" for namespace \"" +
                                 n->prefix.substr(0, n->prefix.size() - kSeparator.size()) +
                                 "\" opened at " + to_string(n->loc));
    namespaces_.clear();
}

// Rewrites every reference the scene holds to the qualified name it resolves to. A name that
// resolves to nothing stays as written, for the checks to report with looked_up().
void Parser::resolve_names() {
    for (std::size_t i = 0; i < scene_.instances.size(); ++i) {
        render::Instance& inst = scene_.instances[i];
        const std::string& s = scope_of(Kind::kInstance, i);
        if (!inst.geometry_shader && !inst.element.empty())
            inst.element = resolve(inst.element, s,
                                   {Kind::kObject, Kind::kLight, Kind::kCamera, Kind::kInstGroup});
        for (std::string& m : inst.materials)
            m = resolve(m, s, {Kind::kMaterial});
    }
    for (std::size_t g = 0; g < scene_.instgroups.size(); ++g)
        for (std::string& m : scene_.instgroups[g].members)
            m = resolve(m, scope_of(Kind::kInstGroup, g), {Kind::kInstance, Kind::kInstGroup});
    for (std::size_t m = 0; m < scene_.materials.size(); ++m)
        for (std::string& l : scene_.materials[m].lights)
            l = resolve(l, scope_of(Kind::kMaterial, m), {Kind::kInstance});
    for (std::size_t c = 0; c < scene_.cameras.size(); ++c)
        for (output::OutputStatement& st : scene_.cameras[c].outputs)
            if (st.named_shader)
                st.shader = resolve(st.shader, scope_of(Kind::kCamera, c), {Kind::kShader});
    for (std::size_t r = 0; r < scene_.renders.size(); ++r) {
        render::RenderStatement& rs = scene_.renders[r];
        const std::string& s = render_scopes_[r];
        rs.root = resolve(rs.root, s, {Kind::kInstGroup, Kind::kInstance});
        rs.camera_instance = resolve(rs.camera_instance, s, {Kind::kInstance});
        rs.options = resolve(rs.options, s, {Kind::kOptions});
    }
}

}  // namespace fbtrace::mi::detail
