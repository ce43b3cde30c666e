// Helpers for tests that render scene text in-process and inspect the resolved buffers.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "renderer/session.h"
#include "tests/support/test_support.h"

namespace fbtrace::test {

/// A finished in-process render.
struct Rendered {
    render::ExitCode code = render::ExitCode::kOk;
    Diagnostics diags;
    render::SessionReport report;
    const fb::FrameBufferSet& buffers(std::size_t frame = 0) const {
        return report.frames.at(frame).buffers;
    }
};

/// Renders `scene` (text) from `dir/scene.mi` into `dir`, keeping every frame's buffers.
inline Rendered render_text_in(const TempDir& dir, const std::string& scene,
                               render::SessionOptions options = {}) {
    write_text(dir / "scene.mi", scene);
    options.keep_buffers = true;
    options.outdir = dir.path();
    Rendered r;
    r.code = render::run_session(dir / "scene.mi", options, r.diags, &r.report);
    return r;
}

/// The same in a temporary folder that is gone afterwards (buffers only).
inline Rendered render_text(const std::string& scene, render::SessionOptions options = {}) {
    TempDir dir;
    return render_text_in(dir, scene, options);
}

/// A camera "cam" at the origin looking down −Z (identity instance "cam_i"), focal 1,
/// aperture 1, w × h pixels, with `outputs`.
inline std::string camera(const std::string& outputs, int w = 32, int h = 32) {
    return "camera \"cam\"\n" + outputs + "  focal 1\n  aperture 1\n  aspect " +
           std::to_string(static_cast<double>(w) / h) + "\n  resolution " + std::to_string(w) +
           " " + std::to_string(h) +
           "\nend camera\n"
           "instance \"cam_i\" \"cam\" end instance\n";
}

/// A square object in the plane z = `z`, half-size `s`, counter-clockwise seen from +Z.
inline std::string square(const std::string& name, double z, double s,
                          const std::string& extra = "") {
    const std::string zs = std::to_string(z), a = std::to_string(s), b = std::to_string(-s);
    return "object \"" + name + "\" " + extra + "\n  group\n    " + b + " " + b + " " + zs + "  " +
           a + " " + b + " " + zs + "  " + a + " " + a + " " + zs + "  " + b + " " + a + " " + zs +
           "\n    v 0 v 1 v 2 v 3\n    c 0 1 2 3\n  end group\nend object\n";
}

/// Component `c` of pixel (x, y) of float plane (b, m).
inline float at(const fb::FrameBufferSet& set, fb::BufferId b, fb::Interp m, int x, int y,
                int c = 0) {
    const fb::Plane* p = set.find(b, m);
    return p->values[p->index(set.width(), x, y) + static_cast<std::size_t>(c)];
}

/// The label at pixel (x, y) of integer plane (b, m).
inline std::uint32_t label_at(const fb::FrameBufferSet& set, fb::BufferId b, fb::Interp m, int x,
                              int y) {
    const fb::Plane* p = set.find(b, m);
    return p->labels[p->index(set.width(), x, y)];
}

/// Every plane of `a` equals the one of `b`, bit for bit (`what` names the case on failure).
inline void expect_same_planes(const fb::FrameBufferSet& a, const fb::FrameBufferSet& b,
                               const std::string& what = "") {
    ASSERT_EQ(a.planes().size(), b.planes().size()) << what;
    for (std::size_t i = 0; i < a.planes().size(); ++i) {
        EXPECT_EQ(a.planes()[i].values, b.planes()[i].values) << what << " plane " << i;
        EXPECT_EQ(a.planes()[i].labels, b.planes()[i].labels) << what << " plane " << i;
    }
}

}  // namespace fbtrace::test
