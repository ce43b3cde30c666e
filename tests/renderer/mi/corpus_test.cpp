// Real exported .mi files (tests/mi-corpus) and the complete example scene parse as stated.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "renderer/camera_outputs.h"
#include "renderer/mi/parser.h"
#include "tests/renderer/mi/mi_test_util.h"
#include "tests/support/test_support.h"

namespace fbtrace::mi {
namespace {

using test_util::errors;

std::filesystem::path corpus_dir() {
    return test::source_dir() / "tests" / "mi-corpus";
}

std::vector<std::filesystem::path> corpus_files() {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(corpus_dir()))
        if (e.path().extension() == ".mi") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

const render::Instance& instance(const render::SceneDesc& s, const std::string& name) {
    const render::SceneDesc::Ref* r = s.find(name, render::SceneDesc::Kind::kInstance);
    if (!r) throw std::runtime_error("no instance " + name);
    return s.instances[r->index];
}

// Where an instance puts its element's origin: its transform maps parent -> element space.
glm::dvec3 world_origin(const render::SceneDesc& s, const std::string& name) {
    return glm::dvec3(glm::inverse(instance(s, name).transform) * glm::dvec4(0, 0, 0, 1));
}

const render::Object& object(const render::SceneDesc& s, const std::string& name) {
    const render::SceneDesc::Ref* r = s.find(name, render::SceneDesc::Kind::kObject);
    if (!r) throw std::runtime_error("no object " + name);
    return s.objects[r->index];
}

TEST(Corpus, HoldsTheFourteenFiles) {
    EXPECT_EQ(corpus_files().size(), 14u);
}

TEST(Corpus, EveryFileParsesWithoutErrors) {
    for (const std::filesystem::path& file : corpus_files()) {
        Diagnostics diags;
        std::optional<render::SceneDesc> scene = parse_scene_file(file, ParseOptions{}, diags);
        EXPECT_TRUE(scene.has_value()) << file << "\n" << diags.format();
        EXPECT_EQ(diags.error_count(), 0) << file << "\n" << diags.format();
    }
}

TEST(Corpus, SkippingKeepsItsPlace) {
    // A statement after the whole file must still be read as one: nothing was lost in sync.
    for (const std::filesystem::path& file : corpus_files()) {
        Diagnostics diags;
        const std::string text =
            test::read_text(file) + "\noptions \"sentinel\"\n    samples 1 3\nend options\n";
        std::optional<render::SceneDesc> scene = parse_scene_text(
            text, file.filename().string(), file.parent_path(), ParseOptions{}, diags);
        ASSERT_TRUE(scene.has_value()) << file << "\n" << diags.format();
        const render::SceneDesc::Ref* r =
            scene->find("sentinel", render::SceneDesc::Kind::kOptions);
        ASSERT_NE(r, nullptr) << file;
        EXPECT_EQ(scene->options[r->index].samples_max, 3) << file;
    }
}

class MayaCube : public ::testing::Test {
  protected:
    void SetUp() override {
        scene_ = parse_scene_file(corpus_dir() / "01_maya2017_cube_trilist_framebuffers.mi",
                                  ParseOptions{}, diags_);
        ASSERT_TRUE(scene_.has_value()) << diags_.format();
    }
    Diagnostics diags_;
    std::optional<render::SceneDesc> scene_;
};

TEST_F(MayaCube, MissingIncludesAreWarnings) {
    EXPECT_EQ(diags_.error_count(), 0);
    EXPECT_TRUE(diags_.contains("cannot find include file \"AdskShaderSDK.mi\""));
    EXPECT_TRUE(diags_.contains("cannot find include file \"architectural.mi\""));
}

TEST_F(MayaCube, InstancesGroupAndRender) {
    const render::SceneDesc& s = *scene_;
    EXPECT_EQ(s.instances.size(), 4u);
    ASSERT_EQ(s.instgroups.size(), 1u);
    EXPECT_EQ(s.instgroups[0].name, ":MayaTranslatedWorld");
    EXPECT_EQ(s.instgroups[0].members,
              (std::vector<std::string>{"pCube1", "pPlane1", "persp", "sunDirection"}));
    ASSERT_EQ(s.renders.size(), 1u);
    EXPECT_EQ(s.renders[0].root, ":MayaTranslatedWorld");
    EXPECT_EQ(s.renders[0].camera_instance, "persp");
    EXPECT_EQ(s.renders[0].options, "miDefaultOptions");
    EXPECT_EQ(s.links.size(), 8u);
    EXPECT_EQ(s.links[0].path, "syncolorproxy.so");
}

TEST_F(MayaCube, Camera) {
    ASSERT_EQ(scene_->cameras.size(), 1u);
    const render::Camera& c = scene_->cameras[0];
    EXPECT_EQ(c.name, "perspShape");
    EXPECT_EQ(c.width, 800);
    EXPECT_EQ(c.height, 333);
    EXPECT_FLOAT_EQ(c.aspect, 2.4024f);
    EXPECT_FLOAT_EQ(c.aperture, 1.41732f);
    EXPECT_FLOAT_EQ(c.focal, 1.37795f);
    EXPECT_FLOAT_EQ(c.clip_near, 0.1f);
    EXPECT_FLOAT_EQ(c.clip_far, 10000.0f);
    EXPECT_EQ(c.frame, 1);
    EXPECT_FLOAT_EQ(c.frame_time, 1.0f);
    EXPECT_FALSE(c.orthographic);
}

TEST_F(MayaCube, CameraOutputsThenFramebufferFile) {
    const render::Camera& c = scene_->cameras[0];
    ASSERT_EQ(c.framebuffers.size(), 2u);
    EXPECT_EQ(c.framebuffers[0].name, "mayaGlow");
    EXPECT_EQ(c.framebuffers[0].datatype, "rgba_h");
    EXPECT_TRUE(c.framebuffers[0].user);
    EXPECT_TRUE(c.framebuffers[0].filename.empty());
    EXPECT_EQ(c.framebuffers[1].name, "mayaColor");
    EXPECT_TRUE(c.framebuffers[1].primary);
    EXPECT_EQ(c.framebuffers[1].filetype, "png");

    ASSERT_EQ(c.outputs.size(), 2u);
    const output::OutputStatement& glow = c.outputs[0];
    EXPECT_EQ(glow.kind, output::StatementKind::kShader);
    EXPECT_TRUE(glow.named_shader);
    EXPECT_EQ(glow.shader, "shaderGlow1:perspShape");
    EXPECT_TRUE(glow.type_text.empty());

    const output::OutputStatement& mgt = c.outputs[1];
    EXPECT_EQ(mgt.kind, output::StatementKind::kShader);
    EXPECT_FALSE(mgt.named_shader);
    EXPECT_EQ(mgt.shader, "maya_colormgt");
    EXPECT_TRUE(mgt.type_text.empty());
    ASSERT_EQ(mgt.params.size(), 2u);
    EXPECT_EQ(mgt.params[0].name, "frameBuffer");
    ASSERT_EQ(mgt.params[0].values.size(), 1u);
    EXPECT_EQ(mgt.params[0].values[0].text, "mayaColor");

    // The frame: the glow shader (named), the colour management shader with the block it names
    // as its target, then the block's file. "mayaGlow" is used by nothing: no user buffer.
    fb::UserBufferDecls user{};
    Diagnostics diags;
    const std::vector<output::OutputStatement> frame =
        render::camera_statements(*scene_, c, user, diags);
    EXPECT_EQ(diags.error_count(), 0) << diags.format();
    ASSERT_EQ(frame.size(), 3u);
    EXPECT_EQ(frame[0].shader, "maya_shaderglow");
    EXPECT_EQ(frame[1].type_text, "+rgba_h");
    const output::OutputStatement& file = frame[2];
    EXPECT_EQ(file.kind, output::StatementKind::kFile);
    EXPECT_EQ(file.framebuffer, "mayaColor");
    EXPECT_EQ(file.type_text, "+rgba_h");
    EXPECT_EQ(file.format, "png");
    EXPECT_EQ(file.file, "images/cube.0001.png");
    EXPECT_EQ(file.compress, "zips");
    EXPECT_FALSE(user[0].declared);
}

TEST_F(MayaCube, CameraSitsWhereTheInverseTransformPutsIt) {
    const glm::dvec3 eye = world_origin(*scene_, "persp");
    EXPECT_NEAR(eye.x, 6.455, 1e-3);
    EXPECT_NEAR(eye.y, 1.271, 1e-3);
    EXPECT_NEAR(eye.z, 6.552, 1e-3);
}

TEST_F(MayaCube, CubeIsTheUnitCubeScaledTwoOnTheGround) {
    const render::Instance& inst = instance(*scene_, "pCube1");
    EXPECT_EQ(inst.element, "pCubeShape1");
    EXPECT_TRUE(inst.material_list);
    EXPECT_EQ(inst.materials, (std::vector<std::string>{"initialShadingGroup"}));
    const render::Object& cube = object(*scene_, "pCubeShape1");
    EXPECT_TRUE(cube.tagged);
    ASSERT_EQ(cube.mesh.positions.size(), 24u);
    const glm::dmat4 world_from_object = glm::inverse(inst.transform);
    double lo_y = std::numeric_limits<double>::infinity(), hi_y = -lo_y;
    double lo_x = lo_y, hi_x = hi_y;
    for (const glm::vec3& p : cube.mesh.positions) {
        const glm::dvec4 w = world_from_object * glm::dvec4(glm::dvec3(p), 1.0);
        lo_y = std::min(lo_y, w.y);
        hi_y = std::max(hi_y, w.y);
        lo_x = std::min(lo_x, w.x);
        hi_x = std::max(hi_x, w.x);
    }
    EXPECT_NEAR(lo_y, 0.0, 1e-6);
    EXPECT_NEAR(hi_y, 2.0, 1e-6);
    EXPECT_NEAR(hi_x - lo_x, 2.0, 1e-6);
}

TEST_F(MayaCube, TrilistVertexLayoutFollowsMayasBumpCount) {
    // "vertex 24 p n t 2 b 2": 14 numbers a line, b 2 being one pair of bump vectors.
    const render::Object& cube = object(*scene_, "pCubeShape1");
    const render::Mesh& m = cube.mesh;
    ASSERT_EQ(m.normals.size(), 24u);
    ASSERT_EQ(m.uvs.size(), 24u);
    EXPECT_TRUE(m.motion.empty());
    EXPECT_EQ(m.positions[0], glm::vec3(-0.5f, -0.5f, 0.5f));
    EXPECT_EQ(m.normals[0], glm::vec3(0.0f, 0.0f, 1.0f));
    EXPECT_EQ(m.uvs[0], glm::vec2(0.375f, 0.0f));
    EXPECT_EQ(m.uvs[2], glm::vec2(0.625f, 0.25f));
    EXPECT_EQ(m.normals[23], glm::vec3(-1.0f, 0.0f, 0.0f));
    ASSERT_EQ(m.triangles.size(), 12u);
    EXPECT_EQ(m.triangles[0], glm::uvec3(0, 1, 3));
    EXPECT_EQ(m.triangles[11], glm::uvec3(23, 21, 22));
    EXPECT_EQ(m.materials, std::vector<std::int32_t>(12, 0));
    // Faces turn counter-clockwise seen from outside: their normal agrees with the vertices'.
    for (const glm::uvec3& t : m.triangles) {
        const glm::vec3 n =
            glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
        EXPECT_GT(glm::dot(n, m.normals[t.x]), 0.0f);
    }
    const render::Object& plane = object(*scene_, "pPlaneShape1");
    EXPECT_EQ(plane.mesh.positions.size(), 4u);
    EXPECT_EQ(plane.mesh.triangles.size(), 2u);
}

TEST_F(MayaCube, ObjectFlags) {
    const render::Object& cube = object(*scene_, "pCubeShape1");
    EXPECT_TRUE(cube.visible);
    EXPECT_TRUE(cube.shadow);  // "shadow 3"
    EXPECT_FALSE(cube.tag.has_value());
    EXPECT_EQ(instance(*scene_, "sunDirection").tag, 0u);
}

TEST_F(MayaCube, Options) {
    ASSERT_EQ(scene_->options.size(), 1u);
    const render::Options& o = scene_->options[0];
    EXPECT_EQ(o.name, "miDefaultOptions");
    EXPECT_EQ(o.samples_min, -2);
    EXPECT_EQ(o.samples_max, 0);
    EXPECT_EQ(o.filter.kind, fb::FilterKind::kGauss);
    EXPECT_FLOAT_EQ(o.filter.width, 3.0f);
    EXPECT_FLOAT_EQ(o.filter.height, 3.0f);
    EXPECT_FALSE(o.samplelock);
    EXPECT_EQ(o.convert.colorclip, fb::ColorClip::kRaw);
    EXPECT_TRUE(o.convert.premultiply);
    EXPECT_TRUE(o.convert.dither);
    EXPECT_FALSE(o.convert.desaturate);
    EXPECT_EQ(o.trace_depth, (std::array<int, 3>{4, 4, 6}));
    EXPECT_TRUE(o.shadow);  // "shadow segments"
    EXPECT_EQ(o.face, render::Face::kBoth);
    EXPECT_TRUE(o.output_shaders);
    // Dozens of string options, one warning.
    EXPECT_TRUE(diags_.contains("string options other than \"fbN content\" are ignored"));
}

TEST_F(MayaCube, SunIsAnInfiniteWhiteLight) {
    ASSERT_EQ(scene_->lights.size(), 1u);
    const render::Light& l = scene_->lights[0];
    EXPECT_EQ(l.type, render::LightType::kInfinite);
    EXPECT_EQ(l.shader, "mia_physicalsun");
    EXPECT_EQ(l.direction, glm::vec3(0.0f, 0.0f, -1.0f));
    EXPECT_EQ(l.color, glm::vec3(1.0f));
}

TEST_F(MayaCube, MaterialsAndShaders) {
    ASSERT_EQ(scene_->materials.size(), 2u);
    EXPECT_EQ(scene_->materials[0].shader, "adskMayaShadingEngine");
    EXPECT_EQ(scene_->materials[0].model, render::ShaderModel::kLambert);
    EXPECT_EQ(scene_->materials[0].diffuse, glm::vec3(0.5f));
    EXPECT_EQ(scene_->shaders.size(), 8u);
    // "incremental shader" replaced the first definition's parameters.
    const render::SceneDesc::Ref* r =
        scene_->find("volumeEngine1", render::SceneDesc::Kind::kShader);
    ASSERT_NE(r, nullptr);
    ASSERT_EQ(scene_->shaders[r->index].params.size(), 1u);
    EXPECT_EQ(scene_->shaders[r->index].params[0].name, "instances");
}

TEST(Corpus, GeometryShaderInstance) {
    Diagnostics diags;
    std::optional<render::SceneDesc> s = parse_scene_file(
        corpus_dir() / "02_massive_geometry_shader_instance.mi", ParseOptions{}, diags);
    ASSERT_TRUE(s.has_value()) << diags.format();
    ASSERT_EQ(s->instances.size(), 1u);
    EXPECT_TRUE(s->instances[0].geometry_shader);
    EXPECT_EQ(s->instances[0].trace, true);
    EXPECT_EQ(s->instances[0].visible, true);
    EXPECT_TRUE(diags.contains("geometry shaders are not supported"));
}

class TwoQuads : public ::testing::Test {
  protected:
    void SetUp() override {
        scene_ =
            parse_scene_file(test_util::data_path("data", "two-quads.mi"), ParseOptions{}, diags_);
        ASSERT_TRUE(scene_.has_value()) << diags_.format();
    }
    Diagnostics diags_;
    std::optional<render::SceneDesc> scene_;
};

TEST_F(TwoQuads, ParsesCleanly) {
    EXPECT_EQ(diags_.error_count(), 0);
    EXPECT_EQ(diags_.warning_count(), 0) << diags_.format();
    EXPECT_TRUE(errors(diags_).empty());
}

TEST_F(TwoQuads, Options) {
    ASSERT_EQ(scene_->options.size(), 1u);
    const render::Options& o = scene_->options[0];
    EXPECT_EQ(o.samples_min, -1);
    EXPECT_EQ(o.samples_max, 2);
    EXPECT_EQ(o.contrast, (std::array<float, 4>{0.1f, 0.1f, 0.1f, 0.1f}));
    EXPECT_EQ(o.filter.kind, fb::FilterKind::kGauss);
    EXPECT_FLOAT_EQ(o.filter.width, 2.0f);
    EXPECT_FLOAT_EQ(o.filter.height, 2.0f);
    EXPECT_FLOAT_EQ(o.jitter, 1.0f);
    EXPECT_TRUE(o.motion);
    EXPECT_FLOAT_EQ(o.shutter_delay, 0.0f);
    EXPECT_FLOAT_EQ(o.shutter_close, 1.0f);
    EXPECT_TRUE(o.user_buffers[0].declared);
    EXPECT_EQ(o.user_buffers[0].type, fb::DataTypeId::kRgbaFp);
    EXPECT_EQ(o.user_buffers[0].mode, fb::Interp::kInterpolate);
    EXPECT_EQ(o.user_buffers[0].content, fb::UserContent::kAlbedo);
    EXPECT_FALSE(o.user_buffers[1].declared);
    EXPECT_EQ(o.user_buffer_locs[0].line, 11);
}

TEST_F(TwoQuads, LightAndMaterials) {
    ASSERT_EQ(scene_->lights.size(), 1u);
    const render::Light& l = scene_->lights[0];
    EXPECT_EQ(l.type, render::LightType::kPoint);
    EXPECT_EQ(l.color, glm::vec3(1.0f));
    EXPECT_TRUE(l.shadow);
    EXPECT_EQ(l.origin, glm::vec3(0.0f));
    const glm::dvec3 light_at = world_origin(*scene_, "key_i");
    EXPECT_NEAR(light_at.x, 2.0, 1e-12);
    EXPECT_NEAR(light_at.y, 3.0, 1e-12);
    EXPECT_NEAR(light_at.z, 1.0, 1e-12);

    ASSERT_EQ(scene_->materials.size(), 2u);
    const render::Material& red = scene_->materials[0];
    EXPECT_EQ(red.model, render::ShaderModel::kPhong);
    EXPECT_EQ(red.ambient, glm::vec3(0.02f));
    EXPECT_EQ(red.diffuse, glm::vec3(0.8f, 0.1f, 0.1f));
    EXPECT_EQ(red.specular, glm::vec3(0.5f));
    EXPECT_FLOAT_EQ(red.exponent, 40.0f);
    EXPECT_TRUE(red.has_lights);
    EXPECT_EQ(red.lights, (std::vector<std::string>{"key_i"}));
    const render::Material& grey = scene_->materials[1];
    EXPECT_EQ(grey.model, render::ShaderModel::kLambert);
    EXPECT_EQ(grey.diffuse, glm::vec3(0.6f));
    EXPECT_FALSE(grey.has_lights);
}

TEST_F(TwoQuads, CameraAndOutputs) {
    ASSERT_EQ(scene_->cameras.size(), 1u);
    const render::Camera& c = scene_->cameras[0];
    EXPECT_FLOAT_EQ(c.focal, 1.0f);
    EXPECT_FLOAT_EQ(c.aperture, 1.0f);
    EXPECT_FLOAT_EQ(c.aspect, 1.5f);
    EXPECT_EQ(c.width, 300);
    EXPECT_EQ(c.height, 200);
    struct Expected {
        const char* type;
        const char* format;
        const char* file;
    };
    const std::vector<Expected> expected = {
        {"+rgba", "ct", "beauty.ct"}, {"-z", "zt", "depth.zt"},  {"+n", "nt", "normal.nt"},
        {"-m", "mt", "motion.mt"},    {"tag", "tt", "label.tt"}, {"coverage", "st", "coverage.st"},
        {"fb0", "ct", "albedo.ct"}};
    ASSERT_EQ(c.outputs.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(c.outputs[i].kind, output::StatementKind::kFile);
        EXPECT_EQ(c.outputs[i].type_text, expected[i].type);
        EXPECT_EQ(c.outputs[i].format, expected[i].format);
        EXPECT_EQ(c.outputs[i].file, expected[i].file);
        EXPECT_EQ(c.outputs[i].loc.line, static_cast<int>(25 + i));
        EXPECT_EQ(c.outputs[i].type_loc.line, static_cast<int>(25 + i));
        EXPECT_EQ(c.outputs[i].type_loc.col, 12);
    }
    const glm::dvec3 eye = world_origin(*scene_, "cam_i");
    EXPECT_NEAR(eye.x, 0.0, 1e-12);
    EXPECT_NEAR(eye.y, 1.0, 1e-12);
    EXPECT_NEAR(eye.z, 6.0, 1e-12);
}

TEST_F(TwoQuads, Objects) {
    const render::Object& floor = object(*scene_, "floor");
    EXPECT_EQ(floor.tag, 1u);
    EXPECT_FALSE(floor.tagged);
    ASSERT_EQ(floor.mesh.positions.size(), 4u);
    ASSERT_EQ(floor.mesh.normals.size(), 4u);
    EXPECT_EQ(floor.mesh.normals[0], glm::vec3(0.0f, 1.0f, 0.0f));
    ASSERT_EQ(floor.mesh.triangles.size(), 2u);
    EXPECT_EQ(floor.mesh.materials, std::vector<std::int32_t>(2, render::Mesh::kInstanceMaterial));
    for (const glm::uvec3& t : floor.mesh.triangles) {
        const glm::vec3 n = glm::cross(floor.mesh.positions[t.y] - floor.mesh.positions[t.x],
                                       floor.mesh.positions[t.z] - floor.mesh.positions[t.x]);
        EXPECT_GT(n.y, 0.0f);
    }
    const render::Object& card = object(*scene_, "card");
    EXPECT_EQ(card.tag, 2u);
    EXPECT_TRUE(card.mesh.normals.empty());
    EXPECT_EQ(card.mesh.triangles.size(), 2u);

    const render::Instance& card_i = instance(*scene_, "card_i");
    EXPECT_EQ(card_i.materials, (std::vector<std::string>{"red"}));
    EXPECT_FALSE(card_i.material_list);
    ASSERT_TRUE(card_i.motion_transform.has_value());
    EXPECT_DOUBLE_EQ(card_i.transform[3][0], 0.5);
    EXPECT_DOUBLE_EQ((*card_i.motion_transform)[3][0], -0.5);
}

TEST_F(TwoQuads, GroupAndRender) {
    ASSERT_EQ(scene_->instgroups.size(), 1u);
    EXPECT_EQ(scene_->instgroups[0].members,
              (std::vector<std::string>{"cam_i", "key_i", "floor_i", "card_i"}));
    ASSERT_EQ(scene_->renders.size(), 1u);
    EXPECT_EQ(scene_->renders[0].root, "root");
    EXPECT_EQ(scene_->renders[0].camera_instance, "cam_i");
    EXPECT_EQ(scene_->renders[0].options, "opt");
    EXPECT_EQ(scene_->path, test_util::data_path("data", "two-quads.mi"));
}

}  // namespace
}  // namespace fbtrace::mi
