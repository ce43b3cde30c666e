// Fuzz target `shader_params`: the parameter list of an output shader statement, parsed by the
// scene parser and checked against the shader's declaration (output/shader_call.cpp), with the
// scene around it fixed (docs/reliability.md "Fuzzing").
//
// Input: one byte choosing the shader (the built-ins, then one no registry knows), then the
// text that follows `output "TYPE" "SHADER"` in the camera: normally `( "name" value, ... )`.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "renderer/mi/lexer.h"
#include "renderer/session.h"
#include "tests/fuzz/fuzz_messages.h"

namespace {

struct Subject {
    std::string_view shader;
    std::string_view type;  // a type list the shader takes
};

// The built-in output shaders (fbtrace --list-shaders) and the user buffer each writes.
constexpr std::array<Subject, 10> kSubjects = {{
    {"depth_fade", "+rgba"},
    {"glow", "+rgba"},
    {"dof", "+rgba"},
    {"motion_blur", "+rgba"},
    {"motion_vectors", "fb2"},
    {"label_matte", "fb3"},
    {"contour", "+rgba"},
    {"filter", "+rgba"},
    {"exposure_gamma", "+rgba"},
    {"not_a_builtin", "+rgba"},
}};

// A scene every shader can run in: user buffers 0..3 and one object; the statement goes into
// the camera between `kBefore` and `kAfter`.
constexpr std::string_view kBefore = R"(options "opt"
    samples 0 0
    motion on
    frame buffer 0 "+rgba_fp"
    "fb0 content" "albedo"
    frame buffer 1 "-rgb_fp"
    frame buffer 2 "-rgba_fp"
    frame buffer 3 "+rgba_fp"
end options
object "box" tag 3
    group
        0 0 0  1 0 0  1 1 0
        v 0 v 1 v 2
        p 0 1 2
    end group
end object
instance "box_i" "box" end instance
camera "cam"
    framebuffer "beauty" datatype "rgba" filename "beauty.ct" filetype "ct"
)";
constexpr std::string_view kAfter = R"(
    resolution 8 6
end camera
instance "cam_i" "cam" end instance
instgroup "root" "cam_i" "box_i" end instgroup
render "root" "cam_i" "opt"
)";

// No include file exists: a `$include` line in the input reads nothing from disk.
class NoFiles : public fbtrace::mi::IncludeFiles {
  public:
    bool exists(const std::filesystem::path&) const override { return false; }
    std::optional<std::string> read(const std::filesystem::path&,
                                    std::string& reason) const override {
        reason = "no files";
        return std::nullopt;
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const Subject& s = kSubjects[data[0] % kSubjects.size()];
    std::string scene(kBefore);
    scene += "    output \"";
    scene += s.type;
    scene += "\" \"";
    scene += s.shader;
    scene += "\" ";
    scene.append(reinterpret_cast<const char*>(data + 1), size - 1);
    scene += kAfter;
    fbtrace::mi::ParseOptions parse;
    const NoFiles no_files;
    parse.include_files = &no_files;
    fbtrace::render::SessionOptions options;
    options.safe = true;
    fbtrace::Diagnostics diags;
    fbtrace::render::check_scene_text(scene, "params.mi", "/fuzz", parse, options, diags);
    fbtrace::fuzz::report(diags);
    return 0;
}
