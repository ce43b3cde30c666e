// Shader statements resolved against the registry: shader, declared buffers, parameters.
#include "output/shader_call.h"

#include <cmath>
#include <memory>

#include "output/message.h"

namespace fbtrace::output {
namespace {

using Kind = ParamValue::Kind;

// The numbers of a parameter's values (booleans as 0/1), or false if some value is not one.
bool numbers(const std::vector<ParamValue>& values, std::vector<double>& out) {
    for (const ParamValue& v : values) {
        if (v.kind == Kind::kNumber)
            out.push_back(v.number);
        else if (v.kind == Kind::kBool)
            out.push_back(v.boolean ? 1.0 : 0.0);
        else
            return false;
    }
    return true;
}

std::string parameter_list(const FbShaderDesc& d) {
    std::string s;
    for (int32_t i = 0; i < d.param_count; ++i) {
        if (i) s += ", ";
        s += d.params[i].name;
    }
    return s.empty() ? "none" : s;
}

// Checks one scene parameter against its declaration and stores its value into `out`.
bool set_param(const FbShaderDesc& shader, const FbParamDecl& decl, const Param& given,
               FbParam& out, std::string& string_value, Diagnostics& diags) {
    auto wrong = [&](const std::string& expected) {
        diags.error(given.loc, "parameter " + in_quotes(decl.name) + " of output shader " +
                                   in_quotes(shader.name) + " takes " + expected);
        return false;
    };
    std::vector<double> v;
    switch (decl.type) {
        case FB_PARAM_STRING:
            if (given.values.size() != 1 || given.values[0].kind != Kind::kString)
                return wrong("a string");
            string_value = given.values[0].text;
            return true;
        case FB_PARAM_INTEGER_ARRAY: {
            // A list in brackets or the bare values; a reference, not `flat = flat[0].elements`,
            // which frees the elements while it copies them (found by the shader_params fuzz
            // target).
            const bool bracketed = given.values.size() == 1 && given.values[0].kind == Kind::kArray;
            const std::vector<ParamValue>& flat =
                bracketed ? given.values[0].elements : given.values;
            if (!numbers(flat, v) || v.empty()) return wrong("a list of integers");
            if (v.size() > FB_PARAM_MAX_VALUES)
                return wrong("at most " + std::to_string(FB_PARAM_MAX_VALUES) + " integers");
            for (double x : v)
                if (x != std::floor(x) || x < 0 || x > 4294967295.0)
                    return wrong("a list of integers from 0 to 4294967295");
            break;
        }
        case FB_PARAM_BOOLEAN:
            if (!numbers(given.values, v) || v.size() != 1 || (v[0] != 0 && v[0] != 1))
                return wrong("on or off");
            break;
        case FB_PARAM_INTEGER:
            if (!numbers(given.values, v) || v.size() != 1 || v[0] != std::floor(v[0]))
                return wrong("an integer");
            break;
        case FB_PARAM_SCALAR:
            if (!numbers(given.values, v) || v.size() != 1) return wrong("a number");
            break;
        case FB_PARAM_VECTOR:
            if (!numbers(given.values, v) || v.size() != 3) return wrong("a vector (3 numbers)");
            break;
        case FB_PARAM_COLOR:
            if (!numbers(given.values, v) || (v.size() != 3 && v.size() != 4))
                return wrong("a color (3 or 4 numbers)");
            if (v.size() == 3) v.push_back(1.0);
            break;
        default:
            return wrong("a value of an unknown type");
    }
    for (std::size_t i = 0; i < v.size(); ++i)
        out.values[i] = v[i];
    out.count = static_cast<int32_t>(v.size());
    return true;
}

int32_t default_count(const FbParamDecl& d) {
    switch (d.type) {
        case FB_PARAM_COLOR:
            return 4;
        case FB_PARAM_VECTOR:
            return 3;
        case FB_PARAM_INTEGER_ARRAY:
            return d.default_count;
        case FB_PARAM_STRING:
            return 0;
        default:
            return 1;
    }
}

}  // namespace

bool resolve_shader_calls(std::vector<ResolvedStatement>& statements,
                          const ShaderRegistry& registry, const fb::UserBufferDecls& user,
                          bool strict, Diagnostics& diags) {
    const int errors_before = diags.error_count();
    std::vector<ResolvedStatement> kept;
    for (ResolvedStatement& rs : statements) {
        if (rs.statement.kind != StatementKind::kShader) {
            kept.push_back(std::move(rs));
            continue;
        }
        const OutputStatement& st = rs.statement;
        const ShaderEntry* entry = registry.find(st.shader);
        if (!entry) {
            const std::string message = "unknown output shader " + in_quotes(st.shader) +
                                        "; the statement is skipped (see fbtrace --list-shaders)";
            if (strict)
                diags.error(st.loc, message);
            else
                diags.warning(st.loc, message);
            continue;
        }
        const FbShaderDesc& d = *entry->desc;
        auto call = std::make_shared<ShaderCall>();
        call->shader = entry;
        const std::string needs = d.buffers ? d.buffers : "";
        if (!needs.empty()) {
            auto items = parse_type_list(needs, user, st.loc, diags);
            if (!items) {
                diags.note(st.loc, "in the buffer list " + in_quotes(needs) +
                                       " that output shader " + in_quotes(d.name) + " declares");
                continue;
            }
            call->needs = std::move(*items);
        }
        // Every declared parameter, defaults first; then the scene's values over them.
        call->strings.resize(static_cast<std::size_t>(d.param_count));
        call->params.resize(static_cast<std::size_t>(d.param_count));
        for (int32_t i = 0; i < d.param_count; ++i) {
            const FbParamDecl& decl = d.params[i];
            FbParam& p = call->params[static_cast<std::size_t>(i)];
            p.name = decl.name;
            p.type = decl.type;
            for (int k = 0; k < FB_PARAM_MAX_VALUES; ++k)
                p.values[k] = decl.defaults[k];
            p.count = default_count(decl);
            call->strings[static_cast<std::size_t>(i)] =
                decl.default_string ? decl.default_string : "";
        }
        bool ok = true;
        for (const Param& given : st.params) {
            int32_t found = -1;
            for (int32_t i = 0; i < d.param_count; ++i)
                if (given.name == d.params[i].name) found = i;
            if (found < 0 && given.names_framebuffer) continue;  // a target, see Param
            if (found < 0) {
                diags.error(given.loc.line ? given.loc : st.loc,
                            "output shader " + in_quotes(d.name) + " has no parameter " +
                                in_quotes(given.name) + " (parameters: " + parameter_list(d) + ")");
                ok = false;
                continue;
            }
            const auto k = static_cast<std::size_t>(found);
            Param located = given;
            if (!located.loc.line) located.loc = st.loc;
            ok = set_param(d, d.params[found], located, call->params[k], call->strings[k], diags) &&
                 ok;
        }
        if (!ok) continue;
        for (std::size_t i = 0; i < call->params.size(); ++i)
            call->params[i].string = call->strings[i].c_str();
        rs.call = std::move(call);
        kept.push_back(std::move(rs));
    }
    statements = std::move(kept);
    return diags.error_count() == errors_before;
}

}  // namespace fbtrace::output
