// The .mi light, material and instance blocks (SCENE.md "light", "material", "instance").
#include <algorithm>
#include <array>

#include "renderer/mi/parser_impl.h"

namespace fbtrace::mi::detail {
namespace {

using output::Param;
using output::ParamValue;

// The parameters a known shader accepts; `ignored` ones are valid but not modelled.
struct ShaderParams {
    std::string_view shader;
    std::vector<std::string_view> used;
    std::vector<std::string_view> ignored;
};

const ShaderParams* find_shader(std::string_view declaration) {
    static const std::array<ShaderParams, 5> kShaders = {{
        {"mib_light_point", {"color", "shadow", "factor"}, {"atten", "start", "stop"}},
        {"mib_light_spot", {"color", "shadow", "factor", "cone"}, {"atten", "start", "stop"}},
        {"mib_light_infinite", {"color", "shadow", "factor"}, {}},
        {"mib_illum_lambert", {"ambience", "ambient", "diffuse", "lights"}, {"mode"}},
        {"mib_illum_phong",
         {"ambience", "ambient", "diffuse", "specular", "exponent", "lights"},
         {"mode"}},
    }};
    for (const ShaderParams& s : kShaders)
        if (s.shader == declaration) return &s;
    return nullptr;
}

bool listed(const std::vector<std::string_view>& names, std::string_view name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

// "fb0" … "fb7" -> 0 … 7, else -1.
int user_buffer_param(std::string_view name) {
    if (name.size() == 3 && name[0] == 'f' && name[1] == 'b' && name[2] >= '0' && name[2] <= '7')
        return name[2] - '0';
    return -1;
}

// Reads shader parameters into an element, reporting each bad one at its location.
class ParamReader {
  public:
    ParamReader(Diagnostics& diags, std::string owner) : diags_(diags), owner_(std::move(owner)) {}

    std::optional<std::vector<double>> numbers(const Param& p, std::size_t min, std::size_t max,
                                               std::string_view shape) {
        std::optional<std::vector<double>> v = output::numbers_of(p);
        if (!v || v->size() < min || v->size() > max) {
            diags_.error(p.loc,
                         "\"" + p.name + "\" of " + owner_ + " expects " + std::string(shape));
            return std::nullopt;
        }
        return v;
    }
    void color(const Param& p, glm::vec3& out) {
        if (auto v = numbers(p, 3, 4, "a colour (r g b [a])"))
            out = glm::vec3((*v)[0], (*v)[1], (*v)[2]);
    }
    void scalar(const Param& p, float& out) {
        if (auto v = numbers(p, 1, 1, "one number")) out = static_cast<float>((*v)[0]);
    }
    void boolean(const Param& p, bool& out) {
        if (auto v = numbers(p, 1, 1, "on or off")) out = (*v)[0] != 0;
    }

  private:
    Diagnostics& diags_;
    std::string owner_;
};

}  // namespace

// ---- light

void Parser::parse_light(bool incremental) {
    const std::optional<Opened> b =
        open_block(scene_.lights, render::SceneDesc::Kind::kLight, incremental);
    if (!b) return;
    const std::size_t i = b->index;
    if (at(TokenKind::kString) || at(TokenKind::kEquals)) {
        if (std::optional<ShaderCall> call = shader_call(b->name))
            light_shader(scene_.lights[i], std::move(*call));
        else
            skip_line();
    }
    // An area light's `object "o"` is a light keyword.
    while (!block_done("light", b->name, b->loc, {"object"})) {
        std::optional<Token> keyword_token = keyword("light");
        if (!keyword_token) continue;
        const Token& k = *keyword_token;
        render::Light& l = scene_.lights[i];
        if (k.text == "origin" || k.text == "direction") {
            std::optional<glm::vec3> v = vec3(k.text);
            if (!v) {
                skip_line();
                continue;
            }
            if (k.text == "origin") {
                l.origin = *v;
                l.has_origin = true;
            } else {
                if (glm::length(*v) == 0.0f) diags_.error(loc(k), "direction must not be zero");
                l.direction = *v;
                l.has_direction = true;
            }
        } else if (k.text == "spread") {
            std::optional<double> s = number(k.text);
            if (!s) {
                skip_line();
                continue;
            }
            l.spread = static_cast<float>(*s);
            l.has_spread = true;
        } else {
            skip_unsupported("light", k);
        }
    }
    // The type follows the geometry given (SCENE.md); a direction with an origin but no
    // spread is a directional light placed for its shadows, as in mental ray (ours).
    render::Light& l = scene_.lights[i];
    if (l.has_origin && l.has_direction && l.has_spread)
        l.type = render::LightType::kSpot;
    else if (l.has_direction)
        l.type = render::LightType::kInfinite;
    else if (l.has_origin)
        l.type = render::LightType::kPoint;
    else
        l.type = l.shader == "mib_light_infinite" ? render::LightType::kInfinite
                                                  : render::LightType::kPoint;
}

// False (reported) if `= "name"` names no shader statement.
bool Parser::shader_defined(const ShaderCall& call, const std::string& owner) {
    if (call.reference.empty() || !call.declaration.empty()) return true;
    diags_.error(call.loc, owner + ": shader \"" + call.reference + "\" is not defined" +
                               looked_up(call.reference, scope()));
    return false;
}

void Parser::light_shader(render::Light& l, ShaderCall call) {
    const std::string owner = "light \"" + l.name + "\"";
    if (!shader_defined(call, owner)) return;
    l.shader = call.declaration;
    const ShaderParams* known = find_shader(call.declaration);
    if (!known || call.declaration.rfind("mib_light_", 0) != 0) {
        diags_.warn_once("mi:light-shader:" + call.declaration, call.loc,
                         "light shader \"" + call.declaration + "\" is not supported: " + owner +
                             " renders as a white light");
        l.color = glm::vec3(1.0f);
        return;
    }
    ParamReader read(diags_, owner);
    for (const Param& p : call.params) {
        if (p.name == "color") {
            read.color(p, l.color);
        } else if (p.name == "shadow") {
            read.boolean(p, l.shadow);
        } else if (p.name == "factor") {
            read.scalar(p, l.factor);
        } else if (p.name == "cone" && listed(known->used, "cone")) {
            read.scalar(p, l.cone);
        } else if (listed(known->ignored, p.name)) {
            diags_.warn_once(
                "mi:light-param:" + p.name, p.loc,
                "\"" + p.name + "\" of " + call.declaration + " is not supported and is ignored");
        } else {
            diags_.error(p.loc, call.declaration + " has no parameter \"" + p.name + "\"");
        }
    }
}

// ---- material

void Parser::parse_material(bool incremental) {
    const std::optional<Opened> b =
        open_block(scene_.materials, render::SceneDesc::Kind::kMaterial, incremental);
    if (!b) return;
    const std::size_t i = b->index;
    accept_ident("opaque");
    if (at(TokenKind::kString) || at(TokenKind::kEquals)) {
        if (std::optional<ShaderCall> call = shader_call(b->name))
            material_shader(scene_.materials[i], std::move(*call));
        else
            skip_line();
    } else if (!incremental) {
        diags_.warn_once(
            "mi:material-no-shader", b->loc,
            "material \"" + b->name + "\" has no material shader: it renders as grey Lambert");
    }
    // shadow, photon, displace, volume, environment, contour … shaders are not modelled.
    while (!block_done("material", b->name, b->loc, {}))
        if (std::optional<Token> k = keyword("material")) skip_unsupported("material", *k);
}

void Parser::material_shader(render::Material& m, ShaderCall call) {
    const std::string owner = "material \"" + m.name + "\"";
    if (!shader_defined(call, owner)) return;
    m.shader = call.declaration;
    ParamReader read(diags_, owner);
    const ShaderParams* known = find_shader(call.declaration);
    const bool illum = known && call.declaration.rfind("mib_illum_", 0) == 0;
    if (!illum) {
        diags_.warn_once("mi:material-shader:" + call.declaration, call.loc,
                         "material shader \"" + call.declaration + "\" is not supported: " + owner +
                             " renders as grey Lambert");
    } else {
        m.model = call.declaration == "mib_illum_phong" ? render::ShaderModel::kPhong
                                                        : render::ShaderModel::kLambert;
    }
    for (const Param& p : call.params) {
        const int fb = user_buffer_param(p.name);
        if (fb >= 0) {
            if (auto v = read.numbers(p, 1, 4, "1 to 4 numbers"))
                m.fb[static_cast<std::size_t>(fb)].assign(v->begin(), v->end());
            continue;
        }
        if (!illum) continue;
        if (!listed(known->used, p.name)) {
            if (listed(known->ignored, p.name))
                diags_.warn_once("mi:material-param:" + p.name, p.loc,
                                 "\"" + p.name + "\" of " + call.declaration +
                                     " is not supported and is ignored");
            else
                diags_.error(p.loc, call.declaration + " has no parameter \"" + p.name + "\"");
            continue;
        }
        if (p.name == "ambience") {
            read.color(p, m.ambience);
        } else if (p.name == "ambient") {
            read.color(p, m.ambient);
        } else if (p.name == "diffuse") {
            read.color(p, m.diffuse);
        } else if (p.name == "specular") {
            read.color(p, m.specular);
        } else if (p.name == "exponent") {
            read.scalar(p, m.exponent);
        } else if (p.name == "lights") {
            m.has_lights = true;
            const bool list = p.values.size() == 1 && p.values[0].kind == ParamValue::Kind::kArray;
            const std::vector<ParamValue>& items = list ? p.values[0].elements : p.values;
            for (const ParamValue& v : items) {
                if (v.kind != ParamValue::Kind::kString) {
                    diags_.error(p.loc, "\"lights\" of " + owner +
                                            " expects a list of light instance names");
                    break;
                }
                m.lights.push_back(v.text);
                m.light_locs.push_back(p.loc);
            }
        }
    }
}

// ---- instance

void Parser::parse_instance(bool incremental) {
    const std::optional<Opened> b =
        open_block(scene_.instances, render::SceneDesc::Kind::kInstance, incremental);
    if (!b) return;
    const std::size_t i = b->index;
    if (at(TokenKind::kString)) {
        scene_.instances[i].element_loc = here();
        scene_.instances[i].element = take().text;
    } else if (at_ident("geometry")) {
        const Token g = take();
        diags_.warn_once(
            "mi:geometry-shader", loc(g),
            "geometry shaders are not supported: instance \"" + b->name + "\" stays empty");
        scene_.instances[i].geometry_shader = true;
        scene_.instances[i].element_loc = loc(g);
        if (at(TokenKind::kString)) take();
        if (at(TokenKind::kLParen)) skip_group();
    } else if (!incremental) {
        expected("the name of the instanced element", b->name);
        skip_line();
    }
    // `light "exclusive" [ … ]` and `material …` are instance keywords.
    while (!block_done("instance", b->name, b->loc, {"light", "material"})) {
        if (at(TokenKind::kLParen)) {
            diags_.warn_once("mi:instance-params", here(),
                             "instance parameters are not supported and are skipped");
            skip_group();
            continue;
        }
        std::optional<Token> k = keyword("instance");
        if (!k) continue;
        if (!instance_keyword(scene_.instances[i], *k)) skip_line();
    }
}

bool Parser::instance_keyword(render::Instance& inst, const Token& kw) {
    const std::string& k = kw.text;
    if (k == "transform") {
        std::optional<glm::dmat4> m = matrix(k);
        if (!m) return false;
        inst.transform = *m;
        return true;
    }
    if (k == "motion") {
        if (accept_ident("transform")) {
            std::optional<glm::dmat4> m = matrix("motion transform");
            if (!m) return false;
            inst.motion_transform = *m;
        } else if (accept_ident("off")) {
            inst.motion_transform.reset();
        } else {
            skip_unsupported("instance", kw);
        }
        return true;
    }
    if (k == "material") {
        inst.materials.clear();
        inst.material_loc = loc(kw);
        if (at(TokenKind::kLBracket)) {
            inst.material_list = true;
            take();
            while (!at(TokenKind::kRBracket)) {
                if (at(TokenKind::kComma)) {
                    take();
                    continue;
                }
                std::optional<std::string> m = string("material [");
                if (!m) return false;
                inst.materials.push_back(*m);
            }
            take();
            return true;
        }
        inst.material_list = false;
        std::optional<std::string> m = string(k);
        if (!m) return false;
        inst.materials.push_back(*m);
        return true;
    }
    if (k == "tag") {
        std::optional<std::uint32_t> t = label(k);
        if (!t) return false;
        inst.tag = *t;
        return true;
    }
    if (k == "visible") {
        inst.visible = flag();
        return true;
    }
    if (k == "shadow") {
        inst.shadow = flag();
        return true;
    }
    if (k == "trace") {
        inst.trace = flag();
        return true;
    }
    skip_unsupported("instance", kw);
    return true;
}

}  // namespace fbtrace::mi::detail
