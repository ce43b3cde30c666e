// What the end-to-end tests share: running build/fbtrace on a scene and reading its files back
// with fbtrace's own readers.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "output/formats/format.h"
#include "tests/support/test_support.h"

namespace fbtrace::test {

/// build/fbtrace SCENE --quiet --outdir OUT EXTRA, with ENV before it.
inline RunResult render(const std::filesystem::path& scene, const std::filesystem::path& out,
                        const std::string& extra = "", const std::string& env = "") {
    std::string cmd = env;
    if (!cmd.empty()) cmd += ' ';
    cmd += shell_quote((binary_dir() / "fbtrace").string()) + " " + shell_quote(scene.string()) +
           " --quiet --outdir " + shell_quote(out.string()) + " " + extra;
    return run(cmd);
}

/// A file read with fbtrace's reader for its format (by content, else extension); a failed
/// read fails the test and gives an empty image.
inline fb::TypedImage read_image(const std::filesystem::path& p) {
    const auto bytes = read_bytes(p);
    const output::FormatDesc* f = output::detect_format(bytes, p.string());
    EXPECT_NE(f, nullptr) << p;
    std::string error;
    auto im = f && f->read ? f->read(bytes, p.string(), error) : std::nullopt;
    EXPECT_TRUE(im) << p << ": " << error;
    return im ? *im : fb::TypedImage{};
}

// A plane at depth 5 covering the view (label 7) with a 16×12 camera; `outputs` and `extra`
// (links, options lines) make the test.
inline std::string plane_scene(const std::string& outputs, const std::string& links = "",
                               const std::string& options = "") {
    return links + "options \"opt\"\n  samples 0 0\n  frame buffer 1 \"-rgba_fp\"\n" + options +
           "end options\n"
           "light \"l\" \"mib_light_infinite\" ( \"color\" 1 1 1 ) direction 0 0 -1 end light\n"
           "instance \"l_i\" \"l\" end instance\n"
           "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.5 0.6 0.7 ) end material\n"
           "camera \"cam\"\n" +
           outputs +
           "  focal 1 aperture 1 aspect 1.3333333 resolution 16 12\nend camera\n"
           "instance \"cam_i\" \"cam\" end instance\n"
           "object \"plane\" tag 7 group -20 -20 -5  20 -20 -5  20 20 -5  -20 20 -5 "
           "v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
           "instance \"plane_i\" \"plane\" material \"m\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"l_i\" \"plane_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

}  // namespace fbtrace::test
