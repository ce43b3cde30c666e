// OBJ meshes through tinyobjloader (the project's only include of it), our triangulator and
// our own line scan, which gives every face and vertex its line for messages.
#include "renderer/obj_loader.h"

#include <tiny_obj_loader.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <istream>
#include <limits>
#include <streambuf>
#include <unordered_map>

#include "renderer/text_file.h"
#include "renderer/triangulate.h"

namespace fbtrace::render {
namespace {

// A face as the text writes it: its line, where its vertex references' columns start in
// Scan::cols and how many there are, its material (an index into Scan::materials, -1: none).
struct FaceLine {
    int line = 0;
    std::uint32_t first_col = 0;
    std::uint32_t count = 0;
    int material = -1;
};

struct Scan {
    std::vector<FaceLine> faces;
    std::vector<int> cols;
    std::vector<std::string> materials;
    int v = 0, vt = 0, vn = 0;
};

// A view of a string as an input stream, so tinyobjloader reads the text without a copy.
class ViewBuf : public std::streambuf {
  public:
    explicit ViewBuf(std::string& text) {
        setg(text.data(), text.data(), text.data() + text.size());
    }
};

bool is_blank(char c) {
    return c == ' ' || c == '\t';
}

// Reads the text the way tinyobjloader does (lines end at \n, \r\n or \r; keywords "v",
// "vt", "vn", "f", "usemtl"), checking what tinyobjloader would accept silently: numbers
// that are not finite, index 0, faces of fewer than 3 or more than 255 vertices.
bool scan_obj(const std::string& text, const std::string& path, Diagnostics& diags, Scan& out) {
    const int errors_before = diags.error_count();
    int material = -1;
    std::size_t pos = 0;
    int line = 0;
    while (pos < text.size()) {
        ++line;
        std::size_t end = pos;
        while (end < text.size() && text[end] != '\n' && text[end] != '\r')
            ++end;
        const std::string_view row(text.data() + pos, end - pos);
        pos = end;
        if (pos < text.size() && text[pos++] == '\r' && pos < text.size() && text[pos] == '\n')
            ++pos;

        std::size_t i = 0;
        while (i < row.size() && is_blank(row[i]))
            ++i;
        std::size_t k = i;
        while (k < row.size() && !is_blank(row[k]))
            ++k;
        const std::string_view key = row.substr(i, k - i);
        auto col_of = [&](std::size_t at) { return static_cast<int>(at) + 1; };

        if (key == "v" || key == "vt" || key == "vn") {
            (key == "v" ? out.v : (key == "vt" ? out.vt : out.vn))++;
            for (std::size_t at = k;;) {
                while (at < row.size() && is_blank(row[at]))
                    ++at;
                if (at >= row.size() || row[at] == '#') break;
                std::size_t stop = at;
                while (stop < row.size() && !is_blank(row[stop]))
                    ++stop;
                const std::string_view number = row.substr(at, stop - at);
                double value = 0;
                const auto parsed =
                    std::from_chars(number.data(), number.data() + number.size(), value);
                // from_chars reads "nan" and "inf" too; overflow reports out of range.
                if ((parsed.ec == std::errc() && !std::isfinite(value)) ||
                    parsed.ec == std::errc::result_out_of_range) {
                    std::string message = "coordinate \"";
                    message += number;
                    message += "\" of a \"";
                    message += key;
                    message += "\" line is not a finite number";
                    diags.error({path, line, col_of(at)}, message);
                }
                at = stop;
            }
        } else if (key == "f") {
            FaceLine face;
            face.line = line;
            face.material = material;
            face.first_col = static_cast<std::uint32_t>(out.cols.size());
            for (std::size_t at = k;;) {
                while (at < row.size() && is_blank(row[at]))
                    ++at;
                if (at >= row.size() || row[at] == '#') break;
                out.cols.push_back(col_of(at));
                std::size_t stop = at;
                while (stop < row.size() && !is_blank(row[stop]))
                    ++stop;
                // v, v/vt, v//vn, v/vt/vn: a written 0 is invalid (indices start at 1).
                const std::string_view ref = row.substr(at, stop - at);
                for (std::size_t p = 0; p <= ref.size();) {
                    std::size_t q = ref.find('/', p);
                    if (q == std::string_view::npos) q = ref.size();
                    int index = 1;
                    if (q > p) std::from_chars(ref.data() + p, ref.data() + q, index);
                    if (q > p && index == 0) {
                        std::string message = "face vertex \"";
                        message += ref;
                        message += "\" uses index 0 (OBJ indices start at 1)";
                        diags.error({path, line, col_of(at)}, message);
                    }
                    p = q + 1;
                }
                at = stop;
            }
            face.count = static_cast<std::uint32_t>(out.cols.size()) - face.first_col;
            if (face.count < 3)
                diags.error({path, line, col_of(i)}, "a face needs at least 3 vertices, found " +
                                                         std::to_string(face.count));
            else if (face.count > 255)
                diags.error({path, line, col_of(i)},
                            "faces of more than 255 vertices are not supported");
            out.faces.push_back(face);
        } else if (key == "usemtl") {
            std::size_t a = k;
            while (a < row.size() && is_blank(row[a]))
                ++a;
            std::size_t b = row.size();
            while (b > a && is_blank(row[b - 1]))
                --b;
            const std::string_view name = row.substr(a, b - a);
            material = -1;
            for (std::size_t m = 0; m < out.materials.size(); ++m)
                if (out.materials[m] == name) material = static_cast<int>(m);
            if (material < 0 && !name.empty()) {
                material = static_cast<int>(out.materials.size());
                out.materials.emplace_back(name);
            }
        }
    }
    return diags.error_count() == errors_before;
}

struct ComboHash {
    std::size_t operator()(const std::array<int, 3>& c) const {
        return std::hash<long long>()((static_cast<long long>(c[0]) << 32) ^
                                      (static_cast<long long>(c[1]) << 16) ^ c[2]);
    }
};

}  // namespace

std::optional<Mesh> load_obj(const std::filesystem::path& path, const ObjMaterialLookup& material,
                             const SourceLoc& at, Diagnostics& diags) {
    const std::string name = path.string();
    std::string reason;
    std::optional<std::string> text = read_text_file(path, reason);
    if (!text) {
        diags.error(at, "cannot read OBJ file \"" + name + "\": " + reason);
        return std::nullopt;
    }
    Scan scan;
    if (!scan_obj(*text, name, diags, scan)) {
        diags.note(at, "in the OBJ file loaded here");
        return std::nullopt;
    }

    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> obj_materials;
    std::string warn, err;
    bool parsed = false;
    try {
        ViewBuf view(*text);
        std::istream in(&view);
        parsed = tinyobj::LoadObj(&attrib, &shapes, &obj_materials, &warn, &err, &in, nullptr,
                                  /*triangulate=*/false, /*default_vcols_fallback=*/false);
    } catch (const std::exception& e) {
        diags.error(at, "cannot parse OBJ file \"" + name + "\": " + e.what());
        return std::nullopt;
    }
    if (!parsed) {
        diags.error(at, "cannot parse OBJ file \"" + name + "\": " + err);
        return std::nullopt;
    }
    const int nv = static_cast<int>(attrib.vertices.size() / 3);
    const int nt = static_cast<int>(attrib.texcoords.size() / 2);
    const int nn = static_cast<int>(attrib.normals.size() / 3);

    Mesh mesh;
    std::unordered_map<std::array<int, 3>, std::uint32_t, ComboHash> combos;
    constexpr std::int32_t kUnresolved = std::numeric_limits<std::int32_t>::min();
    std::vector<std::int32_t> material_slot(scan.materials.size(), kUnresolved);
    std::vector<std::uint32_t> loop;
    combos.reserve(static_cast<std::size_t>(nv) * 2);
    mesh.positions.reserve(static_cast<std::size_t>(nv));
    mesh.triangles.reserve(scan.faces.size());
    mesh.materials.reserve(scan.faces.size());
    bool any_normal = false, missing_normal = false, missing_uv = false, any_uv = false;
    std::vector<std::array<int, 3>> combo_of;  // per mesh vertex
    std::size_t face_index = 0;
    const int errors_before = diags.error_count();
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (unsigned char count : shape.mesh.num_face_vertices) {
            if (face_index >= scan.faces.size() || scan.faces[face_index].count != count) {
                diags.error(at, "OBJ file \"" + name + "\": faces could not be matched to lines");
                return std::nullopt;
            }
            const FaceLine& line = scan.faces[face_index++];
            loop.clear();
            bool bad = false;
            for (unsigned char c = 0; c < count; ++c) {
                const tinyobj::index_t& ix = shape.mesh.indices[offset + c];
                // tinyobjloader resolves relative indices; -1 means "none" for vt and vn.
                auto check = [&](int index, int size, bool optional, const char* what,
                                 const char* plural) {
                    if ((optional && index == -1) || (index >= 0 && index < size)) return;
                    std::string message(what);
                    message += index >= 0 ? " index " + std::to_string(index + 1) +
                                                " is out of range (the file has " +
                                                std::to_string(size) + " " + plural + ")"
                                          : " index (relative) reaches before the first one";
                    diags.error({name, line.line, scan.cols[line.first_col + c]}, message);
                    bad = true;
                };
                check(ix.vertex_index, nv, false, "vertex", "vertices");
                check(ix.texcoord_index, nt, true, "texture coordinate", "texture coordinates");
                check(ix.normal_index, nn, true, "normal", "normals");
                if (bad) continue;
                const std::array<int, 3> key = {ix.vertex_index, ix.texcoord_index,
                                                ix.normal_index};
                auto [it, inserted] =
                    combos.emplace(key, static_cast<std::uint32_t>(mesh.positions.size()));
                if (inserted) {
                    const float* p = &attrib.vertices[3 * static_cast<std::size_t>(key[0])];
                    mesh.positions.emplace_back(p[0], p[1], p[2]);
                    combo_of.push_back(key);
                    (key[2] >= 0 ? any_normal : missing_normal) = true;
                    (key[1] >= 0 ? any_uv : missing_uv) = true;
                }
                loop.push_back(it->second);
            }
            offset += count;
            if (bad) continue;
            std::int32_t m = Mesh::kInstanceMaterial;
            if (line.material >= 0) {
                std::int32_t& cached = material_slot[static_cast<std::size_t>(line.material)];
                if (cached == kUnresolved)
                    cached = material(scan.materials[static_cast<std::size_t>(line.material)]);
                m = cached;
            }
            if (count == 3) {  // a triangle is its own triangulation, unless it has no area
                const glm::vec3 e = glm::cross(mesh.positions[loop[1]] - mesh.positions[loop[0]],
                                               mesh.positions[loop[2]] - mesh.positions[loop[0]]);
                if (e == glm::vec3(0.0f)) continue;
                mesh.triangles.emplace_back(loop[0], loop[1], loop[2]);
                mesh.materials.push_back(m);
                continue;
            }
            for (const glm::uvec3& t : triangulate_polygon(mesh.positions, loop)) {
                mesh.triangles.push_back(t);
                mesh.materials.push_back(m);
            }
        }
    }
    if (diags.error_count() > errors_before) {
        diags.note(at, "in the OBJ file loaded here");
        return std::nullopt;
    }
    if (mesh.triangles.empty())
        diags.warning(at, "OBJ file \"" + name + "\" has no faces with area");
    if (any_normal && missing_normal)
        diags.warning(at, "OBJ file \"" + name +
                              "\": some face vertices have normals and some do not; normals "
                              "are ignored");
    if (any_uv && missing_uv)
        diags.warning(at, "OBJ file \"" + name +
                              "\": some face vertices have texture coordinates and some do "
                              "not; the missing ones are (0, 0)");
    for (const std::array<int, 3>& key : combo_of) {
        if (any_normal && !missing_normal) {
            const float* n = &attrib.normals[3 * static_cast<std::size_t>(key[2])];
            mesh.normals.emplace_back(n[0], n[1], n[2]);
        }
        if (any_uv) {
            if (key[1] < 0) {
                mesh.uvs.emplace_back(0.0f);
            } else {
                const float* t = &attrib.texcoords[2 * static_cast<std::size_t>(key[1])];
                mesh.uvs.emplace_back(t[0], t[1]);
            }
        }
    }
    return mesh;
}

}  // namespace fbtrace::render
