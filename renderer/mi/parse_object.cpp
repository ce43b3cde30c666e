// The .mi object block: flags, `group` polygons, `trilist` triangles and OBJ `file` meshes.
#include <algorithm>
#include <cmath>
#include <limits>

#include "renderer/confine.h"
#include "renderer/mi/parser_impl.h"
#include "renderer/obj_loader.h"
#include "renderer/triangulate.h"

namespace fbtrace::mi::detail {

// One `v` line: indices into the group's vector pool (-1 = not given).
struct GroupVertex {
    std::uint32_t position = 0;
    int normal = -1;
    int texture = -1;
    int motion = -1;
};

// One component of a trilist vertex line, in the order the header names them.
struct TrilistPart {
    std::string name;   // p n d d2 b m t u
    int size = 0;       // numbers per vertex (documented meaning of `b count`)
    int first_dim = 0;  // t: the dimension of the first texture space
};

// A trilist's header: `vertex N <components> triangle M`.
struct TrilistHeader {
    std::size_t vertex_count = 0;
    std::size_t triangle_count = 0;
    std::vector<TrilistPart> parts;
    std::string text;  // the components and their counts as written, for messages
    bool has_bump = false;
};

namespace {

// The group's `v` lines into the mesh's positions, normals, uvs and motion. Normals are
// kept only when every vertex has one; missing uvs and motion vectors are 0.
void group_vertex_data(const std::string& object, const SourceLoc& at,
                       const std::vector<glm::vec3>& pool, const std::vector<GroupVertex>& vertices,
                       Diagnostics& diags, render::Mesh& mesh) {
    auto count_if = [&](auto pred) {
        return std::count_if(vertices.begin(), vertices.end(), pred);
    };
    const auto normals = count_if([](const GroupVertex& v) { return v.normal >= 0; });
    const auto uvs = count_if([](const GroupVertex& v) { return v.texture >= 0; });
    const auto motions = count_if([](const GroupVertex& v) { return v.motion >= 0; });
    const auto total = static_cast<std::ptrdiff_t>(vertices.size());
    if (normals > 0 && normals < total)
        diags.warn_once("mi:mixed-normals", at,
                        "object \"" + object +
                            "\": some vertices have normals and some do not; normals are "
                            "ignored");
    if (uvs > 0 && uvs < total)
        diags.warn_once("mi:mixed-uvs", at,
                        "object \"" + object +
                            "\": some vertices have texture vectors and some do not; the "
                            "missing ones are (0, 0)");
    const auto vector_at = [&](int k) {
        return k >= 0 ? pool[static_cast<std::size_t>(k)] : glm::vec3(0.0f);
    };
    for (const GroupVertex& v : vertices) {
        mesh.positions.push_back(pool[v.position]);
        if (normals == total) mesh.normals.push_back(vector_at(v.normal));
        if (uvs > 0) mesh.uvs.emplace_back(vector_at(v.texture));
        if (motions > 0) mesh.motion.push_back(vector_at(v.motion));
    }
}

// The numbers a component takes per vertex line: mental ray documents `b n` as n pairs of
// vectors, Maya writes `b 2` for one pair (bump_counts_vectors).
std::size_t part_stride(const TrilistPart& part, bool bump_counts_vectors) {
    return static_cast<std::size_t>(part.name == "b" && bump_counts_vectors ? part.size / 2
                                                                            : part.size);
}

std::size_t trilist_stride(const std::vector<TrilistPart>& parts, bool bump_counts_vectors) {
    std::size_t stride = 0;
    for (const TrilistPart& part : parts)
        stride += part_stride(part, bump_counts_vectors);
    return stride;
}

// Where the rendered components start in a vertex line (-1: not given); the first of each
// kind is the one rendered.
struct TrilistOffsets {
    int position = -1;
    int normal = -1;
    int uv = -1;
    int uv_dim = 0;
    int motion = -1;
};

TrilistOffsets trilist_offsets(const std::vector<TrilistPart>& parts, bool bump_counts_vectors) {
    TrilistOffsets at;
    std::size_t offset = 0;
    for (const TrilistPart& part : parts) {
        const int here_at = static_cast<int>(offset);
        if (part.name == "p" && at.position < 0) at.position = here_at;
        if (part.name == "n" && at.normal < 0) at.normal = here_at;
        if (part.name == "m" && at.motion < 0) at.motion = here_at;
        if (part.name == "t" && at.uv < 0) {
            at.uv = here_at;
            at.uv_dim = part.first_dim;
        }
        offset += part_stride(part, bump_counts_vectors);
    }
    return at;
}

// The vertex lines into the mesh's positions, normals, motion and uvs. The number count
// decides how `b` counts (see part_stride). False after an error.
bool trilist_vertices(const TrilistHeader& header, const std::vector<double>& data,
                      const SourceLoc& data_at, Diagnostics& diags, render::Mesh& mesh) {
    const std::size_t n = header.vertex_count;
    bool bump_counts_vectors = false;
    std::size_t stride = trilist_stride(header.parts, false);
    if (data.size() != n * stride) {
        if (header.has_bump && n > 0 && data.size() == n * trilist_stride(header.parts, true)) {
            bump_counts_vectors = true;
            stride = trilist_stride(header.parts, true);
        } else {
            std::string need = std::to_string(n * stride);
            if (header.has_bump)
                need += " (or " + std::to_string(n * trilist_stride(header.parts, true)) +
                        " if \"b\" counts vectors)";
            diags.error(data_at, "the trilist's vertex data has " + std::to_string(data.size()) +
                                     " numbers; \"vertex " + std::to_string(n) + " " + header.text +
                                     "\" needs " + need);
            return false;
        }
    }
    const TrilistOffsets at = trilist_offsets(header.parts, bump_counts_vectors);
    // One extra place: Embree may read 4 bytes past the last position (shared buffers).
    mesh.positions.reserve(n + 1);
    if (at.normal >= 0) mesh.normals.reserve(n);
    if (at.motion >= 0) mesh.motion.reserve(n);
    if (at.uv >= 0) mesh.uvs.reserve(n);
    for (std::size_t v = 0; v < n; ++v) {
        const double* line = data.data() + v * stride;
        auto vec = [&](int at_offset) {
            return glm::vec3(line[at_offset], line[at_offset + 1], line[at_offset + 2]);
        };
        mesh.positions.push_back(vec(at.position));
        if (at.normal >= 0) mesh.normals.push_back(vec(at.normal));
        if (at.motion >= 0) mesh.motion.push_back(vec(at.motion));
        if (at.uv >= 0) mesh.uvs.emplace_back(line[at.uv], at.uv_dim >= 2 ? line[at.uv + 1] : 0.0);
    }
    return true;
}

// The triangle list into the mesh's triangles and materials: tagged trilists give each
// triangle its material label first. False after an error.
bool trilist_triangles(bool tagged, const TrilistHeader& header, const std::vector<double>& indices,
                       const SourceLoc& index_at, Diagnostics& diags, render::Mesh& mesh) {
    const std::size_t n = header.vertex_count;
    const std::size_t per = tagged ? 4 : 3;
    const std::size_t m = header.triangle_count;
    if (indices.size() != m * per) {
        diags.error(index_at, "the trilist's triangle list has " + std::to_string(indices.size()) +
                                  " numbers; " + std::to_string(m) + " triangles need " +
                                  std::to_string(m * per) +
                                  (tagged ? " (material label and 3 vertices each, the "
                                            "object is tagged)"
                                          : " (3 vertices each)"));
        return false;
    }
    mesh.triangles.reserve(m + 1);  // + 1: see trilist_vertices
    mesh.materials.reserve(m);
    for (std::size_t t = 0; t < m; ++t) {
        const double* ix = indices.data() + t * per;
        std::int32_t material = render::Mesh::kInstanceMaterial;
        if (tagged) {
            if (!(ix[0] >= 0 && ix[0] == std::floor(ix[0]) &&
                  ix[0] <= std::numeric_limits<std::int32_t>::max())) {
                diags.error(index_at, "triangle " + std::to_string(t) +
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
                diags.error(index_at, "triangle " + std::to_string(t) +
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
    std::vector<glm::vec3> pool;
    bool ok = group_pool(pool);
    std::vector<GroupVertex> vertices;
    if (!group_vertices(pool, vertices)) ok = false;
    group_vertex_data(o.name, loc(kw), pool, vertices, diags_, mesh);
    return group_polygons(o, kw, vertices.size(), mesh) && ok;
}

// The vector pool: every number before the first `v`, read as x y z triples. False when
// the count is not a multiple of 3 (the whole triples are kept).
bool Parser::group_pool(std::vector<glm::vec3>& pool) {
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
    return ok;
}

// A pool index after `after`, checked where it stands; -1 after an error.
int Parser::pool_index(std::size_t pool_size, std::string_view after) {
    const SourceLoc where = here();
    std::optional<int> v = integer(after);
    if (!v) return -1;
    if (*v < 0 || static_cast<std::size_t>(*v) >= pool_size) {
        diags_.error(where, "vector " + std::to_string(*v) + " does not exist (the group has " +
                                std::to_string(pool_size) + " vectors)");
        return -1;
    }
    return *v;
}

// `v i [n i] [d i] [t i [j k]]* [m i]* [u i]* [b i]*` lines. False after an error (a bad
// line is skipped, or kept up to the bad index).
bool Parser::group_vertices(const std::vector<glm::vec3>& pool,
                            std::vector<GroupVertex>& vertices) {
    bool ok = true;
    while (at_ident("v")) {
        take();
        GroupVertex vertex;
        const int position = pool_index(pool.size(), "v");
        if (position < 0) {
            ok = false;
            skip_line();
            continue;
        }
        vertex.position = static_cast<std::uint32_t>(position);
        while (at_ident("n") || at_ident("t") || at_ident("m") || at_ident("d") || at_ident("u") ||
               at_ident("b")) {
            const Token what = take();
            const int index = pool_index(pool.size(), what.text);
            if (index < 0) {
                ok = false;
                break;
            }
            if (what.text == "n") vertex.normal = index;
            // The first texture and motion vectors are the ones rendered.
            if (what.text == "t" && vertex.texture < 0) vertex.texture = index;
            if (what.text == "m" && vertex.motion < 0) vertex.motion = index;
            // t i j k: the bump basis vectors j and k of that texture vector.
            if (what.text == "t" && at(TokenKind::kNumber) &&
                (pool_index(pool.size(), "t") < 0 || pool_index(pool.size(), "t") < 0)) {
                ok = false;
                break;
            }
        }
        vertices.push_back(vertex);
    }
    return ok;
}

// The group's polygons up to `end group`. False after an error.
bool Parser::group_polygons(render::Object& o, const Token& kw, std::size_t vertex_count,
                            render::Mesh& mesh) {
    bool ok = true;
    for (;;) {
        if (at_ident("c") || at_ident("cp") || at_ident("p")) {
            const Token k = take();
            if (!polygon(o, k, vertex_count, mesh)) ok = false;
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
    std::size_t vertices = outer.size();
    for (const std::vector<std::uint32_t>& hole : holes)
        vertices += hole.size();
    if (ok && !polygon_within_limit(kw, vertices)) return false;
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

// Triangulating a polygon takes time that grows faster than its size: the limit bounds it.
bool Parser::polygon_within_limit(const Token& kw, std::size_t vertices) {
    const render::Limits& limits = options_.limits;
    if (vertices <= limits.max_polygon_vertices) return true;
    diags_.error(loc(kw),
                 "a polygon of " + std::to_string(vertices) +
                     " vertices (its holes' included) is more than the limit of " +
                     std::to_string(limits.max_polygon_vertices) +
                     limits.lowered(std::to_string(render::Limits{}.max_polygon_vertices)) +
                     "; split it, or give the mesh as a trilist");
    return false;
}

// trilist vertex N p [n] [d] [d2] [b [count]] [m [count]] [t dim…] [u dim…] triangle M
//     [ vertex lines ] [ indices ] end trilist
bool Parser::trilist(render::Object& o, const Token& kw, render::Mesh& mesh) {
    const SourceLoc opened = loc(kw);
    auto give_up = [&] {
        skip_block("trilist", opened);
        return false;
    };
    TrilistHeader header;
    if (!trilist_header(opened, header)) return give_up();
    if (at(TokenKind::kBinary)) {
        diags_.warn_once("mi:binary-trilist", here(),
                         "binary trilist data is not supported: object \"" + o.name +
                             "\" is left without this geometry");
        return give_up();
    }
    const SourceLoc data_at = here();
    std::vector<double> data;
    if (!trilist_numbers(data, "vertex data")) return give_up();
    const SourceLoc index_at = here();
    std::vector<double> indices;
    if (!trilist_numbers(indices, "triangle list")) return give_up();
    if (!(at_ident("end") && at_ident("trilist", 1))) {
        diags_.error(here(),
                     "missing \"end trilist\" for the trilist opened at " + to_string(opened));
        return give_up();
    }
    take();
    take();
    return trilist_vertices(header, data, data_at, diags_, mesh) &&
           trilist_triangles(o.tagged, header, indices, index_at, diags_, mesh);
}

// `vertex N <components> triangle M [border count]`. False after an error (the caller skips
// the block).
bool Parser::trilist_header(const SourceLoc& opened, TrilistHeader& header) {
    if (!accept_ident("vertex")) {
        expected("\"vertex\"", "trilist");
        return false;
    }
    std::optional<int> count = integer("vertex");
    if (!count) return false;
    if (*count < 0) {
        diags_.error(opened, "a trilist cannot have a negative vertex count");
        return false;
    }
    header.vertex_count = static_cast<std::size_t>(*count);
    while (at(TokenKind::kIdent) && !at_ident("triangle"))
        if (!trilist_component(take(), header)) return false;
    if (std::none_of(header.parts.begin(), header.parts.end(),
                     [](const TrilistPart& p) { return p.name == "p"; })) {
        diags_.error(opened, "a trilist's vertices need positions (\"p\")");
        return false;
    }
    if (!accept_ident("triangle")) {
        expected("\"triangle\"", "trilist vertex " + std::to_string(*count) + " " + header.text);
        return false;
    }
    std::optional<int> triangles = integer("triangle");
    if (!triangles || *triangles < 0) return false;
    header.triangle_count = static_cast<std::size_t>(*triangles);
    if (at(TokenKind::kNumber) && same_line(peek())) take();  // border count
    return true;
}

// One vertex component of the header and the counts after it. False after an error.
bool Parser::trilist_component(const Token& component, TrilistHeader& header) {
    const std::string& name = component.text;
    TrilistPart part{name, 0, 0};
    header.text += (header.text.empty() ? "" : " ") + name;
    if (name == "p" || name == "n") {
        part.size = 3;
    } else if (name == "d") {
        part.size = 6;  // dP/du, dP/dv
    } else if (name == "d2") {
        part.size = 9;
    } else if (name == "b" || name == "m") {
        int sets = 1;
        if (at(TokenKind::kNumber)) {
            std::optional<int> v = integer(name);
            if (!v || *v < 1) return false;
            sets = *v;
            header.text += " " + std::to_string(sets);
        }
        part.size = (name == "b" ? 6 : 3) * sets;
        header.has_bump = header.has_bump || name == "b";
    } else if (name == "t" || name == "u") {
        while (at(TokenKind::kNumber)) {
            std::optional<int> dim = integer(name);
            if (!dim || *dim < 1 || *dim > 3) {
                diags_.error(loc(component), "texture and user dimensions are 1 to 3");
                return false;
            }
            part.size += *dim;
            if (part.first_dim == 0) part.first_dim = *dim;
            header.text += " " + std::to_string(*dim);
        }
        if (part.size == 0) {
            expected("a dimension", name);
            return false;
        }
    } else {
        diags_.error(loc(component), "unknown trilist vertex component \"" + name + "\"");
        return false;
    }
    header.parts.push_back(part);
    return true;
}

// `[ numbers ]`: the vertex data or the triangle list (`what`) of a trilist.
bool Parser::trilist_numbers(std::vector<double>& out, const char* what) {
    if (!at(TokenKind::kLBracket)) {
        expected(std::string("\"[\" opening the ") + what, "triangle");
        return false;
    }
    take();
    read_numbers(out);
    while (at(TokenKind::kNumber))
        out.push_back(take().number);
    if (!at(TokenKind::kRBracket)) {
        diags_.error(here(), std::string("expected a number or \"]\" in the ") + what +
                                 " of the trilist, found " + describe(peek()));
        return false;
    }
    take();
    return true;
}

// `file "x.obj"` (an fbtrace extension): relative to the folder of the file that says it.
bool Parser::obj_file(const Token& kw, render::Mesh& mesh) {
    const SourceLoc where = loc(kw);
    std::optional<std::string> file = string("file");
    if (!file) return false;
    std::filesystem::path path(*file);
    if (path.is_relative()) path = lexer_.dir_of(kw) / path;
    if (options_.confine && !render::inside_any(path, roots_)) {
        diags_.error(where, "--safe: OBJ file \"" + *file + "\" (" +
                                render::real_path(path).string() +
                                ") is outside the scene's folder and the --include folders");
        return false;
    }
    const render::Limits& limits = options_.limits;
    render::ObjReadSettings settings;
    settings.max_bytes = limits.max_obj_bytes;
    settings.limit_note =
        limits.safe ? " (--safe lowered it)"
                    : " (the memory limit, " + limits.memory_source + "; --max-memory raises it)";
    std::optional<render::Mesh> loaded = render::load_obj(
        path.lexically_normal(),
        [&](const std::string& material) { return material_ref(material, where, false); }, where,
        diags_, settings);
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
