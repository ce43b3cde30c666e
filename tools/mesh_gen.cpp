// Procedural test meshes for benchmarks and hard cases, written as Wavefront OBJ.
#include "tools/mesh_gen.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace fbtrace::tools {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Radius of the blob in direction (theta, phi): a sphere with low-frequency bumps that fade
// out towards the poles (sin² theta) so the surface stays smooth there.
double radius(double theta, double phi) {
    const double s = std::sin(theta);
    return 1.0 + s * s *
                     (0.08 * std::sin(5 * theta) * std::cos(4 * phi) +
                      0.04 * std::sin(11 * phi + 2 * theta));
}

void position(double theta, double phi, double p[3]) {
    const double r = radius(theta, phi);
    p[0] = r * std::sin(theta) * std::cos(phi);
    p[1] = r * std::cos(theta);
    p[2] = r * std::sin(theta) * std::sin(phi);
}

}  // namespace

bool write_blob_obj(const std::filesystem::path& path, std::size_t triangles, std::size_t& written,
                    std::string& error) {
    // 2·n·n triangles for an n × n grid (poles collapse into slivers, kept on purpose).
    const auto n =
        static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(triangles) / 2.0)));
    const std::size_t rows = n, cols = n;
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
        error = path.string() + ": cannot open for writing";
        return false;
    }
    std::fprintf(f, "# fbtrace blob: %zu x %zu grid\n", rows, cols);
    const double eps = 1e-4;
    for (std::size_t i = 0; i <= rows; ++i) {
        // Keep theta off the exact poles so normals stay defined.
        const double theta =
            kPi * (0.002 + 0.996 * static_cast<double>(i) / static_cast<double>(rows));
        for (std::size_t j = 0; j <= cols; ++j) {
            const double phi = 2 * kPi * static_cast<double>(j) / static_cast<double>(cols);
            double p[3], pt[3], pp[3];
            position(theta, phi, p);
            position(theta + eps, phi, pt);
            position(theta, phi + eps, pp);
            const double a[3] = {pt[0] - p[0], pt[1] - p[1], pt[2] - p[2]};
            const double b[3] = {pp[0] - p[0], pp[1] - p[1], pp[2] - p[2]};
            // d/dphi × d/dtheta points outwards.
            double nrm[3] = {b[1] * a[2] - b[2] * a[1], b[2] * a[0] - b[0] * a[2],
                             b[0] * a[1] - b[1] * a[0]};
            const double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
            for (double& c : nrm)
                c /= len > 0 ? len : 1;
            std::fprintf(f, "v %.7g %.7g %.7g\nvn %.6g %.6g %.6g\nvt %.6g %.6g\n", p[0], p[1], p[2],
                         nrm[0], nrm[1], nrm[2], static_cast<double>(j) / cols,
                         static_cast<double>(i) / rows);
        }
    }
    written = 0;
    for (std::size_t i = 0; i < rows; ++i) {
        for (std::size_t j = 0; j < cols; ++j) {
            const std::size_t v00 = i * (cols + 1) + j + 1, v01 = v00 + 1;
            const std::size_t v10 = v00 + cols + 1, v11 = v10 + 1;
            // Counter-clockwise seen from outside.
            std::fprintf(f, "f %zu/%zu/%zu %zu/%zu/%zu %zu/%zu/%zu\n", v00, v00, v00, v01, v01, v01,
                         v11, v11, v11);
            std::fprintf(f, "f %zu/%zu/%zu %zu/%zu/%zu %zu/%zu/%zu\n", v00, v00, v00, v11, v11, v11,
                         v10, v10, v10);
            written += 2;
        }
    }
    if (std::ferror(f) || std::fclose(f) != 0) {
        error = path.string() + ": write failed";
        return false;
    }
    return true;
}

}  // namespace fbtrace::tools
