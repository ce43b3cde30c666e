// Reference checks after parsing: every name a statement uses exists and is of the right kind.
#include <functional>
#include <map>

#include "renderer/mi/parser_impl.h"

namespace fbtrace::mi::detail {
namespace {

using Kind = render::SceneDesc::Kind;

std::string a_kind(Kind kind) {
    switch (kind) {
        case Kind::kOptions:
            return "an options block";
        case Kind::kInstance:
            return "an instance";
        case Kind::kObject:
            return "an object";
        case Kind::kInstGroup:
            return "an instgroup";
        default:
            return "a " + std::string(kind_name(kind));
    }
}

std::string in_quotes(const std::string& s) {
    return "\"" + s + "\"";
}

}  // namespace

void Parser::resolve_material_refs() {
    std::vector<std::int32_t> resolved(material_refs_.size(), render::Mesh::kInstanceMaterial);
    for (std::size_t k = 0; k < material_refs_.size(); ++k) {
        const MaterialRef& r = material_refs_[k];
        if (const render::SceneDesc::Ref* m =
                scene_.find(resolve(r.name, r.scope, {Kind::kMaterial}), Kind::kMaterial))
            resolved[k] = render::Mesh::kNamedMaterialBase - static_cast<std::int32_t>(m->index);
        else if (r.required)
            diags_.error(r.loc, "polygon material " + in_quotes(r.name) + " is not defined" +
                                    looked_up(r.name, r.scope));
    }
    for (render::Object& o : scene_.objects)
        for (std::int32_t& m : o.mesh.materials)
            if (m <= render::Mesh::kNamedMaterialBase)
                m = resolved[static_cast<std::size_t>(render::Mesh::kNamedMaterialBase - m)];
}

void Parser::validate() {
    for (std::size_t ci = 0; ci < scene_.cameras.size(); ++ci) {
        const render::Camera& c = scene_.cameras[ci];
        if (c.width <= 0 || c.height <= 0)
            diags_.error(c.resolution_loc.line > 0 ? c.resolution_loc : c.loc,
                         "resolution must be positive, found " + std::to_string(c.width) + " " +
                             std::to_string(c.height));
        for (const output::OutputStatement& s : c.outputs)
            if (s.named_shader && !scene_.find(s.shader, Kind::kShader))
                diags_.error(s.loc, "output: shader " + in_quotes(s.shader) + " is not defined" +
                                        looked_up(s.shader, scope_of(Kind::kCamera, ci)));
    }
    for (std::size_t i = 0; i < scene_.instances.size(); ++i)
        check_instance(scene_.instances[i], scope_of(Kind::kInstance, i));
    for (std::size_t gi = 0; gi < scene_.instgroups.size(); ++gi) {
        const render::InstGroup& g = scene_.instgroups[gi];
        for (std::size_t k = 0; k < g.members.size(); ++k) {
            const std::string& m = g.members[k];
            if (scene_.find(m, Kind::kInstance) || scene_.find(m, Kind::kInstGroup)) continue;
            const render::SceneDesc::Ref* any = scene_.find_any(m);
            diags_.error(
                g.member_locs[k],
                "instgroup " + in_quotes(g.name) + ": " + in_quotes(m) +
                    (any ? " is " + a_kind(any->kind) + ", not an instance or instgroup"
                         : " is not defined" + looked_up(m, scope_of(Kind::kInstGroup, gi))));
        }
    }
    for (std::size_t k_mat = 0; k_mat < scene_.materials.size(); ++k_mat) {
        const render::Material& mat = scene_.materials[k_mat];
        for (std::size_t k = 0; k < mat.lights.size(); ++k) {
            const std::string& l = mat.lights[k];
            const render::SceneDesc::Ref* inst = scene_.find(l, Kind::kInstance);
            std::string problem;
            if (inst) {
                const std::string& element = scene_.instances[inst->index].element;
                if (!scene_.find(element, Kind::kLight))
                    problem = " is an instance of " + in_quotes(element) + ", not of a light";
            } else if (const render::SceneDesc::Ref* any = scene_.find_any(l)) {
                problem = " is " + a_kind(any->kind) +
                          (any->kind == Kind::kLight ? ", not an instance of one"
                                                     : ", not an instance of a light");
            } else {
                problem = " is not defined" + looked_up(l, scope_of(Kind::kMaterial, k_mat));
            }
            if (!problem.empty())
                diags_.error(mat.light_locs[k], "material " + in_quotes(mat.name) + ": light " +
                                                    in_quotes(l) + problem);
        }
    }
    for (std::size_t r = 0; r < scene_.renders.size(); ++r)
        check_render(scene_.renders[r], render_scopes_[r]);
    check_cycles();
}

void Parser::check_instance(const render::Instance& inst, const std::string& scope) {
    const std::string what = "instance " + in_quotes(inst.name) + ": ";
    if (!inst.geometry_shader && !inst.element.empty()) {
        std::vector<Kind> kinds;
        for (Kind k : {Kind::kObject, Kind::kLight, Kind::kCamera, Kind::kInstGroup})
            if (scene_.find(inst.element, k)) kinds.push_back(k);
        if (kinds.size() > 1) {
            diags_.error(inst.element_loc, what + in_quotes(inst.element) + " names both " +
                                               a_kind(kinds[0]) + " and " + a_kind(kinds[1]) +
                                               "; the instanced element is ambiguous");
        } else if (kinds.empty()) {
            const render::SceneDesc::Ref* any = scene_.find_any(inst.element);
            diags_.error(inst.element_loc,
                         what + (any ? in_quotes(inst.element) + " is " + a_kind(any->kind) +
                                           ", which cannot be instanced"
                                     : "element " + in_quotes(inst.element) + " is not defined" +
                                           looked_up(inst.element, scope)));
        }
    }
    for (const std::string& m : inst.materials)
        if (!scene_.find(m, Kind::kMaterial))
            diags_.error(inst.material_loc, what + "material " + in_quotes(m) + " is not defined" +
                                                looked_up(m, scope));
}

void Parser::check_render(const render::RenderStatement& r, const std::string& scope) {
    if (!scene_.find(r.root, Kind::kInstGroup) && !scene_.find(r.root, Kind::kInstance)) {
        const render::SceneDesc::Ref* any = scene_.find_any(r.root);
        diags_.error(r.arg_locs[0],
                     "render: " + (any ? in_quotes(r.root) + " is " + a_kind(any->kind) +
                                             ", not an instgroup or instance"
                                       : "root " + in_quotes(r.root) + " is not defined" +
                                             looked_up(r.root, scope)));
    }
    const render::SceneDesc::Ref* cam = scene_.find(r.camera_instance, Kind::kInstance);
    if (cam) {
        const std::string& element = scene_.instances[cam->index].element;
        if (!scene_.find(element, Kind::kCamera))
            diags_.error(r.arg_locs[1], "render: " + in_quotes(r.camera_instance) +
                                            " is an instance of " + in_quotes(element) +
                                            ", not of a camera");
    } else if (const render::SceneDesc::Ref* any = scene_.find_any(r.camera_instance)) {
        diags_.error(r.arg_locs[1],
                     "render: " + in_quotes(r.camera_instance) + " is " + a_kind(any->kind) +
                         (any->kind == Kind::kCamera ? ", not an instance of one"
                                                     : ", not an instance of a camera"));
    } else {
        diags_.error(r.arg_locs[1], "render: camera instance " + in_quotes(r.camera_instance) +
                                        " is not defined" + looked_up(r.camera_instance, scope));
    }
    if (!scene_.find(r.options, Kind::kOptions)) {
        const render::SceneDesc::Ref* any = scene_.find_any(r.options);
        diags_.error(r.arg_locs[2],
                     "render: " + (any ? in_quotes(r.options) + " is " + a_kind(any->kind) +
                                             ", not an options block"
                                       : "options " + in_quotes(r.options) + " is not defined" +
                                             looked_up(r.options, scope)));
    }
}

// An instgroup that holds itself, directly or through instances of instgroups, has no end.
void Parser::check_cycles() {
    enum class State { kNew, kOpen, kDone };
    std::vector<State> state(scene_.instgroups.size(), State::kNew);
    std::vector<std::string> path;
    std::function<void(std::size_t)> visit = [&](std::size_t g) {
        state[g] = State::kOpen;
        path.push_back(in_quotes(scene_.instgroups[g].name));
        for (const std::string& m : scene_.instgroups[g].members) {
            // A member is an instgroup, or an instance that may hold one.
            const render::SceneDesc::Ref* next = scene_.find(m, Kind::kInstGroup);
            std::string via;
            if (!next) {
                const render::SceneDesc::Ref* inst = scene_.find(m, Kind::kInstance);
                if (!inst) continue;
                next = scene_.find(scene_.instances[inst->index].element, Kind::kInstGroup);
                if (!next) continue;
                via = in_quotes(m);
            }
            if (!via.empty()) path.push_back(via);
            const render::InstGroup& target = scene_.instgroups[next->index];
            if (state[next->index] == State::kOpen) {
                std::string cycle;
                for (const std::string& step : path)
                    cycle += step + " -> ";
                diags_.error(target.loc, "instgroup " + in_quotes(target.name) +
                                             " contains itself: " + cycle + in_quotes(target.name));
            } else if (state[next->index] == State::kNew) {
                visit(next->index);
            }
            if (!via.empty()) path.pop_back();
        }
        path.pop_back();
        state[g] = State::kDone;
    };
    for (std::size_t g = 0; g < scene_.instgroups.size(); ++g)
        if (state[g] == State::kNew) visit(g);
}

}  // namespace fbtrace::mi::detail
