// The benchmarks' generated scene: a blob mesh on a ground plane, as .mi text and files.
#include "tools/bench_scene.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "tools/mesh_gen.h"

namespace fbtrace::tools {

namespace fs = std::filesystem;

// The bench scene: the blob mesh on a ground plane, a shadowing point light, a camera that
// the blob fills. `outputs` are null-format statements that choose the buffers.
std::string scene_text(const std::string& mesh, const std::string& outputs) {
    return "options \"opt\"\n"
           "    samples 0 0\n"
           "    contrast 0.1 0.1 0.1 0.1\n"
           "    jitter 1\n"
           "    motion on\n"
           "    frame buffer 0 \"+rgba_fp\"\n"
           "    \"fb0 content\" \"albedo\"\n"
           "end options\n"
           "light \"key\" \"mib_light_point\" ( \"color\" 1 1 1, \"shadow\" on ) origin 0 0 0 end "
           "light\n"
           "instance \"key_i\" \"key\" transform 1 0 0 0 0 1 0 0 0 0 1 0 -3 -4 -2 1 end instance\n"
           "material \"red\" \"mib_illum_phong\" ( \"ambient\" 0.05 0.05 0.05, \"ambience\" 1 1 "
           "1,\n"
           "    \"diffuse\" 0.7 0.2 0.2, \"specular\" 0.4 0.4 0.4, \"exponent\" 30 ) end "
           "material\n"
           "material \"grey\" \"mib_illum_lambert\" ( \"diffuse\" 0.6 0.6 0.6 ) end material\n"
           "camera \"cam\"\n" +
           outputs +
           "    focal 1\n    aperture 1\n    aspect 1.3333333\n    resolution 640 480\n"
           "end camera\n"
           "instance \"cam_i\" \"cam\" transform 1 0 0 0 0 1 0 0 0 0 1 0 0 -0.2 -2.6 1 end "
           "instance\n"
           "object \"blob\" tag 2 file \"" +
           mesh +
           "\" end object\n"
           "instance \"blob_i\" \"blob\" material \"red\" end instance\n"
           "object \"floor\" tag 1\n"
           "    group\n"
           "        -20 -1.1 20   20 -1.1 20   20 -1.1 -20   -20 -1.1 -20\n"
           "        v 0 v 1 v 2 v 3\n"
           "        c 0 1 2 3\n"
           "    end group\n"
           "end object\n"
           "instance \"floor_i\" \"floor\" material \"grey\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"key_i\" \"blob_i\" \"floor_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

const char* const kAllBuffers =
    "    output \"+rgba\" \"null\" \"rgba\"\n"
    "    output \"-z\" \"null\" \"z\"\n"
    "    output \"+n\" \"null\" \"n\"\n"
    "    output \"-m\" \"null\" \"m\"\n"
    "    output \"tag\" \"null\" \"tag\"\n"
    "    output \"coverage\" \"null\" \"coverage\"\n"
    "    output \"fb0\" \"null\" \"fb0\"\n";
const char* const kZnTag =
    "    output \"z\" \"null\" \"z\"\n"
    "    output \"n\" \"null\" \"n\"\n"
    "    output \"tag\" \"null\" \"tag\"\n";

// Writes the mesh (once) and a scene using it; returns the scene's path.
fs::path make_scene(const fs::path& dir, const char* size_name, std::size_t triangles,
                    const char* outputs, const char* tag) {
    const fs::path mesh = dir / ("blob" + std::string(size_name) + ".obj");
    std::size_t written = 0;
    std::string error;
    if (!fs::exists(mesh) && !write_blob_obj(mesh, triangles, written, error)) {
        std::fprintf(stderr, "fbbench: %s\n", error.c_str());
        std::exit(1);
    }
    const fs::path scene = dir / ("bench" + std::string(size_name) + "-" + tag + ".mi");
    std::ofstream(scene) << scene_text(mesh.filename().string(), outputs);
    return scene;
}

bool render_report(const std::filesystem::path& scene, const render::SessionOptions& options,
                   render::SessionReport& report) {
    Diagnostics diags;
    if (render::run_session(scene, options, diags, &report) == render::ExitCode::kOk &&
        !report.frames.empty())
        return true;
    std::fprintf(stderr, "%s", diags.format().c_str());
    return false;
}

}  // namespace fbtrace::tools
