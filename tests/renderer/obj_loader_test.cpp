// Tests of the OBJ loader: de-indexing, triangulation, materials, and errors with their lines.
#include "renderer/obj_loader.h"

#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace fbtrace::render {
namespace {

const SourceLoc kAt{"scene.mi", 4, 5};

std::int32_t no_materials(const std::string&) {
    return Mesh::kInstanceMaterial;
}

struct Loaded {
    std::optional<Mesh> mesh;
    Diagnostics diags;
    std::string path;
};

Loaded load(const std::string& text, const ObjMaterialLookup& lookup = no_materials) {
    test::TempDir dir;
    Loaded out;
    out.path = (dir / "m.obj").string();
    test::write_text(dir / "m.obj", text);
    out.mesh = load_obj(dir / "m.obj", lookup, kAt, out.diags);
    return out;
}

TEST(ObjLoader, QuadWithSharedCorners) {
    Loaded l = load(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
        "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n");
    ASSERT_TRUE(l.mesh.has_value()) << l.diags.format();
    EXPECT_EQ(l.diags.warning_count(), 0);
    EXPECT_EQ(l.mesh->positions.size(), 4u);
    EXPECT_EQ(l.mesh->normals.size(), 4u);
    ASSERT_EQ(l.mesh->uvs.size(), 4u);
    EXPECT_EQ(l.mesh->uvs[2], glm::vec2(1, 1));
    EXPECT_EQ(l.mesh->triangles.size(), 2u);
    EXPECT_EQ(l.mesh->materials, std::vector<std::int32_t>(2, Mesh::kInstanceMaterial));
}

TEST(ObjLoader, UniqueCombinationsOfPositionUvAndNormal) {
    // Two faces share positions 1 and 3 but with different normals: six vertices.
    Loaded l = load(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\n"
        "f 1//1 2//1 3//1\nf 1//2 3//2 4//2\nf 1//1 3//1 2//1\n");
    ASSERT_TRUE(l.mesh.has_value()) << l.diags.format();
    EXPECT_EQ(l.mesh->positions.size(), 6u);
    EXPECT_EQ(l.mesh->triangles.size(), 3u);
    EXPECT_EQ(l.mesh->triangles[2], glm::uvec3(0, 2, 1));
    EXPECT_EQ(l.mesh->normals[3], glm::vec3(0, 0, -1));
}

TEST(ObjLoader, ConcaveFacesUseTheTriangulator) {
    Loaded l = load("v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n");
    ASSERT_TRUE(l.mesh.has_value()) << l.diags.format();
    ASSERT_EQ(l.mesh->triangles.size(), 4u);
    double area = 0;
    for (const glm::uvec3& t : l.mesh->triangles) {
        const glm::vec3 n = glm::cross(l.mesh->positions[t.y] - l.mesh->positions[t.x],
                                       l.mesh->positions[t.z] - l.mesh->positions[t.x]);
        EXPECT_GT(n.z, 0.0f);
        area += 0.5 * n.z;
    }
    EXPECT_NEAR(area, 3.0, 1e-9);
    EXPECT_TRUE(l.mesh->normals.empty());
    EXPECT_TRUE(l.mesh->uvs.empty());
}

TEST(ObjLoader, RelativeIndicesAndCrlf) {
    Loaded l = load("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf -3 -2 -1\r\n");
    ASSERT_TRUE(l.mesh.has_value()) << l.diags.format();
    EXPECT_EQ(l.mesh->triangles.size(), 1u);
}

TEST(ObjLoader, MaterialsByUsemtlName) {
    std::vector<std::string> asked;
    auto lookup = [&](const std::string& name) {
        asked.push_back(name);
        return name == "red" ? Mesh::kNamedMaterialBase - 4 : Mesh::kInstanceMaterial;
    };
    Loaded l = load(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl red\nf 1 2 3\nf 3 2 1\n"
        "usemtl unknown\nf 1 3 2\n",
        lookup);
    ASSERT_TRUE(l.mesh.has_value()) << l.diags.format();
    EXPECT_EQ(l.mesh->materials,
              (std::vector<std::int32_t>{Mesh::kInstanceMaterial, Mesh::kNamedMaterialBase - 4,
                                         Mesh::kNamedMaterialBase - 4, Mesh::kInstanceMaterial}));
    EXPECT_EQ(asked, (std::vector<std::string>{"red", "unknown"}));  // once per name
}

TEST(ObjLoader, GroupsAndObjectsKeepFileOrder) {
    Loaded l = load(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng a\nf 1 2 3\no b\nf 1 2 4\n"
        "g c\nf 1 3 4\n");
    ASSERT_TRUE(l.mesh.has_value()) << l.diags.format();
    ASSERT_EQ(l.mesh->triangles.size(), 3u);
    EXPECT_EQ(l.mesh->positions[l.mesh->triangles[1].z], glm::vec3(0, 0, 1));
}

TEST(ObjLoader, MixedNormalsAreDroppedWithAWarning) {
    Loaded l = load("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 2 3\n");
    ASSERT_TRUE(l.mesh.has_value()) << l.diags.format();
    EXPECT_TRUE(l.mesh->normals.empty());
    EXPECT_TRUE(l.diags.contains("normals are ignored"));
}

TEST(ObjLoader, NotFiniteNumbersNameTheLine) {
    Loaded l = load("v 0 0 0\nv 1 0 0\nvt 0 inf\nvn 0 0 nan\nv 0 1e999 0\nf 1 2 3\n");
    EXPECT_FALSE(l.mesh.has_value());
    EXPECT_EQ(l.diags.format(),
              l.path + ":3:6: error: coordinate \"inf\" of a \"vt\" line is not a finite number\n" +
                  l.path + ":4:8: error: coordinate \"nan\" of a \"vn\" line is not a finite " +
                  "number\n" + l.path +
                  ":5:5: error: coordinate \"1e999\" of a \"v\" line is not a finite number\n" +
                  "scene.mi:4:5: note: in the OBJ file loaded here\n");
}

TEST(ObjLoader, OutOfRangeIndicesNameTheFaceLine) {
    Loaded l = load("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1 2 3\nf 1/1 2/2 3/1\nf 1 2 -4\n");
    EXPECT_FALSE(l.mesh.has_value());
    EXPECT_EQ(l.diags.error_count(), 2);
    EXPECT_TRUE(l.diags.format().find(
                    l.path + ":6:7: error: texture coordinate index 2 is out of range (the file "
                             "has 1 texture coordinates)") != std::string::npos)
        << l.diags.format();
    EXPECT_TRUE(l.diags.format().find(l.path + ":7:7: error: vertex index (relative) reaches "
                                               "before the first one") != std::string::npos)
        << l.diags.format();
}

TEST(ObjLoader, ZeroIndexAndShortFaces) {
    Loaded l = load("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/0 2 3\nf 1 2\n");
    EXPECT_FALSE(l.mesh.has_value());
    EXPECT_EQ(l.diags.format(),
              l.path + ":4:3: error: face vertex \"1/0\" uses index 0 (OBJ indices start at 1)\n" +
                  l.path + ":5:1: error: a face needs at least 3 vertices, found 2\n" +
                  "scene.mi:4:5: note: in the OBJ file loaded here\n");
}

TEST(ObjLoader, MissingFileIsReportedAtTheStatement) {
    Diagnostics diags;
    EXPECT_FALSE(load_obj("/nonexistent/dir/x.obj", no_materials, kAt, diags));
    EXPECT_EQ(diags.format(),
              "scene.mi:4:5: error: cannot read OBJ file \"/nonexistent/dir/x.obj\": "
              "No such file or directory\n");
}

TEST(ObjLoader, NoFacesIsAWarning) {
    Loaded l = load("v 0 0 0\n# nothing else\n");
    ASSERT_TRUE(l.mesh.has_value());
    EXPECT_TRUE(l.mesh->triangles.empty());
    EXPECT_TRUE(l.diags.contains("has no faces with area"));
}

}  // namespace
}  // namespace fbtrace::render
