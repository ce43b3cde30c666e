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

std::size_t skip_blanks(std::string_view row, std::size_t at) {
    while (at < row.size() && is_blank(row[at]))
        ++at;
    return at;
}

std::size_t word_end(std::string_view row, std::size_t at) {
    while (at < row.size() && !is_blank(row[at]))
        ++at;
    return at;
}

int col_of(std::size_t at) {
    return static_cast<int>(at) + 1;
}

// The line that starts at `pos`, which moves past its end (\n, \r\n or \r).
std::string_view next_line(const std::string& text, std::size_t& pos) {
    std::size_t end = pos;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r')
        ++end;
    const std::string_view row(text.data() + pos, end - pos);
    pos = end;
    if (pos < text.size() && text[pos++] == '\r' && pos < text.size() && text[pos] == '\n') ++pos;
    return row;
}

// The numbers of a `v`, `vt` or `vn` line from `at`: each must be finite.
void scan_coordinates(std::string_view row, std::size_t at, std::string_view key,
                      const std::string& path, int line, Diagnostics& diags) {
    for (;;) {
        at = skip_blanks(row, at);
        if (at >= row.size() || row[at] == '#') break;
        const std::size_t stop = word_end(row, at);
        const std::string_view number = row.substr(at, stop - at);
        double value = 0;
        const auto parsed = std::from_chars(number.data(), number.data() + number.size(), value);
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
}

// One face vertex reference (v, v/vt, v//vn, v/vt/vn): a written 0 is invalid (indices
// start at 1).
void check_face_ref(std::string_view ref, const std::string& path, int line, int col,
                    Diagnostics& diags) {
    for (std::size_t p = 0; p <= ref.size();) {
        std::size_t q = ref.find('/', p);
        if (q == std::string_view::npos) q = ref.size();
        int index = 1;
        if (q > p) std::from_chars(ref.data() + p, ref.data() + q, index);
        if (q > p && index == 0) {
            std::string message = "face vertex \"";
            message += ref;
            message += "\" uses index 0 (OBJ indices start at 1)";
            diags.error({path, line, col}, message);
        }
        p = q + 1;
    }
}

// An `f` line whose keyword starts at `key_at` and ends at `at`: its vertex references'
// columns and its material go into `out`.
void scan_face(std::string_view row, std::size_t key_at, std::size_t at, const std::string& path,
               int line, int material, Scan& out, Diagnostics& diags) {
    FaceLine face;
    face.line = line;
    face.material = material;
    face.first_col = static_cast<std::uint32_t>(out.cols.size());
    for (;;) {
        at = skip_blanks(row, at);
        if (at >= row.size() || row[at] == '#') break;
        out.cols.push_back(col_of(at));
        const std::size_t stop = word_end(row, at);
        check_face_ref(row.substr(at, stop - at), path, line, col_of(at), diags);
        at = stop;
    }
    face.count = static_cast<std::uint32_t>(out.cols.size()) - face.first_col;
    if (face.count < 3)
        diags.error({path, line, col_of(key_at)},
                    "a face needs at least 3 vertices, found " + std::to_string(face.count));
    else if (face.count > 255)
        diags.error({path, line, col_of(key_at)},
                    "faces of more than 255 vertices are not supported");
    out.faces.push_back(face);
}

// A `usemtl` line's name (after `at`, blanks trimmed): its index in out.materials, added if
// new; -1 for an empty name.
int scan_usemtl(std::string_view row, std::size_t at, Scan& out) {
    const std::size_t first = skip_blanks(row, at);
    std::size_t last = row.size();
    while (last > first && is_blank(row[last - 1]))
        --last;
    const std::string_view name = row.substr(first, last - first);
    int material = -1;
    for (std::size_t m = 0; m < out.materials.size(); ++m)
        if (out.materials[m] == name) material = static_cast<int>(m);
    if (material < 0 && !name.empty()) {
        material = static_cast<int>(out.materials.size());
        out.materials.emplace_back(name);
    }
    return material;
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
        const std::string_view row = next_line(text, pos);
        const std::size_t key_at = skip_blanks(row, 0);
        const std::size_t key_end = word_end(row, key_at);
        const std::string_view key = row.substr(key_at, key_end - key_at);
        if (key == "v" || key == "vt" || key == "vn")
            scan_coordinates(row, key_end, key, path, line, diags);
        else if (key == "f")
            scan_face(row, key_at, key_end, path, line, material, out, diags);
        else if (key == "usemtl")
            material = scan_usemtl(row, key_end, out);
    }
    return diags.error_count() == errors_before;
}

// The text parsed by tinyobjloader (its throws are caught here); false after reporting.
bool parse_obj(std::string& text, const std::string& name, const SourceLoc& at, Diagnostics& diags,
               tinyobj::attrib_t& attrib, std::vector<tinyobj::shape_t>& shapes) {
    std::vector<tinyobj::material_t> obj_materials;
    std::string warn, err;
    bool parsed = false;
    try {
        ViewBuf view(text);
        std::istream in(&view);
        parsed = tinyobj::LoadObj(&attrib, &shapes, &obj_materials, &warn, &err, &in, nullptr,
                                  /*triangulate=*/false, /*default_vcols_fallback=*/false);
    } catch (const std::exception& e) {
        diags.error(at, "cannot parse OBJ file \"" + name + "\": " + e.what());
        return false;
    }
    if (!parsed) {
        diags.error(at, "cannot parse OBJ file \"" + name + "\": " + err);
        return false;
    }
    return true;
}

struct ComboHash {
    std::size_t operator()(const std::array<int, 3>& c) const {
        return std::hash<long long>()((static_cast<long long>(c[0]) << 32) ^
                                      (static_cast<long long>(c[1]) << 16) ^ c[2]);
    }
};

// Builds the mesh from tinyobjloader's faces, matched in order to the scanned face lines
// (for messages): one mesh vertex per (v, vt, vn) combination.
class ObjMeshBuilder {
  public:
    ObjMeshBuilder(const tinyobj::attrib_t& attrib, const Scan& scan, const std::string& name,
                   const ObjMaterialLookup& material, Diagnostics& diags)
        : attrib_(attrib),
          scan_(scan),
          name_(name),
          material_(material),
          diags_(diags),
          vertex_count_(static_cast<int>(attrib.vertices.size() / 3)),
          texcoord_count_(static_cast<int>(attrib.texcoords.size() / 2)),
          normal_count_(static_cast<int>(attrib.normals.size() / 3)),
          material_slot_(scan.materials.size(), kUnresolved) {
        combos_.reserve(static_cast<std::size_t>(vertex_count_) * 2);
        mesh_.positions.reserve(static_cast<std::size_t>(vertex_count_));
        mesh_.triangles.reserve(scan.faces.size());
        mesh_.materials.reserve(scan.faces.size());
    }

    // The shape's faces; false when they do not match the scanned lines (reported at `at`).
    bool add_shape(const tinyobj::shape_t& shape, const SourceLoc& at) {
        std::size_t offset = 0;
        for (unsigned char count : shape.mesh.num_face_vertices) {
            if (face_index_ >= scan_.faces.size() || scan_.faces[face_index_].count != count) {
                diags_.error(at, "OBJ file \"" + name_ + "\": faces could not be matched to lines");
                return false;
            }
            const FaceLine& line = scan_.faces[face_index_++];
            const bool good = face_loop(shape, offset, line);
            offset += count;
            if (good) add_face(material_of(line));
        }
        return true;
    }

    // The warnings about the whole file, then the mesh with its normals and uvs.
    Mesh finish(const SourceLoc& at) {
        if (mesh_.triangles.empty())
            diags_.warning(at, "OBJ file \"" + name_ + "\" has no faces with area");
        if (any_normal_ && missing_normal_)
            diags_.warning(at, "OBJ file \"" + name_ +
                                   "\": some face vertices have normals and some do not; normals "
                                   "are ignored");
        if (any_uv_ && missing_uv_)
            diags_.warning(at, "OBJ file \"" + name_ +
                                   "\": some face vertices have texture coordinates and some do "
                                   "not; the missing ones are (0, 0)");
        for (const std::array<int, 3>& key : combo_of_) {
            if (any_normal_ && !missing_normal_) {
                const float* n = &attrib_.normals[3 * static_cast<std::size_t>(key[2])];
                mesh_.normals.emplace_back(n[0], n[1], n[2]);
            }
            if (any_uv_) {
                if (key[1] < 0) {
                    mesh_.uvs.emplace_back(0.0f);
                } else {
                    const float* t = &attrib_.texcoords[2 * static_cast<std::size_t>(key[1])];
                    mesh_.uvs.emplace_back(t[0], t[1]);
                }
            }
        }
        return std::move(mesh_);
    }

  private:
    static constexpr std::int32_t kUnresolved = std::numeric_limits<std::int32_t>::min();

    // The face's vertices into loop_, each made a mesh vertex; false (reported) when an index
    // is out of range.
    bool face_loop(const tinyobj::shape_t& shape, std::size_t offset, const FaceLine& line) {
        loop_.clear();
        bool bad = false;
        for (std::uint32_t c = 0; c < line.count; ++c) {
            const tinyobj::index_t& ix = shape.mesh.indices[offset + c];
            const int col = scan_.cols[line.first_col + c];
            // tinyobjloader resolves relative indices; -1 means "none" for vt and vn.
            bool ok = check_index(ix.vertex_index, vertex_count_, false, "vertex", "vertices",
                                  line.line, col);
            ok = check_index(ix.texcoord_index, texcoord_count_, true, "texture coordinate",
                             "texture coordinates", line.line, col) &&
                 ok;
            ok = check_index(ix.normal_index, normal_count_, true, "normal", "normals", line.line,
                             col) &&
                 ok;
            if (!ok) {
                bad = true;
                continue;
            }
            loop_.push_back(mesh_vertex({ix.vertex_index, ix.texcoord_index, ix.normal_index}));
        }
        return !bad;
    }

    // A resolved index of the face vertex at `line`, `col`; false (reported) when out of range.
    bool check_index(int index, int size, bool optional, const char* what, const char* plural,
                     int line, int col) {
        if ((optional && index == -1) || (index >= 0 && index < size)) return true;
        std::string message(what);
        message += index >= 0
                       ? " index " + std::to_string(index + 1) + " is out of range (the file has " +
                             std::to_string(size) + " " + plural + ")"
                       : " index (relative) reaches before the first one";
        diags_.error({name_, line, col}, message);
        return false;
    }

    // The mesh vertex of a (v, vt, vn) combination, added when new.
    std::uint32_t mesh_vertex(const std::array<int, 3>& key) {
        auto [it, inserted] =
            combos_.emplace(key, static_cast<std::uint32_t>(mesh_.positions.size()));
        if (inserted) {
            const float* p = &attrib_.vertices[3 * static_cast<std::size_t>(key[0])];
            mesh_.positions.emplace_back(p[0], p[1], p[2]);
            combo_of_.push_back(key);
            (key[2] >= 0 ? any_normal_ : missing_normal_) = true;
            (key[1] >= 0 ? any_uv_ : missing_uv_) = true;
        }
        return it->second;
    }

    std::int32_t material_of(const FaceLine& line) {
        if (line.material < 0) return Mesh::kInstanceMaterial;
        std::int32_t& cached = material_slot_[static_cast<std::size_t>(line.material)];
        if (cached == kUnresolved)
            cached = material_(scan_.materials[static_cast<std::size_t>(line.material)]);
        return cached;
    }

    // loop_'s triangles: a triangle is its own triangulation, unless it has no area.
    void add_face(std::int32_t material) {
        if (loop_.size() == 3) {
            const glm::vec3 e = glm::cross(mesh_.positions[loop_[1]] - mesh_.positions[loop_[0]],
                                           mesh_.positions[loop_[2]] - mesh_.positions[loop_[0]]);
            if (e == glm::vec3(0.0f)) return;
            mesh_.triangles.emplace_back(loop_[0], loop_[1], loop_[2]);
            mesh_.materials.push_back(material);
            return;
        }
        for (const glm::uvec3& t : triangulate_polygon(mesh_.positions, loop_)) {
            mesh_.triangles.push_back(t);
            mesh_.materials.push_back(material);
        }
    }

    const tinyobj::attrib_t& attrib_;
    const Scan& scan_;
    const std::string& name_;
    const ObjMaterialLookup& material_;
    Diagnostics& diags_;
    const int vertex_count_, texcoord_count_, normal_count_;
    Mesh mesh_;
    std::unordered_map<std::array<int, 3>, std::uint32_t, ComboHash> combos_;
    std::vector<std::array<int, 3>> combo_of_;  // per mesh vertex
    std::vector<std::int32_t> material_slot_;   // per scanned material name
    std::vector<std::uint32_t> loop_;           // the current face's mesh vertices
    std::size_t face_index_ = 0;
    bool any_normal_ = false, missing_normal_ = false, any_uv_ = false, missing_uv_ = false;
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
    if (!parse_obj(*text, name, at, diags, attrib, shapes)) return std::nullopt;
    const int errors_before = diags.error_count();
    ObjMeshBuilder builder(attrib, scan, name, material, diags);
    for (const tinyobj::shape_t& shape : shapes)
        if (!builder.add_shape(shape, at)) return std::nullopt;
    if (diags.error_count() > errors_before) {
        diags.note(at, "in the OBJ file loaded here");
        return std::nullopt;
    }
    return builder.finish(at);
}

}  // namespace fbtrace::render
