// The chunked OBJ parse gives what the sequential one gives: the same mesh, the same messages
// and the same material lookups, whatever the chunk size, on files with every awkward form.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "renderer/obj_loader.h"
#include "tests/support/test_support.h"

namespace fbtrace::render {
namespace {

const SourceLoc kAt{"scene.mi", 4, 5};

struct Result {
    std::optional<Mesh> mesh;
    std::string messages;
    std::vector<std::string> asked;  // material lookups in order
    bool chunked = false;
};

Result load_with(const std::filesystem::path& file, const ObjReadSettings& base) {
    Result r;
    ObjReadSettings settings = base;
    settings.chunked = &r.chunked;
    Diagnostics diags;
    r.mesh = load_obj(
        file,
        [&](const std::string& name) {
            r.asked.push_back(name);
            return name == "red" ? Mesh::kNamedMaterialBase - 1 : Mesh::kInstanceMaterial;
        },
        kAt, diags, settings);
    r.messages = diags.format();
    return r;
}

void expect_same(const Result& a, const Result& b, const std::string& what) {
    EXPECT_EQ(a.messages, b.messages) << what;
    EXPECT_EQ(a.asked, b.asked) << what;
    ASSERT_EQ(a.mesh.has_value(), b.mesh.has_value()) << what;
    if (!a.mesh) return;
    EXPECT_EQ(a.mesh->positions, b.mesh->positions) << what;
    EXPECT_EQ(a.mesh->normals, b.mesh->normals) << what;
    EXPECT_EQ(a.mesh->uvs, b.mesh->uvs) << what;
    EXPECT_EQ(a.mesh->triangles, b.mesh->triangles) << what;
    EXPECT_EQ(a.mesh->materials, b.mesh->materials) << what;
}

// Loads `text` sequentially and in chunks of several sizes (1 byte: every line its own chunk);
// true when the chunked parse built the mesh at every size.
bool chunked_equals_sequential(const std::string& text) {
    test::TempDir dir;
    test::write_text(dir / "m.obj", text);
    ObjReadSettings sequential;
    sequential.sequential = true;
    const Result reference = load_with(dir / "m.obj", sequential);
    bool always_chunked = true;
    for (std::size_t bytes :
         {std::size_t(1), std::size_t(7), std::size_t(16), std::size_t(64), std::size_t(1) << 20}) {
        ObjReadSettings settings;
        settings.chunk_bytes = bytes;
        const Result r = load_with(dir / "m.obj", settings);
        expect_same(reference, r, "chunks of " + std::to_string(bytes) + " bytes");
        always_chunked = always_chunked && r.chunked;
    }
    return always_chunked;
}

const char* kQuad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

TEST(ObjChunked, RelativeIndicesReachIntoEarlierChunks) {
    EXPECT_TRUE(chunked_equals_sequential(std::string(kQuad) +
                                          "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
                                          "f -4/-3/-1 -3/-2/-1 -2/-1/-1\nv 2 2 0\nf -1 -3 -4\n"
                                          "f 1//-1 2//-1 -1//1\n"));
}

TEST(ObjChunked, GroupsObjectsAndMaterials) {
    EXPECT_TRUE(chunked_equals_sequential(
        std::string(kQuad) +
        "g a\nf 1 2 3\nusemtl red\no b\nf 1 3 4\nusemtl  other  \nf 2 3 4\ns 1\n"
        "usemtl\nf 1 2 4\nusemtl red\ng c d\nf 4 3 2\nusemtl other\nf 3 2 1\n"));
}

TEST(ObjChunked, CommentsBlankLinesAndLineEnds) {
    EXPECT_TRUE(
        chunked_equals_sequential("# header\r\nv 0 0 0 # a comment\r\n\r\n   \tv 1 0 0\r"
                                  "v 0 1 0\n\n# f 1 2 3\nf 1 2 3\r\nf 3 2 1"));
}

TEST(ObjChunked, FacesBeforeTheirVertices) {
    EXPECT_TRUE(chunked_equals_sequential("f 1 2 3\nf 1 3 4\n" + std::string(kQuad) + "f 4 3 2\n"));
}

TEST(ObjChunked, LongLinesSpanChunkBoundaries) {
    std::string text;
    std::string polygon = "f";
    for (int i = 0; i < 200; ++i) {
        const double a = 6.283185307179586 * i / 200;
        text.append("v ").append(std::to_string(std::cos(a))).append(" ");
        text.append(std::to_string(std::sin(a))).append(" 0.").append(72, '0').append("\n");
        polygon.append(" ").append(std::to_string(i + 1));
    }
    EXPECT_TRUE(chunked_equals_sequential(text + polygon + "\n" + polygon + "\n"));
}

TEST(ObjChunked, MixedAttributesWarnAlike) {
    EXPECT_TRUE(chunked_equals_sequential(std::string(kQuad) +
                                          "vn 0 0 1\nvt 0 0\nf 1//1 2//1 3//1\nf 1 3 4\n"
                                          "f 1/1 2/1 3/1\nv 5 5 5\nf 1 1 1\n"));
}

TEST(ObjChunked, NoFaces) {
    EXPECT_TRUE(chunked_equals_sequential("v 0 0 0\n# nothing else"));
}

// What only the sequential parse takes (it reports errors at their lines, and tinyobjloader's
// own failures): the chunked one declines, with nothing reported twice.
TEST(ObjChunked, DeclinedFilesGiveTheSequentialMessages) {
    const std::vector<std::string> declined = {
        std::string(kQuad) + "f 1 2 3 \\\n4\n",      // a line continuation
        std::string(kQuad) + "f 1 2 3 # comment\n",  // a comment after a face
        std::string(kQuad) + "f 1/0 2 3\nf 1 2\n",   // index 0, a short face
        std::string(kQuad) + "f 1/ 2 3\n",           // an empty texture index
        std::string(kQuad) + "f +1 2 3\n",           // a sign tinyobjloader reads
        std::string(kQuad) + "vt 0 inf\nvn 1e999 0 0\nv 1e-400 0 0\nf 1 2 3\n",
        std::string(kQuad) + "f 1 2 9\nf 1 2 -9\nvt 0 0\nf 1/2 2/1 3/1\n",  // out of range
        std::string(kQuad) + "l 1 0\nf 1 2 3\n",  // a line LoadObj rejects
        std::string(kQuad) + "f 1 2\n",
        std::string(kQuad) + "f\n",
    };
    for (const std::string& text : declined)
        EXPECT_FALSE(chunked_equals_sequential(text)) << text;
}

TEST(ObjChunked, TheBlobMeshEqualsTheSequentialParse) {
    const std::filesystem::path blob =
        std::filesystem::path(FBTRACE_SOURCE_DIR) / "scenes" / "meshes" / "blob.obj";
    ObjReadSettings sequential;
    sequential.sequential = true;
    const Result reference = load_with(blob, sequential);
    ASSERT_TRUE(reference.mesh.has_value()) << reference.messages;
    for (std::size_t bytes : {std::size_t(100), std::size_t(4096), std::size_t(1) << 20}) {
        ObjReadSettings settings;
        settings.chunk_bytes = bytes;
        const Result r = load_with(blob, settings);
        EXPECT_TRUE(r.chunked);
        expect_same(reference, r, "blob.obj in chunks of " + std::to_string(bytes) + " bytes");
    }
}

}  // namespace
}  // namespace fbtrace::render
