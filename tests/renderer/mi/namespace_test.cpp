// Tests of `namespace "n" … end namespace`: prefixed definitions, nesting, inner-first
// resolution of every kind of reference, reopening, and the errors.
#include <gtest/gtest.h>

#include "renderer/mi/parser.h"
#include "tests/renderer/mi/mi_test_util.h"

namespace fbtrace::mi {
namespace {

using render::SceneDesc;
using Kind = SceneDesc::Kind;
using test_util::errors;

SceneDesc ok(const std::string& text, Diagnostics& diags) {
    std::optional<SceneDesc> s = test_util::parse(text, diags);
    EXPECT_TRUE(s.has_value()) << diags.format();
    return s ? std::move(*s) : SceneDesc{};
}

SceneDesc ok(const std::string& text) {
    Diagnostics diags;
    return ok(text, diags);
}

const render::Instance& instance(const SceneDesc& s, const std::string& name) {
    const SceneDesc::Ref* r = s.find(name, Kind::kInstance);
    if (!r) throw std::runtime_error("no instance " + name);
    return s.instances[r->index];
}

TEST(Namespace, DefinitionsInsideArePrefixed) {
    const SceneDesc s = ok(R"(namespace "n"
options "opt" end options
camera "cam" end camera
light "l" "mib_light_point" ( ) origin 0 0 0 end light
material "m" "mib_illum_lambert" ( ) end material
object "o" end object
instance "o_i" "o" end instance
instgroup "g" "o_i" end instgroup
shader "s" "depth_fade" ( )
end namespace
object "o" end object
)");
    for (Kind k : {Kind::kOptions, Kind::kCamera, Kind::kLight, Kind::kMaterial, Kind::kObject,
                   Kind::kInstance, Kind::kInstGroup, Kind::kShader})
        EXPECT_EQ(std::count_if(s.names.begin(), s.names.end(),
                                [&](const auto& n) {
                                    return n.second.kind == k && n.first.starts_with("n::");
                                }),
                  1)
            << static_cast<int>(k);
    EXPECT_EQ(s.options[0].name, "n::opt");
    EXPECT_EQ(s.cameras[0].name, "n::cam");
    EXPECT_EQ(s.lights[0].name, "n::l");
    EXPECT_EQ(s.materials[0].name, "n::m");
    EXPECT_EQ(s.shaders[0].name, "n::s");
    ASSERT_EQ(s.objects.size(), 2u);  // the global "o" is another object
    EXPECT_EQ(s.objects[0].name, "n::o");
    EXPECT_EQ(s.objects[1].name, "o");
    EXPECT_EQ(instance(s, "n::o_i").element, "n::o");
    EXPECT_EQ(s.instgroups[0].members, std::vector<std::string>{"n::o_i"});
}

TEST(Namespace, NestedNamespacesJoinTheirNames) {
    const SceneDesc s = ok(R"(namespace "a"
  namespace "b"
    object "x" end object
  end namespace
  object "y" end object
  namespace "c::d"
    object "z" end object
  end namespace
end namespace
)");
    ASSERT_EQ(s.objects.size(), 3u);
    EXPECT_EQ(s.objects[0].name, "a::b::x");
    EXPECT_EQ(s.objects[1].name, "a::y");
    EXPECT_EQ(s.objects[2].name, "a::c::d::z");
}

TEST(Namespace, InnerNameWinsInsideAndGlobalOneOutside) {
    Diagnostics diags;
    const SceneDesc s = ok(R"(object "cube" end object
material "m" end material
namespace "n"
  object "cube" end object
  material "m" end material
  instance "inside" "cube" material "m" end instance
end namespace
instance "outside" "cube" material "m" end instance
)",
                           diags);
    EXPECT_EQ(instance(s, "n::inside").element, "n::cube");
    EXPECT_EQ(instance(s, "n::inside").materials, std::vector<std::string>{"n::m"});
    EXPECT_EQ(instance(s, "outside").element, "cube");
    EXPECT_EQ(instance(s, "outside").materials, std::vector<std::string>{"m"});
    // Two objects of one short name in different namespaces are two elements, not a
    // redefinition.
    EXPECT_FALSE(diags.contains("defined again")) << diags.format();
}

TEST(Namespace, OuterNamesAreFoundFromInside) {
    const SceneDesc s = ok(R"(object "global" end object
namespace "a"
  object "mid" end object
  namespace "b"
    instance "i1" "mid" end instance
    instance "i2" "global" end instance
    instgroup "g" "i1" "i2" "top" end instgroup
  end namespace
end namespace
instance "top" "global" end instance
)");
    EXPECT_EQ(instance(s, "a::b::i1").element, "a::mid");
    EXPECT_EQ(instance(s, "a::b::i2").element, "global");
    EXPECT_EQ(s.instgroups[0].name, "a::b::g");
    EXPECT_EQ(s.instgroups[0].members, (std::vector<std::string>{"a::b::i1", "a::b::i2", "top"}));
}

TEST(Namespace, ReferencesMayComeBeforeTheirDefinitions) {
    // As everywhere in fbtrace, references resolve after the whole file is read; the inner
    // element defined later still wins over the global one defined earlier.
    const SceneDesc s = ok(R"(object "o" end object
namespace "n"
  instance "i" "o" end instance
  object "o" end object
end namespace
)");
    EXPECT_EQ(instance(s, "n::i").element, "n::o");
}

TEST(Namespace, LeadingColonsNameTheGlobalScope) {
    const SceneDesc s = ok(R"(object "cube" end object
namespace "n"
  object "cube" end object
  instance "i" "::cube" end instance
  object "::global_def" end object
  instance "j" "global_def" end instance
end namespace
)");
    EXPECT_EQ(instance(s, "n::i").element, "cube");
    ASSERT_NE(s.find("global_def", Kind::kObject), nullptr);
    EXPECT_EQ(s.find("n::global_def", Kind::kObject), nullptr);
    EXPECT_EQ(instance(s, "n::j").element, "global_def");
}

TEST(Namespace, QualifiedNamesResolveFromTheGlobalScope) {
    const SceneDesc s = ok(R"(namespace "n"
  options "opt" end options
  camera "cam" end camera
  instance "cam_i" "cam" end instance
  namespace "inner" object "o" end object end namespace
  instance "o_i" "n::inner::o" end instance
  instgroup "root" "cam_i" "o_i" end instgroup
end namespace
render "n::root" "n::cam_i" "n::opt"
instgroup "top" "n::root" end instgroup
namespace "m"
  render "::n::root" "n::cam_i" "n::opt"
end namespace
)");
    ASSERT_EQ(s.renders.size(), 2u);
    for (const render::RenderStatement& r : s.renders) {
        EXPECT_EQ(r.root, "n::root");
        EXPECT_EQ(r.camera_instance, "n::cam_i");
        EXPECT_EQ(r.options, "n::opt");
    }
    EXPECT_EQ(instance(s, "n::o_i").element, "n::inner::o");
    EXPECT_EQ(s.instgroups[1].members, std::vector<std::string>{"n::root"});
}

TEST(Namespace, QualifiedNamesAreNotRelativeToTheNamespace) {
    Diagnostics diags;
    EXPECT_FALSE(test_util::parse(R"(namespace "n"
  namespace "inner" object "o" end object end namespace
  instance "o_i" "inner::o" end instance
end namespace
)",
                                  diags));
    EXPECT_EQ(errors(diags), std::vector<std::string>{
                                 "t.mi:3:18: error: instance \"n::o_i\": element \"inner::o\" "
                                 "is not defined"});
}

TEST(Namespace, RenderInsideANamespaceResolvesThere) {
    const SceneDesc s = ok(R"(namespace "n"
  options "opt" end options
  camera "cam" end camera
  instance "cam_i" "cam" end instance
  instgroup "root" "cam_i" end instgroup
  render "root" "cam_i" "opt"
end namespace
)");
    const render::RenderStatement& r = s.renders.at(0);
    EXPECT_EQ(r.root, "n::root");
    EXPECT_EQ(r.camera_instance, "n::cam_i");
    EXPECT_EQ(r.options, "n::opt");
}

TEST(Namespace, ReopeningAddsToTheSameNamespace) {
    Diagnostics diags;
    const SceneDesc s = ok(R"(namespace "n"
  object "a" end object
end namespace
object "a" end object
namespace "n"
  instance "ia" "a" end instance
  object "a" end object
end namespace
)",
                           diags);
    EXPECT_EQ(instance(s, "n::ia").element, "n::a");
    EXPECT_EQ(s.objects.size(), 2u);
    // The second `object "a"` in "n" redefines n::a, and the warning names it so.
    EXPECT_TRUE(diags.contains("object \"n::a\" is defined again")) << diags.format();
}

TEST(Namespace, LightsShadersAndPolygonMaterialsResolveInside) {
    const SceneDesc s = ok(R"(shader "s" "mib_illum_phong" ( "diffuse" 1 0 0 )
shader "out" "depth_fade" ( )
material "pm" end material
light "l" "mib_light_point" ( ) origin 0 0 0 end light
instance "l_i" "l" end instance
namespace "n"
  shader "s" "mib_illum_lambert" ( "diffuse" 0 1 0 )
  material "pm" end material
  instance "l_i" "::l" end instance
  material "m" = "s" end material
  material "lit" "mib_illum_lambert" ( "lights" [ "l_i" ] ) end material
  material "lit_global" "mib_illum_lambert" ( "lights" [ "::l_i" ] ) end material
  camera "cam" output "rgba" = "s" output "rgba" = "out" end camera
  object "o" group 0 0 0 1 0 0 0 1 0 v 0 v 1 v 2 c "pm" 0 1 2 end group end object
end namespace
)");
    const render::Material& m = s.materials[s.find("n::m", Kind::kMaterial)->index];
    EXPECT_EQ(m.shader, "mib_illum_lambert");  // n::s, not the global phong
    EXPECT_FLOAT_EQ(m.diffuse.g, 1.0f);
    EXPECT_EQ(s.materials[s.find("n::lit", Kind::kMaterial)->index].lights,
              std::vector<std::string>{"n::l_i"});
    EXPECT_EQ(s.materials[s.find("n::lit_global", Kind::kMaterial)->index].lights,
              std::vector<std::string>{"l_i"});
    const render::Camera& cam = s.cameras.at(0);
    ASSERT_EQ(cam.outputs.size(), 2u);
    EXPECT_EQ(cam.outputs[0].shader, "n::s");
    EXPECT_EQ(cam.outputs[1].shader, "out");
    const render::Object& o = s.objects.at(0);
    ASSERT_EQ(o.mesh.materials.size(), 1u);
    EXPECT_EQ(render::Mesh::kNamedMaterialBase - o.mesh.materials[0],
              static_cast<std::int32_t>(s.find("n::pm", Kind::kMaterial)->index));
}

TEST(Namespace, SkippedStatementsDoNotSwallowTheEnd) {
    Diagnostics diags;
    const SceneDesc s = ok(R"(namespace "n"
  frobnicate "x" ( "a" 1 )
  data "d" "decl" ( "magic" 1 )
end namespace
object "o" end object
)",
                           diags);
    EXPECT_EQ(s.objects.at(0).name, "o");
}

TEST(Namespace, MissingEndNamespaceIsAnErrorAtTheEnd) {
    Diagnostics diags;
    EXPECT_FALSE(
        test_util::parse("namespace \"a\"\n  namespace \"b\"\n    object \"o\" end "
                         "object\n  end namespace\n",
                         diags));
    EXPECT_EQ(errors(diags), std::vector<std::string>{
                                 "t.mi:5:1: error: missing \"end namespace\" for namespace \"a\" "
                                 "opened at t.mi:1:1"});
    Diagnostics nested;
    EXPECT_FALSE(test_util::parse("namespace \"a\"\nnamespace \"b\"\n", nested));
    EXPECT_EQ(errors(nested),
              (std::vector<std::string>{
                  "t.mi:3:1: error: missing \"end namespace\" for namespace \"a::b\" opened at "
                  "t.mi:2:1",
                  "t.mi:3:1: error: missing \"end namespace\" for namespace \"a\" opened at "
                  "t.mi:1:1"}));
}

TEST(Namespace, EndWithoutNamespaceAndBadNames) {
    Diagnostics diags;
    EXPECT_FALSE(test_util::parse(
        "end namespace\nnamespace \"\" end namespace\nnamespace \"::x\" end namespace\n", diags));
    EXPECT_EQ(errors(diags),
              (std::vector<std::string>{
                  "t.mi:1:1: error: \"end namespace\" without an open namespace",
                  "t.mi:2:1: error: namespace name \"\" must not be empty or begin or end with "
                  "\"::\"",
                  "t.mi:3:1: error: namespace name \"::x\" must not be empty or begin or end "
                  "with \"::\""}));
}

TEST(Namespace, BlockWithoutItsEndLeavesTheNamespaceEnd) {
    Diagnostics diags;
    EXPECT_FALSE(test_util::parse("namespace \"n\"\nobject \"o\"\nend namespace\n", diags));
    EXPECT_EQ(errors(diags), std::vector<std::string>{
                                 "t.mi:3:1: error: missing \"end object\" for object \"n::o\" "
                                 "opened at t.mi:2:1"});
}

TEST(Namespace, UndefinedNamesSayWhereTheyWereLookedUp) {
    Diagnostics diags;
    EXPECT_FALSE(test_util::parse(R"(namespace "a"
namespace "b"
instance "i" "nope" material "nomat" end instance
instgroup "g" "missing" end instgroup
material "m" "mib_illum_lambert" ( "lights" [ "nolight" ] ) end material
material "n" = "noshader" end material
camera "c" output "rgba" = "noout" end camera
object "o" group 0 0 0 1 0 0 0 1 0 v 0 v 1 v 2 c "nopoly" 0 1 2 end group end object
render "noroot" "nocam" "noopt"
instance "j" "::nope" end instance
instance "k" "q::nope" end instance
end namespace
end namespace
)",
                                  diags));
    const std::string ab = "(looked up as \"a::b::";
    EXPECT_EQ(errors(diags),
              (std::vector<std::string>{
                  "t.mi:6:14: error: material \"a::b::n\": shader \"noshader\" is not defined " +
                      ab + "noshader\", \"a::noshader\", \"noshader\")",
                  "t.mi:8:50: error: polygon material \"nopoly\" is not defined " + ab +
                      "nopoly\", \"a::nopoly\", \"nopoly\")",
                  "t.mi:7:12: error: output: shader \"noout\" is not defined " + ab +
                      "noout\", \"a::noout\", \"noout\")",
                  "t.mi:3:14: error: instance \"a::b::i\": element \"nope\" is not defined " + ab +
                      "nope\", \"a::nope\", \"nope\")",
                  "t.mi:3:21: error: instance \"a::b::i\": material \"nomat\" is not defined " +
                      ab + "nomat\", \"a::nomat\", \"nomat\")",
                  "t.mi:10:14: error: instance \"a::b::j\": element \"::nope\" is not defined "
                  "(looked up as \"nope\")",
                  "t.mi:11:14: error: instance \"a::b::k\": element \"q::nope\" is not defined",
                  "t.mi:4:15: error: instgroup \"a::b::g\": \"missing\" is not defined " + ab +
                      "missing\", \"a::missing\", \"missing\")",
                  "t.mi:5:36: error: material \"a::b::m\": light \"nolight\" is not defined " + ab +
                      "nolight\", \"a::nolight\", \"nolight\")",
                  "t.mi:9:8: error: render: root \"noroot\" is not defined " + ab +
                      "noroot\", \"a::noroot\", \"noroot\")",
                  "t.mi:9:17: error: render: camera instance \"nocam\" is not defined " + ab +
                      "nocam\", \"a::nocam\", \"nocam\")",
                  "t.mi:9:25: error: render: options \"noopt\" is not defined " + ab +
                      "noopt\", \"a::noopt\", \"noopt\")"}));
}

TEST(Namespace, WrongKindsNameTheQualifiedElement) {
    Diagnostics diags;
    EXPECT_FALSE(test_util::parse(R"(namespace "n"
material "m" end material
instance "i" "m" end instance
instgroup "g" "m" end instgroup
end namespace
)",
                                  diags));
    EXPECT_EQ(errors(diags),
              (std::vector<std::string>{
                  "t.mi:3:14: error: instance \"n::i\": \"n::m\" is a material, which cannot be "
                  "instanced",
                  "t.mi:4:15: error: instgroup \"n::g\": \"n::m\" is a material, not an instance "
                  "or instgroup"}));
}

}  // namespace
}  // namespace fbtrace::mi
