// The .mi object block: flags, `group` polygons, `trilist` triangles and OBJ `file` meshes.
#include <algorithm>
#include <cmath>
#include <limits>

#include "renderer/mi/parser_impl.h"
#include "renderer/obj_loader.h"
#include "renderer/triangulate.h"

namespace fbtrace::mi::detail {
namespace {

// One `v` line: indices into the group's vector pool (-1 = not given).
struct GroupVertex {
    std::uint32_t p = 0;
    int n = -1;
    int t = -1;
    int m = -1;
};

// One component of a trilist vertex line, in the order the header names them.
struct TrilistPart {
    std::string name;   // p n d d2 b m t u
    int size = 0;       // numbers per vertex (documented meaning of `b count`)
    int first_dim = 0;  // t: the dimension of the first texture space
};

}  // namespace

void Parser::parse_object(bool incremental) {
    const std::optional<Opened> b =
        open_block(scene_.objects, render::SceneDesc::Kind::kObject, incremental);
    if (!b) return;
    const std::size_t i = b->index;
    if (incremental) {
        // An incremental object brings its whole geometry again.
        scene_.objects[i] = render::Object{};
        scene_.objects[i].name = b->name;
        scene_.objects[i].loc = b->loc;
    }
    while (!block_done("object", b->name, b->loc, {})) {
        std::optional<Token> keyword_token = keyword("object");
        if (!keyword_token) continue;
        const Token& k = *keyword_token;
        render::Object& o = scene_.objects[i];
        bool ok = true;
        render::Mesh piece;
        if (k.text == "visible") {
            o.visible = flag();
        } else if (k.text == "shadow") {
            o.shadow = flag();
        } else if (k.text == "trace") {
            o.trace = flag();
        } else if (k.text == "tagged") {
            o.tagged = flag();
        } else if (k.text == "tag") {
            std::optional<std::uint32_t> t = label("tag");
            ok = t.has_value();
            if (ok) o.tag = *t;
        } else if (k.text == "face" && at_ident("both")) {
            take();  // the renderer shades both faces
        } else if (k.text == "data" && (at(TokenKind::kString) || at_ident("null"))) {
            take();
        } else if (k.text == "group") {
            if (group(o, k, piece)) append_mesh(o, std::move(piece), loc(k));
        } else if (k.text == "trilist") {
            if (trilist(o, k, piece)) append_mesh(o, std::move(piece), loc(k));
        } else if (k.text == "file") {
            if (obj_file(k, piece)) append_mesh(o, std::move(piece), loc(k));
        } else {
            skip_unsupported("object", k);
        }
        if (!ok) skip_line();
    }
}

// `group … end group`: the vector pool, `v` lines, then polygons. False after an error.
bool Parser::group(render::Object& o, const Token& kw, render::Mesh& mesh) {
    if (at(TokenKind::kString)) take();  // a group name
    if (accept_ident("merge") && at(TokenKind::kNumber)) take();

    // The vector pool: every number before the first `v`, read as x y z triples.
    std::vector<glm::vec3> pool;
    std::vector<double> numbers;
    const SourceLoc pool_at = here();
    while (at(TokenKind::kNumber))
        numbers.push_back(take().number);
    bool ok = true;
    if (numbers.size() % 3 != 0) {
        diags_.error(pool_at, "the vector list of a group needs x y z triples, found " +
                                  std::to_string(numbers.size()) + " numbers");
        ok = false;
    }
    for (std::size_t k = 0; k + 2 < numbers.size(); k += 3)
        pool.emplace_back(numbers[k], numbers[k + 1], numbers[k + 2]);

    // A pool index, checked where it stands; -1 after an error.
    auto pool_index = [&](std::string_view after) {
        const SourceLoc where = here();
        std::optional<int> v = integer(after);
        if (!v) return -1;
        if (*v < 0 || static_cast<std::size_t>(*v) >= pool.size()) {
            diags_.error(where, "vector " + std::to_string(*v) + " does not exist (the group has " +
                                    std::to_string(pool.size()) + " vectors)");
            return -1;
        }
        return *v;
    };

    // v i [n i] [d i] [t i [j k]]* [m i]* [u i]* [b i]*
    std::vector<GroupVertex> vertices;
    while (at_ident("v")) {
        take();
        GroupVertex gv;
        const int p = pool_index("v");
        if (p < 0) {
            ok = false;
            skip_line();
            continue;
        }
        gv.p = static_cast<std::uint32_t>(p);
        while (at_ident("n") || at_ident("t") || at_ident("m") || at_ident("d") || at_ident("u") ||
               at_ident("b")) {
            const Token what = take();
            const int index = pool_index(what.text);
            if (index < 0) {
                ok = false;
                break;
            }
            if (what.text == "n") gv.n = index;
            // The first texture and motion vectors are the ones rendered.
            if (what.text == "t" && gv.t < 0) gv.t = index;
            if (what.text == "m" && gv.m < 0) gv.m = index;
            // t i j k: the bump basis vectors j and k of that texture vector.
            if (what.text == "t" && at(TokenKind::kNumber) &&
                (pool_index("t") < 0 || pool_index("t") < 0)) {
                ok = false;
                break;
            }
        }
        vertices.push_back(gv);
    }

    auto count_if = [&](auto pred) {
        return std::count_if(vertices.begin(), vertices.end(), pred);
    };
    const auto normals = count_if([](const GroupVertex& v) { return v.n >= 0; });
    const auto uvs = count_if([](const GroupVertex& v) { return v.t >= 0; });
    const auto motions = count_if([](const GroupVertex& v) { return v.m >= 0; });
    const auto total = static_cast<std::ptrdiff_t>(vertices.size());
    if (normals > 0 && normals < total)
        diags_.warn_once("mi:mixed-normals", loc(kw),
                         "object \"" + o.name +
                             "\": some vertices have normals and some do not; normals are "
                             "ignored");
    if (uvs > 0 && uvs < total)
        diags_.warn_once("mi:mixed-uvs", loc(kw),
                         "object \"" + o.name +
                             "\": some vertices have texture vectors and some do not; the "
                             "missing ones are (0, 0)");
    const auto vector_at = [&](int k) {
        return k >= 0 ? pool[static_cast<std::size_t>(k)] : glm::vec3(0.0f);
    };
    for (const GroupVertex& v : vertices) {
        mesh.positions.push_back(pool[v.p]);
        if (normals == total) mesh.normals.push_back(vector_at(v.n));
        if (uvs > 0) mesh.uvs.emplace_back(vector_at(v.t));
        if (motions > 0) mesh.motion.push_back(vector_at(v.m));
    }

    for (;;) {
        if (at_ident("c") || at_ident("cp") || at_ident("p")) {
            const Token k = take();
            if (!polygon(o, k, vertices.size(), mesh)) ok = false;
        } else if (at_ident("end") && at_ident("group", 1)) {
            take();
            take();
            return ok;
        } else if (at(TokenKind::kEnd) || at_ident("end")) {
            diags_.error(here(), "missing \"end group\" for the group of object \"" + o.name +
                                     "\" opened at " + to_string(loc(kw)));
            return false;
        } else {
            diags_.error(here(), "expected a polygon (c, cp or p) or \"end group\", found " +
                                     describe(peek()));
            take();
            skip_line();
            ok = false;
        }
    }
}

// `c|cp|p [material] v0 v1 v2 … [hole v…]*`: indices refer to the group's `v` lines.
bool Parser::polygon(render::Object& o, const Token& kw, std::size_t vertex_count,
                     render::Mesh& mesh) {
    std::int32_t material = render::Mesh::kInstanceMaterial;
    if (o.tagged) {
        // The material label: an index into the instance's material list.
        std::optional<std::uint32_t> l = label(kw.text);
        if (!l) return false;
        if (*l > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max())) {
            diags_.error(loc(kw), "material label " + std::to_string(*l) + " is too large");
            return false;
        }
        material = static_cast<std::int32_t>(*l);
    } else if (at(TokenKind::kString)) {
        const SourceLoc where = here();
        material = material_ref(take().text, where, true);
    }
    bool ok = true;
    auto read_indices = [&](std::vector<std::uint32_t>& out) {
        while (at(TokenKind::kNumber)) {
            const SourceLoc where = here();
            std::optional<int> v = integer(kw.text);
            if (!v) {
                ok = false;
                return;
            }
            if (*v < 0 || static_cast<std::size_t>(*v) >= vertex_count) {
                diags_.error(where, "vertex " + std::to_string(*v) +
                                        " does not exist (the group has " +
                                        std::to_string(vertex_count) + " vertices)");
                ok = false;
                continue;
            }
            out.push_back(static_cast<std::uint32_t>(*v));
        }
    };
    std::vector<std::uint32_t> outer;
    read_indices(outer);
    std::vector<std::vector<std::uint32_t>> holes;
    while (at_ident("hole")) {
        const Token h = take();
        holes.emplace_back();
        read_indices(holes.back());
        if (ok && holes.back().size() < 3) {
            diags_.error(loc(h), "a hole needs at least 3 vertices, found " +
                                     std::to_string(holes.back().size()));
            ok = false;
        }
    }
    if (ok && outer.size() < 3) {
        diags_.error(loc(kw),
                     "a polygon needs at least 3 vertices, found " + std::to_string(outer.size()));
        ok = false;
    }
    if (!ok) return false;
    const std::vector<glm::uvec3> tris = render::triangulate_polygon(mesh.positions, outer, holes);
    if (tris.empty())
        diags_.warn_once("mi:degenerate-polygon", loc(kw),
                         "a polygon of object \"" + o.name + "\" has no area and is skipped");
    for (const glm::uvec3& t : tris) {
        mesh.triangles.push_back(t);
        mesh.materials.push_back(material);
    }
    return true;
}

// trilist vertex N p [n] [d] [d2] [b [count]] [m [count]] [t dim…] [u dim…] triangle M
//     [ vertex lines ] [ indices ] end trilist
bool Parser::trilist(render::Object& o, const Token& kw, render::Mesh& mesh) {
    const SourceLoc opened = loc(kw);
    auto give_up = [&] {
        skip_block("trilist", opened);
        return false;
    };
    if (!accept_ident("vertex")) {
        expected("\"vertex\"", "trilist");
        return give_up();
    }
    std::optional<int> count = integer("vertex");
    if (!count) return give_up();
    if (*count < 0) {
        diags_.error(opened, "a trilist cannot have a negative vertex count");
        return give_up();
    }
    std::vector<TrilistPart> parts;
    std::string header;
    bool has_bump = false;
    while (at(TokenKind::kIdent) && !at_ident("triangle")) {
        const Token c = take();
        TrilistPart part{c.text, 0, 0};
        header += (header.empty() ? "" : " ") + c.text;
        if (c.text == "p" || c.text == "n") {
            part.size = 3;
        } else if (c.text == "d") {
            part.size = 6;  // dP/du, dP/dv
        } else if (c.text == "d2") {
            part.size = 9;
        } else if (c.text == "b" || c.text == "m") {
            int sets = 1;
            if (at(TokenKind::kNumber)) {
                std::optional<int> v = integer(c.text);
                if (!v || *v < 1) return give_up();
                sets = *v;
                header += " " + std::to_string(sets);
            }
            part.size = (c.text == "b" ? 6 : 3) * sets;
            has_bump = has_bump || c.text == "b";
        } else if (c.text == "t" || c.text == "u") {
            while (at(TokenKind::kNumber)) {
                std::optional<int> dim = integer(c.text);
                if (!dim || *dim < 1 || *dim > 3) {
                    diags_.error(loc(c), "texture and user dimensions are 1 to 3");
                    return give_up();
                }
                part.size += *dim;
                if (part.first_dim == 0) part.first_dim = *dim;
                header += " " + std::to_string(*dim);
            }
            if (part.size == 0) {
                expected("a dimension", c.text);
                return give_up();
            }
        } else {
            diags_.error(loc(c), "unknown trilist vertex component \"" + c.text + "\"");
            return give_up();
        }
        parts.push_back(part);
    }
    if (std::none_of(parts.begin(), parts.end(),
                     [](const TrilistPart& p) { return p.name == "p"; })) {
        diags_.error(opened, "a trilist's vertices need positions (\"p\")");
        return give_up();
    }
    if (!accept_ident("triangle")) {
        expected("\"triangle\"", "trilist vertex " + std::to_string(*count) + " " + header);
        return give_up();
    }
    std::optional<int> triangles = integer("triangle");
    if (!triangles || *triangles < 0) return give_up();
    if (at(TokenKind::kNumber) && same_line(peek())) take();  // border count

    if (at(TokenKind::kBinary)) {
        diags_.warn_once("mi:binary-trilist", here(),
                         "binary trilist data is not supported: object \"" + o.name +
                             "\" is left without this geometry");
        skip_block("trilist", opened);
        return false;
    }
    auto read_list = [&](std::vector<double>& out, const char* what) {
        if (!at(TokenKind::kLBracket)) {
            expected(std::string("\"[\" opening the ") + what, "triangle");
            return false;
        }
        take();
        while (at(TokenKind::kNumber))
            out.push_back(take().number);
        if (!at(TokenKind::kRBracket)) {
            diags_.error(here(), std::string("expected a number or \"]\" in the ") + what +
                                     " of the trilist, found " + describe(peek()));
            return false;
        }
        take();
        return true;
    };
    const SourceLoc data_at = here();
    std::vector<double> data;
    if (!read_list(data, "vertex data")) return give_up();
    const SourceLoc index_at = here();
    std::vector<double> indices;
    if (!read_list(indices, "triangle list")) return give_up();
    if (!(at_ident("end") && at_ident("trilist", 1))) {
        diags_.error(here(),
                     "missing \"end trilist\" for the trilist opened at " + to_string(opened));
        return give_up();
    }
    take();
    take();

    // The stride per vertex line: mental ray documents `b n` as n pairs of vectors, Maya
    // writes `b 2` for one pair; the number count decides between the two.
    const auto n = static_cast<std::size_t>(*count);
    auto stride_of = [&](bool bump_counts_vectors) {
        std::size_t s = 0;
        for (const TrilistPart& p : parts)
            s += static_cast<std::size_t>(p.name == "b" && bump_counts_vectors ? p.size / 2
                                                                               : p.size);
        return s;
    };
    bool bump_counts_vectors = false;
    std::size_t stride = stride_of(false);
    if (data.size() != n * stride) {
        if (has_bump && n > 0 && data.size() == n * stride_of(true)) {
            bump_counts_vectors = true;
            stride = stride_of(true);
        } else {
            std::string need = std::to_string(n * stride);
            if (has_bump)
                need += " (or " + std::to_string(n * stride_of(true)) + " if \"b\" counts vectors)";
            diags_.error(data_at, "the trilist's vertex data has " + std::to_string(data.size()) +
                                      " numbers; \"vertex " + std::to_string(n) + " " + header +
                                      "\" needs " + need);
            return false;
        }
    }
    std::size_t offset = 0;
    int p_at = -1, n_at = -1, t_at = -1, t_dim = 0, m_at = -1;
    for (const TrilistPart& p : parts) {
        const int here_at = static_cast<int>(offset);
        if (p.name == "p" && p_at < 0) p_at = here_at;
        if (p.name == "n" && n_at < 0) n_at = here_at;
        if (p.name == "m" && m_at < 0) m_at = here_at;
        if (p.name == "t" && t_at < 0) {
            t_at = here_at;
            t_dim = p.first_dim;
        }
        offset +=
            static_cast<std::size_t>(p.name == "b" && bump_counts_vectors ? p.size / 2 : p.size);
    }
    for (std::size_t v = 0; v < n; ++v) {
        const double* d = data.data() + v * stride;
        auto vec = [&](int at_offset) {
            return glm::vec3(d[at_offset], d[at_offset + 1], d[at_offset + 2]);
        };
        mesh.positions.push_back(vec(p_at));
        if (n_at >= 0) mesh.normals.push_back(vec(n_at));
        if (m_at >= 0) mesh.motion.push_back(vec(m_at));
        if (t_at >= 0) mesh.uvs.emplace_back(d[t_at], t_dim >= 2 ? d[t_at + 1] : 0.0);
    }

    // Tagged trilists give each triangle its material label first.
    const std::size_t per = o.tagged ? 4 : 3;
    const auto m = static_cast<std::size_t>(*triangles);
    if (indices.size() != m * per) {
        diags_.error(index_at, "the trilist's triangle list has " + std::to_string(indices.size()) +
                                   " numbers; " + std::to_string(m) + " triangles need " +
                                   std::to_string(m * per) +
                                   (o.tagged ? " (material label and 3 vertices each, the "
                                               "object is tagged)"
                                             : " (3 vertices each)"));
        return false;
    }
    for (std::size_t t = 0; t < m; ++t) {
        const double* ix = indices.data() + t * per;
        std::int32_t material = render::Mesh::kInstanceMaterial;
        if (o.tagged) {
            if (!(ix[0] >= 0 && ix[0] == std::floor(ix[0]) &&
                  ix[0] <= std::numeric_limits<std::int32_t>::max())) {
                diags_.error(index_at, "triangle " + std::to_string(t) +
                                           " of the trilist has the bad material label " +
                                           format_number(ix[0]));
                return false;
            }
            material = static_cast<std::int32_t>(ix[0]);
            ++ix;
        }
        glm::uvec3 tri;
        for (int c = 0; c < 3; ++c) {
            if (!(ix[c] >= 0 && ix[c] == std::floor(ix[c]) && ix[c] < static_cast<double>(n))) {
                diags_.error(index_at, "triangle " + std::to_string(t) +
                                           " of the trilist uses vertex " + format_number(ix[c]) +
                                           ", which does not exist (the trilist has " +
                                           std::to_string(n) + " vertices)");
                return false;
            }
            tri[c] = static_cast<std::uint32_t>(ix[c]);
        }
        mesh.triangles.push_back(tri);
        mesh.materials.push_back(material);
    }
    return true;
}

// `file "x.obj"` (an fbtrace extension): relative to the folder of the file that says it.
bool Parser::obj_file(const Token& kw, render::Mesh& mesh) {
    const SourceLoc where = loc(kw);
    std::optional<std::string> file = string("file");
    if (!file) return false;
    std::filesystem::path path(*file);
    if (path.is_relative()) path = lexer_.dir_of(kw) / path;
    std::optional<render::Mesh> loaded = render::load_obj(
        path.lexically_normal(),
        [&](const std::string& material) { return material_ref(material, where, false); }, where,
        diags_);
    if (!loaded) return false;
    mesh = std::move(*loaded);
    return true;
}

// Adds one group, trilist or OBJ to the object's mesh, keeping per-vertex data consistent.
void Parser::append_mesh(render::Object& o, render::Mesh piece, const SourceLoc& at) {
    render::Mesh& m = o.mesh;
    if (piece.positions.empty()) return;
    if (m.positions.empty() && m.triangles.empty()) {
        m = std::move(piece);
        return;
    }
    const std::size_t base = m.positions.size(), added = piece.positions.size();
    if (m.normals.empty() != piece.normals.empty()) {
        diags_.warn_once("mi:mixed-normals", at,
                         "object \"" + o.name +
                             "\": some parts have vertex normals and some do not; normals are "
                             "ignored");
        m.normals.clear();
        piece.normals.clear();
    }
    if (!m.uvs.empty() || !piece.uvs.empty()) {
        m.uvs.resize(base, glm::vec2(0.0f));
        piece.uvs.resize(added, glm::vec2(0.0f));
    }
    if (!m.motion.empty() || !piece.motion.empty()) {
        m.motion.resize(base, glm::vec3(0.0f));
        piece.motion.resize(added, glm::vec3(0.0f));
    }
    m.positions.insert(m.positions.end(), piece.positions.begin(), piece.positions.end());
    m.normals.insert(m.normals.end(), piece.normals.begin(), piece.normals.end());
    m.uvs.insert(m.uvs.end(), piece.uvs.begin(), piece.uvs.end());
    m.motion.insert(m.motion.end(), piece.motion.begin(), piece.motion.end());
    for (const glm::uvec3& t : piece.triangles)
        m.triangles.push_back(t + glm::uvec3(static_cast<std::uint32_t>(base)));
    m.materials.insert(m.materials.end(), piece.materials.begin(), piece.materials.end());
}

std::int32_t Parser::material_ref(const std::string& material, const SourceLoc& at, bool required) {
    for (std::size_t k = 0; k < material_refs_.size(); ++k)
        if (material_refs_[k].name == material && material_refs_[k].required == required &&
            material_refs_[k].scope == scope())
            return render::Mesh::kNamedMaterialBase - static_cast<std::int32_t>(k);
    material_refs_.push_back({material, at, required, scope()});
    return render::Mesh::kNamedMaterialBase - static_cast<std::int32_t>(material_refs_.size() - 1);
}

}  // namespace fbtrace::mi::detail
