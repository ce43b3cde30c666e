// OBJ meshes through tinyobjloader (the project's only include of it), our triangulator and
// our own line scan, which gives every face and vertex its line for messages. Big files are
// read in chunks in parallel (tinyobjloader's callback API per chunk, joined in file order);
// any file that chunked reading declines, and every error, takes the sequential path.
#include "renderer/obj_loader.h"

#include <tbb/parallel_for.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <istream>
#include <limits>
#include <streambuf>
#include <unordered_map>

#include "renderer/limits.h"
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
    // The stream only reads: the get area may point at read-only (mapped) bytes.
    explicit ViewBuf(std::string_view text) {
        char* first = const_cast<char*>(text.data());
        setg(first, first, first + text.size());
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
std::string_view next_line(std::string_view text, std::size_t& pos) {
    std::size_t end = pos;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r')
        ++end;
    const std::string_view row(text.data() + pos, end - pos);
    pos = end;
    if (pos < text.size() && text[pos++] == '\r' && pos < text.size() && text[pos] == '\n') ++pos;
    return row;
}

// False for a coordinate the scan reports: from_chars reads "nan" and "inf" too, and reports
// overflow (and underflow) as out of range.
bool finite_coordinate(std::string_view number) {
    double value = 0;
    const auto parsed = std::from_chars(number.data(), number.data() + number.size(), value);
    return !((parsed.ec == std::errc() && !std::isfinite(value)) ||
             parsed.ec == std::errc::result_out_of_range);
}

// The numbers of a `v`, `vt` or `vn` line from `at`: each must be finite.
void scan_coordinates(std::string_view row, std::size_t at, std::string_view key,
                      const std::string& path, int line, Diagnostics& diags) {
    for (;;) {
        at = skip_blanks(row, at);
        if (at >= row.size() || row[at] == '#') break;
        const std::size_t stop = word_end(row, at);
        const std::string_view number = row.substr(at, stop - at);
        if (!finite_coordinate(number)) {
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
int scan_usemtl(std::string_view row, std::size_t at, std::vector<std::string>& materials) {
    const std::size_t first = skip_blanks(row, at);
    std::size_t last = row.size();
    while (last > first && is_blank(row[last - 1]))
        --last;
    const std::string_view name = row.substr(first, last - first);
    int material = -1;
    for (std::size_t m = 0; m < materials.size(); ++m)
        if (materials[m] == name) material = static_cast<int>(m);
    if (material < 0 && !name.empty()) {
        material = static_cast<int>(materials.size());
        materials.emplace_back(name);
    }
    return material;
}

// Reads the text the way tinyobjloader does (lines end at \n, \r\n or \r; keywords "v",
// "vt", "vn", "f", "usemtl"), checking what tinyobjloader would accept silently: numbers
// that are not finite, index 0, faces of fewer than 3 or more than 255 vertices.
bool scan_obj(std::string_view text, const std::string& path, Diagnostics& diags, Scan& out) {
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
            material = scan_usemtl(row, key_end, out.materials);
    }
    return diags.error_count() == errors_before;
}

// The text parsed by tinyobjloader (its throws are caught here); false after reporting.
bool parse_obj(std::string_view text, const std::string& name, const SourceLoc& at,
               Diagnostics& diags, tinyobj::attrib_t& attrib,
               std::vector<tinyobj::shape_t>& shapes) {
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

// One kind of vertex data (v, vt or vn) as consecutive pieces: the whole file's array for the
// sequential parse, one array per chunk for the chunked one (read in place, never joined).
struct AttributePieces {
    int components = 3;
    std::vector<const float*> data;
    std::vector<int> first;  // the file index of each piece's first element
    int count = 0;

    void add(const float* piece, int size) {
        data.push_back(piece);
        first.push_back(count);
        count += size;
    }
    // The components of element `index` (0 <= index < count).
    const float* at(int index) const {
        const std::size_t p =
            static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), index) -
                                     first.begin()) -
            1;
        return data[p] +
               static_cast<std::size_t>(components) * static_cast<std::size_t>(index - first[p]);
    }
};

// The vertex data the builder reads.
struct ObjAttributes {
    AttributePieces positions{3, {}, {}, 0};
    AttributePieces texcoords{2, {}, {}, 0};
    AttributePieces normals{3, {}, {}, 0};
};

// Where a face's messages point: its line and its vertex references' columns. Faces of the
// chunked parse have none: an error there sends the file to the sequential parse.
struct FaceText {
    int line = 0;
    const int* cols = nullptr;
};

// Builds the mesh from faces given in file order: one mesh vertex per (v, vt, vn)
// combination, numbered in order of first use.
class ObjMeshBuilder {
  public:
    ObjMeshBuilder(const ObjAttributes& attributes, std::vector<std::string> materials,
                   std::size_t face_count, const std::string& name,
                   const ObjMaterialLookup& material, Diagnostics& diags)
        : attributes_(attributes),
          materials_(std::move(materials)),
          name_(name),
          material_(material),
          diags_(diags),
          material_slot_(materials_.size(), kUnresolved),
          first_combo_(static_cast<std::size_t>(attributes.positions.count)) {
        // One place more than needed: Embree then reads the arrays in place (its 16-byte load
        // of the last element).
        mesh_.positions.reserve(static_cast<std::size_t>(attributes.positions.count) + 1);
        mesh_.triangles.reserve(face_count + 1);  // + 1: see mesh_.positions
        mesh_.materials.reserve(face_count);
    }

    // One face: `count` resolved references, its text (nullptr: report nothing) and its
    // material (an index into the materials, -1: none). False when an index is out of range.
    bool add_face(const tinyobj::index_t* refs, std::uint32_t count, const FaceText* text,
                  int material) {
        if (!face_loop(refs, count, text)) return false;
        add_triangles(material_of(material));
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
        const bool normals = any_normal_ && !missing_normal_;
        if (normals) mesh_.normals.reserve(combo_of_.size());
        if (any_uv_) mesh_.uvs.reserve(combo_of_.size());
        for (const std::array<int, 3>& key : combo_of_) {
            if (normals) {
                const float* n = attributes_.normals.at(key[2]);
                mesh_.normals.emplace_back(n[0], n[1], n[2]);
            }
            if (any_uv_) {
                if (key[1] < 0) {
                    mesh_.uvs.emplace_back(0.0f);
                } else {
                    const float* t = attributes_.texcoords.at(key[1]);
                    mesh_.uvs.emplace_back(t[0], t[1]);
                }
            }
        }
        return std::move(mesh_);
    }

  private:
    static constexpr std::int32_t kUnresolved = std::numeric_limits<std::int32_t>::min();
    static constexpr std::uint32_t kNoVertex = std::numeric_limits<std::uint32_t>::max();

    // The first (vt, vn) combination seen with a position and its mesh vertex: most files use
    // one per position, so the hash map holds only the others.
    struct FirstCombo {
        int texcoord = -1;
        int normal = -1;
        std::uint32_t vertex = kNoVertex;
    };

    // The face's vertices into loop_, each made a mesh vertex; false when an index is out of
    // range (reported when the face has its text).
    bool face_loop(const tinyobj::index_t* refs, std::uint32_t count, const FaceText* text) {
        loop_.clear();
        bool bad = false;
        for (std::uint32_t c = 0; c < count; ++c) {
            const tinyobj::index_t& ix = refs[c];
            // tinyobjloader resolves relative indices; -1 means "none" for vt and vn.
            bool ok = check_index(ix.vertex_index, attributes_.positions.count, false, "vertex",
                                  "vertices", text, c);
            ok = check_index(ix.texcoord_index, attributes_.texcoords.count, true,
                             "texture coordinate", "texture coordinates", text, c) &&
                 ok;
            ok = check_index(ix.normal_index, attributes_.normals.count, true, "normal", "normals",
                             text, c) &&
                 ok;
            if (!ok) {
                bad = true;
                continue;
            }
            loop_.push_back(mesh_vertex({ix.vertex_index, ix.texcoord_index, ix.normal_index}));
        }
        return !bad;
    }

    // A resolved index of reference `c` of a face; false (reported if the face has its text)
    // when out of range.
    bool check_index(int index, int size, bool optional, const char* what, const char* plural,
                     const FaceText* text, std::uint32_t c) {
        if ((optional && index == -1) || (index >= 0 && index < size)) return true;
        if (!text) return false;
        std::string message(what);
        message += index >= 0
                       ? " index " + std::to_string(index + 1) + " is out of range (the file has " +
                             std::to_string(size) + " " + plural + ")"
                       : " index (relative) reaches before the first one";
        diags_.error({name_, text->line, text->cols[c]}, message);
        return false;
    }

    // The mesh vertex of a (v, vt, vn) combination, added when new.
    std::uint32_t mesh_vertex(const std::array<int, 3>& key) {
        FirstCombo& first = first_combo_[static_cast<std::size_t>(key[0])];
        if (first.vertex != kNoVertex && first.texcoord == key[1] && first.normal == key[2])
            return first.vertex;
        if (first.vertex == kNoVertex) {
            first = {key[1], key[2], new_vertex(key)};
            return first.vertex;
        }
        auto [it, inserted] = combos_.emplace(key, kNoVertex);
        if (inserted) it->second = new_vertex(key);
        return it->second;
    }

    std::uint32_t new_vertex(const std::array<int, 3>& key) {
        const float* p = attributes_.positions.at(key[0]);
        mesh_.positions.emplace_back(p[0], p[1], p[2]);
        combo_of_.push_back(key);
        (key[2] >= 0 ? any_normal_ : missing_normal_) = true;
        (key[1] >= 0 ? any_uv_ : missing_uv_) = true;
        return static_cast<std::uint32_t>(mesh_.positions.size() - 1);
    }

    std::int32_t material_of(int material) {
        if (material < 0) return Mesh::kInstanceMaterial;
        std::int32_t& cached = material_slot_[static_cast<std::size_t>(material)];
        if (cached == kUnresolved)
            cached = material_(materials_[static_cast<std::size_t>(material)]);
        return cached;
    }

    // loop_'s triangles: a triangle is its own triangulation, unless it has no area.
    void add_triangles(std::int32_t material) {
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

    const ObjAttributes& attributes_;
    const std::vector<std::string> materials_;  // usemtl names in order of first appearance
    const std::string& name_;
    const ObjMaterialLookup& material_;
    Diagnostics& diags_;
    Mesh mesh_;
    std::vector<std::int32_t> material_slot_;  // per material name
    std::vector<FirstCombo> first_combo_;      // per position
    std::unordered_map<std::array<int, 3>, std::uint32_t, ComboHash> combos_;
    std::vector<std::array<int, 3>> combo_of_;  // per mesh vertex
    std::vector<std::uint32_t> loop_;           // the current face's mesh vertices
    bool any_normal_ = false, missing_normal_ = false, any_uv_ = false, missing_uv_ = false;
};

// ---- The chunked parse: the file cut at line ends, each piece read by tinyobjloader's
// callback API and by a light scan in parallel, then joined in file order. It takes only files
// whose every face reference is plain (see plain_ref) and whose numbers are finite; anything
// else, and every error, goes to the sequential parse, which reports it as it always has.

constexpr int kInherited = -2;  // a chunk's faces before its first usemtl

// The fields of a reference that counted back (negative index), to shift by the data of the
// chunks before.
struct RelativeRef {
    std::uint32_t ref = 0;
    std::uint8_t fields = 0;  // 1: v, 2: vt, 4: vn
};

struct ObjChunk {
    std::string_view text;
    // From tinyobjloader.
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> texcoords;
    std::vector<tinyobj::index_t> refs;  // resolved; relative ones from this chunk's own data
    std::vector<std::uint8_t> counts;    // references per face
    std::vector<RelativeRef> relative;
    // From the light scan.
    std::vector<std::uint8_t> scanned_counts;
    std::vector<int> face_materials;  // per face: an index into `materials`, -1, kInherited
    std::vector<std::string> materials;
    int final_material = kInherited;
    std::size_t vertex_lines = 0, ref_count = 0;
    bool declined = false;  // the sequential parse must read the file
};

using ObjChunks = std::vector<ObjChunk>;

// A coordinate the scan surely accepts without from_chars: short, digits, '.' and '-' only.
bool plain_number(std::string_view number) {
    if (number.size() > 20) return false;
    for (char c : number)
        if (!((c >= '0' && c <= '9') || c == '.' || c == '-')) return false;
    return true;
}

// The light scan's view of a `v`, `vt` or `vn` line: true when scan_coordinates would not
// report it.
bool plain_coordinates(std::string_view row, std::size_t at) {
    for (;;) {
        at = skip_blanks(row, at);
        if (at >= row.size() || row[at] == '#') return true;
        const std::size_t stop = word_end(row, at);
        const std::string_view number = row.substr(at, stop - at);
        if (!plain_number(number) && !finite_coordinate(number)) return false;
        at = stop;
    }
}

// A non-zero decimal index of at most 9 digits, optionally negative.
bool plain_index(std::string_view field) {
    const std::size_t digits_at = !field.empty() && field[0] == '-' ? 1 : 0;
    const std::size_t digits = field.size() - digits_at;
    if (digits == 0 || digits > 9) return false;
    bool nonzero = false;
    for (std::size_t i = digits_at; i < field.size(); ++i) {
        if (field[i] < '0' || field[i] > '9') return false;
        nonzero = nonzero || field[i] != '0';
    }
    return nonzero;
}

// v, v/vt, v//vn or v/vt/vn with plain indices: tinyobjloader's LoadObj and callback API and
// our scan read such a reference alike and accept it.
bool plain_ref(std::string_view ref) {
    std::string_view fields[3];
    std::size_t n = 0, p = 0;
    for (;;) {
        const std::size_t q = ref.find('/', p);
        if (n == 3) return false;
        fields[n++] = ref.substr(p, q == std::string_view::npos ? q : q - p);
        if (q == std::string_view::npos) break;
        p = q + 1;
    }
    if (!plain_index(fields[0])) return false;
    if (n == 2) return plain_index(fields[1]);
    if (n == 3) return (fields[1].empty() || plain_index(fields[1])) && plain_index(fields[2]);
    return true;
}

// The references of an `f` line, or -1 unless every one is plain (a comment on the line
// counts as not plain: tinyobjloader reads it as a reference).
int plain_face(std::string_view row, std::size_t at) {
    int count = 0;
    for (;;) {
        at = skip_blanks(row, at);
        if (at >= row.size()) return count;
        const std::size_t stop = word_end(row, at);
        if (!plain_ref(row.substr(at, stop - at))) return -1;
        ++count;
        at = stop;
    }
}

// The light scan of a chunk: faces' reference counts and materials, and whether the file
// needs the sequential parse (the checks of scan_obj, and lines LoadObj checks itself).
void scan_chunk(ObjChunk& c) {
    int material = kInherited;
    std::size_t pos = 0;
    while (pos < c.text.size() && !c.declined) {
        const std::string_view row = next_line(c.text, pos);
        const std::size_t key_at = skip_blanks(row, 0);
        const std::size_t key_end = word_end(row, key_at);
        const std::string_view key = row.substr(key_at, key_end - key_at);
        if (key == "v" || key == "vt" || key == "vn") {
            ++c.vertex_lines;
            c.declined = !plain_coordinates(row, key_end);
        } else if (key == "f") {
            const int count = plain_face(row, key_end);
            c.declined = count < 3 || count > 255;
            c.scanned_counts.push_back(static_cast<std::uint8_t>(count));
            c.face_materials.push_back(material);
            c.ref_count += static_cast<std::size_t>(count);
        } else if (key == "usemtl") {
            material = scan_usemtl(row, key_end, c.materials);
        } else if (key == "l" || key == "p" || key == "vw") {
            c.declined = true;
        }
    }
    c.final_material = material;
}

// A raw index from tinyobjloader's callback: 0-based, -1 for none, relative ones from the
// chunk's own `local_count` (marked in `fields`).
int resolve_raw(int raw, std::size_t local_count, std::uint8_t bit, std::uint8_t& fields) {
    if (raw > 0) return raw - 1;
    if (raw == 0) return -1;  // not written (the light scan declines a written 0)
    fields |= bit;
    return static_cast<int>(local_count) + raw;
}

void on_vertex(void* chunk, float x, float y, float z, float) {
    static_cast<ObjChunk*>(chunk)->positions.emplace_back(x, y, z);
}
void on_normal(void* chunk, float x, float y, float z) {
    static_cast<ObjChunk*>(chunk)->normals.emplace_back(x, y, z);
}
void on_texcoord(void* chunk, float x, float y, float) {
    static_cast<ObjChunk*>(chunk)->texcoords.emplace_back(x, y);
}
void on_face(void* chunk, tinyobj::index_t* refs, int count) {
    ObjChunk& c = *static_cast<ObjChunk*>(chunk);
    if (count > 255) c.declined = true;
    c.counts.push_back(static_cast<std::uint8_t>(count));
    for (int i = 0; i < count; ++i) {
        tinyobj::index_t r = refs[i];
        std::uint8_t fields = 0;
        if (r.vertex_index == 0) c.declined = true;
        r.vertex_index = resolve_raw(r.vertex_index, c.positions.size(), 1, fields);
        r.texcoord_index = resolve_raw(r.texcoord_index, c.texcoords.size(), 2, fields);
        r.normal_index = resolve_raw(r.normal_index, c.normals.size(), 4, fields);
        if (fields) c.relative.push_back({static_cast<std::uint32_t>(c.refs.size()), fields});
        c.refs.push_back(r);
    }
}

// The chunk's light scan, then tinyobjloader's parse of it (its throws decline the file).
void parse_chunk(ObjChunk& c) {
    scan_chunk(c);
    if (c.declined) return;
    c.positions.reserve(c.vertex_lines);
    c.refs.reserve(c.ref_count);
    c.counts.reserve(c.scanned_counts.size());
    tinyobj::callback_t callbacks;
    callbacks.vertex_cb = on_vertex;
    callbacks.normal_cb = on_normal;
    callbacks.texcoord_cb = on_texcoord;
    callbacks.index_cb = on_face;
    try {
        ViewBuf view(c.text);
        std::istream in(&view);
        if (!tinyobj::LoadObjWithCallback(in, callbacks, &c)) c.declined = true;
    } catch (const std::exception&) {
        c.declined = true;
    }
    c.declined = c.declined || c.counts != c.scanned_counts;
}

// The text cut after the first line end at or past every `chunk_bytes`, each piece parsed
// (in parallel; the pieces depend only on the text, not on the thread count).
ObjChunks parse_chunks(std::string_view text, std::size_t chunk_bytes) {
    ObjChunks chunks;
    for (std::size_t start = 0; start < text.size();) {
        std::size_t end =
            text.find('\n', std::min(text.size(), start + std::max<std::size_t>(chunk_bytes, 1)));
        end = end == std::string_view::npos ? text.size() : end + 1;
        chunks.emplace_back().text = text.substr(start, end - start);
        start = end;
    }
    tbb::parallel_for(std::size_t(0), chunks.size(),
                      [&](std::size_t i) { parse_chunk(chunks[i]); });
    return chunks;
}

// The floats of a chunk's vertex data; nullptr for none (data() of an empty vector may be
// null, and naming a member through it is undefined: a fuzzed file without "vt").
template <class Vec>
const float* components(const std::vector<Vec>& v) {
    return v.empty() ? nullptr : &v.front().x;
}

// Shifts the relative references of every chunk by the data of the chunks before it, and
// gives the builder the chunks' vertex data in place. False when a chunk was declined.
bool join_chunks(ObjChunks& chunks, ObjAttributes& attributes) {
    for (ObjChunk& c : chunks) {
        if (c.declined) return false;
        const int before[3] = {attributes.positions.count, attributes.texcoords.count,
                               attributes.normals.count};
        for (const RelativeRef& r : c.relative) {
            tinyobj::index_t& ix = c.refs[r.ref];
            if (r.fields & 1) ix.vertex_index += before[0];
            if (r.fields & 2) ix.texcoord_index += before[1];
            if (r.fields & 4) ix.normal_index += before[2];
        }
        attributes.positions.add(components(c.positions), static_cast<int>(c.positions.size()));
        attributes.texcoords.add(components(c.texcoords), static_cast<int>(c.texcoords.size()));
        attributes.normals.add(components(c.normals), static_cast<int>(c.normals.size()));
    }
    return true;
}

// The usemtl names of every chunk in order of first appearance; `global_of[c][m]` is the
// index of chunk c's name m.
std::vector<std::string> join_materials(const ObjChunks& chunks,
                                        std::vector<std::vector<int>>& global_of) {
    std::vector<std::string> names;
    for (const ObjChunk& c : chunks) {
        std::vector<int>& map = global_of.emplace_back();
        for (const std::string& name : c.materials) {
            const auto it = std::find(names.begin(), names.end(), name);
            map.push_back(static_cast<int>(it - names.begin()));
            if (it == names.end()) names.push_back(name);
        }
    }
    return names;
}

// The mesh of the chunked parse; nullopt when the sequential parse must read the file (a
// declined chunk, an index out of range), with nothing reported.
std::optional<Mesh> build_from_chunks(ObjChunks& chunks, const std::string& name,
                                      const ObjMaterialLookup& material, const SourceLoc& at,
                                      Diagnostics& diags) {
    ObjAttributes attributes;
    if (!join_chunks(chunks, attributes)) return std::nullopt;
    std::vector<std::vector<int>> global_of;
    std::vector<std::string> materials = join_materials(chunks, global_of);
    std::size_t faces = 0;
    for (const ObjChunk& c : chunks)
        faces += c.counts.size();
    ObjMeshBuilder builder(attributes, std::move(materials), faces, name, material, diags);
    int current = -1;
    const auto global = [&](std::size_t chunk, int local) {
        return local == kInherited ? current : local < 0 ? -1 : global_of[chunk][local];
    };
    for (std::size_t ci = 0; ci < chunks.size(); ++ci) {
        const ObjChunk& c = chunks[ci];
        std::size_t offset = 0;
        for (std::size_t f = 0; f < c.counts.size(); ++f) {
            if (!builder.add_face(c.refs.data() + offset, c.counts[f], nullptr,
                                  global(ci, c.face_materials[f])))
                return std::nullopt;
            offset += c.counts[f];
        }
        current = global(ci, c.final_material);
    }
    return builder.finish(at);
}

// The file read whole by tinyobjloader's LoadObj after our scan, which gives every face its
// line for messages: the reference path, and the one for files the chunked parse declines.
std::optional<Mesh> load_sequential(std::string_view text, const std::string& name,
                                    const ObjMaterialLookup& material, const SourceLoc& at,
                                    Diagnostics& diags) {
    Scan scan;
    if (!scan_obj(text, name, diags, scan)) {
        diags.note(at, "in the OBJ file loaded here");
        return std::nullopt;
    }
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    if (!parse_obj(text, name, at, diags, attrib, shapes)) return std::nullopt;
    ObjAttributes attributes;
    attributes.positions.add(attrib.vertices.data(), static_cast<int>(attrib.vertices.size() / 3));
    attributes.texcoords.add(attrib.texcoords.data(),
                             static_cast<int>(attrib.texcoords.size() / 2));
    attributes.normals.add(attrib.normals.data(), static_cast<int>(attrib.normals.size() / 3));
    const int errors_before = diags.error_count();
    ObjMeshBuilder builder(attributes, scan.materials, scan.faces.size(), name, material, diags);
    std::size_t face_index = 0;
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (unsigned char count : shape.mesh.num_face_vertices) {
            if (face_index >= scan.faces.size() || scan.faces[face_index].count != count) {
                diags.error(at, "OBJ file \"" + name + "\": faces could not be matched to lines");
                return std::nullopt;
            }
            const FaceLine& line = scan.faces[face_index++];
            const FaceText face_text{line.line, scan.cols.data() + line.first_col};
            builder.add_face(shape.mesh.indices.data() + offset, count, &face_text, line.material);
            offset += count;
        }
    }
    if (diags.error_count() > errors_before) {
        diags.note(at, "in the OBJ file loaded here");
        return std::nullopt;
    }
    return builder.finish(at);
}

}  // namespace

std::optional<Mesh> load_obj(const std::filesystem::path& path, const ObjMaterialLookup& material,
                             const SourceLoc& at, Diagnostics& diags,
                             const ObjReadSettings& settings) {
    const std::string name = path.string();
    std::error_code ec;
    if (const std::uintmax_t size = std::filesystem::file_size(path, ec);
        !ec && size > settings.max_bytes) {
        diags.error(at, "OBJ file \"" + name + "\" is " + readable_bytes(size) +
                            ", more than the limit of " + readable_bytes(settings.max_bytes) +
                            settings.limit_note);
        return std::nullopt;
    }
    std::optional<MappedText> mapped = MappedText::map(path);
    std::optional<std::string> read;
    if (!mapped) {
        std::string reason;
        read = read_text_file(path, reason);
        if (!read) {
            diags.error(at, "cannot read OBJ file \"" + name + "\": " + reason);
            return std::nullopt;
        }
    }
    const std::string_view text = mapped ? mapped->text() : std::string_view(*read);
    if (settings.chunked) *settings.chunked = false;
    if (!settings.sequential) {
        ObjChunks chunks = parse_chunks(text, settings.chunk_bytes);
        if (std::optional<Mesh> mesh = build_from_chunks(chunks, name, material, at, diags)) {
            if (settings.chunked) *settings.chunked = true;
            return mesh;
        }
    }
    return load_sequential(text, name, material, at, diags);
}

}  // namespace fbtrace::render
