// The one complete real export of tests/mi-corpus (Maya 2017, file 01) renders through
// build/fbtrace: exit 0 at its own size and at a small one, every file its framebuffer blocks
// name written, and the cube where the camera's own projection puts it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "output/formats/format.h"
#include "renderer/mi/parser.h"
#include "tests/e2e/e2e_support.h"

namespace fbtrace {
namespace {

namespace fs = std::filesystem;

fs::path corpus_file() {
    return test::source_dir() / "tests/mi-corpus/01_maya2017_cube_trilist_framebuffers.mi";
}

// The cube's eight corners in raster space (y = 0 the bottom row), projected with the camera
// as SCENE.md defines it: the camera instance's transform maps world to camera space, the
// cube instance's maps world to object space; film x = X·focal/−Z spans the aperture over the
// width, film y the height aperture/aspect.
std::vector<glm::dvec2> projected_corners(int width, int height) {
    Diagnostics diags;
    const auto scene = mi::parse_scene_file(corpus_file(), mi::ParseOptions{}, diags);
    EXPECT_TRUE(scene) << diags.format();
    if (!scene) return {};
    auto instance = [&](const char* name) -> const render::Instance& {
        return scene->instances[scene->find(name, render::SceneDesc::Kind::kInstance)->index];
    };
    const render::Camera& cam = scene->cameras[0];
    const glm::dmat4 camera_from_object =
        instance("persp").transform * glm::inverse(instance("pCube1").transform);
    std::vector<glm::dvec2> corners;
    for (int k = 0; k < 8; ++k) {
        const glm::dvec4 p_object((k & 1) ? 0.5 : -0.5, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5,
                                  1.0);
        const glm::dvec4 p = camera_from_object * p_object;
        EXPECT_LT(p.z, 0.0) << "corner " << k << " behind the camera";
        const double fx = p.x * cam.focal / -p.z;
        const double fy = p.y * cam.focal / -p.z;
        const double film_height = cam.aperture / cam.aspect;
        corners.push_back({(fx / cam.aperture + 0.5) * width, (fy / film_height + 0.5) * height});
    }
    return corners;
}

// The convex hull of points, counter-clockwise (monotone chain).
std::vector<glm::dvec2> hull(std::vector<glm::dvec2> p) {
    std::sort(p.begin(), p.end(),
              [](auto a, auto b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<glm::dvec2> h(2 * p.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0)
            --k;
        h[k++] = p[i];
    }
    for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0)
            --k;
        h[k++] = p[i - 1];
    }
    h.resize(k - 1);
    return h;
}

// Signed distance of q from the hull's boundary: positive inside, in pixels.
double inside_by(const std::vector<glm::dvec2>& h, glm::dvec2 q) {
    double d = 1e30;
    for (std::size_t i = 0; i < h.size(); ++i) {
        const glm::dvec2 a = h[i], b = h[(i + 1) % h.size()];
        const glm::dvec2 e = b - a;
        d = std::min(d, (e.x * (q.y - a.y) - e.y * (q.x - a.x)) / glm::length(e));
    }
    return d;
}

TEST(MayaCorpus, RendersAtItsOwnSizeAndWritesItsFramebufferFile) {
    for (const char* resolution : {"", "--resolution 160 67"}) {
        test::TempDir out;
        const auto r = test::render(corpus_file(), out.path(), resolution);
        ASSERT_EQ(r.exit_code, 0) << resolution << "\n" << r.err;
        // The framebuffer block's rgba_h cannot go into png: the nearest type, with a warning.
        EXPECT_NE(r.err.find("framebuffer \"mayaColor\": \"png\" cannot hold \"rgba_h\"; writing "
                             "\"rgba_16\" instead"),
                  std::string::npos)
            << r.err;
        // Its folder did not exist: it is created under --outdir.
        const fs::path png = out / "images/cube.0001.png";
        ASSERT_TRUE(fs::exists(png)) << r.err;
        const fb::TypedImage im = test::read_image(png);
        EXPECT_EQ(im.type, fb::DataTypeId::kRgba16);
        EXPECT_EQ(im.width, *resolution ? 160 : 800);
        EXPECT_EQ(im.height, *resolution ? 67 : 333);
        // The two Maya output shaders are not fbtrace's: skipped, counted on the last line.
        EXPECT_NE(r.err.find("2 output statements skipped"), std::string::npos) << r.err;
        // The cube is opaque where its corners project (alpha is bridged between samples one
        // per 4 x 4 pixels apart at the file's `samples -2 0`, hence no exact 1 at the edges).
        const std::vector<glm::dvec2> h = hull(projected_corners(im.width, im.height));
        int inside = 0;
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                if (inside_by(h, {x + 0.5, y + 0.5}) > 4.0) {
                    ++inside;
                    EXPECT_GT(im.uint_at(x, y, 3), 65535u * 9 / 10) << x << " " << y;
                }
        EXPECT_GT(inside, im.width * im.height / 20);
    }
}

TEST(MayaCorpus, TheCubeLiesWhereTheCameraProjectsIt) {
    // The same file with a label on the cube and a label file: every pixel well inside the
    // projected corners shows the cube, none well outside does.
    test::TempDir dir;
    std::string text = test::read_text(corpus_file());
    const std::size_t render_at = text.rfind("\nrender ");
    ASSERT_NE(render_at, std::string::npos);
    text.insert(render_at + 1,
                "incremental instance \"pCube1\" tag 7 end instance\n"
                "incremental camera \"perspShape\" output \"-tag\" \"tt\" \"label.tt\" "
                "end camera\n");
    test::write_text(dir / "cube.mi", text);
    const auto r = test::render(dir / "cube.mi", dir.path(), "--resolution 200 83 --samples 0 0");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fb::TypedImage labels = test::read_image(dir / "label.tt");
    ASSERT_EQ(labels.width, 200);
    ASSERT_EQ(labels.height, 83);
    const std::vector<glm::dvec2> h = hull(projected_corners(200, 83));
    ASSERT_GE(h.size(), 4u);
    int inside = 0, outside = 0;
    for (int y = 0; y < labels.height; ++y)
        for (int x = 0; x < labels.width; ++x) {
            const double d = inside_by(h, {x + 0.5, y + 0.5});
            const std::uint32_t label = labels.uint_at(x, y, 0);
            if (d > 1.0) {
                ++inside;
                EXPECT_EQ(label, 7u) << "inside at " << x << " " << y;
            } else if (d < -1.0) {
                ++outside;
                EXPECT_NE(label, 7u) << "outside at " << x << " " << y;
            }
        }
    EXPECT_GT(inside, 500);
    EXPECT_GT(outside, 10000);
}

}  // namespace
}  // namespace fbtrace
