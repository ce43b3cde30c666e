// Procedural test meshes for benchmarks and hard cases: Wavefront OBJ, or a .mi trilist.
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

// The blob's grid: vertex (i, j) for i <= rows, j <= cols, with its normal and uv.
struct BlobGrid {
    std::size_t rows = 0, cols = 0;
};

BlobGrid blob_grid(std::size_t triangles) {
    // 2·n·n triangles for an n × n grid (poles collapse into slivers, kept on purpose).
    const auto n =
        static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(triangles) / 2.0)));
    return {n, n};
}

// Vertex (i, j): position, outward normal and uv.
void blob_vertex(const BlobGrid& g, std::size_t i, std::size_t j, double p[3], double nrm[3],
                 double uv[2]) {
    // Keep theta off the exact poles so normals stay defined.
    const double theta =
        kPi * (0.002 + 0.996 * static_cast<double>(i) / static_cast<double>(g.rows));
    const double phi = 2 * kPi * static_cast<double>(j) / static_cast<double>(g.cols);
    const double eps = 1e-4;
    double pt[3], pp[3];
    position(theta, phi, p);
    position(theta + eps, phi, pt);
    position(theta, phi + eps, pp);
    const double a[3] = {pt[0] - p[0], pt[1] - p[1], pt[2] - p[2]};
    const double b[3] = {pp[0] - p[0], pp[1] - p[1], pp[2] - p[2]};
    // d/dphi × d/dtheta points outwards.
    nrm[0] = b[1] * a[2] - b[2] * a[1];
    nrm[1] = b[2] * a[0] - b[0] * a[2];
    nrm[2] = b[0] * a[1] - b[1] * a[0];
    const double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    for (int c = 0; c < 3; ++c)
        nrm[c] /= len > 0 ? len : 1;
    uv[0] = static_cast<double>(j) / static_cast<double>(g.cols);
    uv[1] = static_cast<double>(i) / static_cast<double>(g.rows);
}

// Calls `vertex(p, nrm, uv)` for every grid vertex, in vertex-number order.
template <class Vertex>
void blob_vertices(const BlobGrid& g, Vertex vertex) {
    for (std::size_t i = 0; i <= g.rows; ++i)
        for (std::size_t j = 0; j <= g.cols; ++j) {
            double p[3], nrm[3], uv[2];
            blob_vertex(g, i, j, p, nrm, uv);
            vertex(p, nrm, uv);
        }
}

// Calls `quad(v00, v01, v11, v10)` with the 0-based vertex numbers of every grid cell.
template <class Quad>
void blob_cells(const BlobGrid& g, Quad quad) {
    for (std::size_t i = 0; i < g.rows; ++i)
        for (std::size_t j = 0; j < g.cols; ++j) {
            const std::size_t v00 = i * (g.cols + 1) + j, v01 = v00 + 1;
            const std::size_t v10 = v00 + g.cols + 1, v11 = v10 + 1;
            quad(v00, v01, v11, v10);
        }
}

bool finish_file(std::FILE* f, const std::filesystem::path& path, std::string& error) {
    if (std::ferror(f) || std::fclose(f) != 0) {
        error = path.string() + ": write failed";
        return false;
    }
    return true;
}

}  // namespace

bool write_blob_obj(const std::filesystem::path& path, std::size_t triangles, std::size_t& written,
                    std::string& error) {
    const BlobGrid g = blob_grid(triangles);
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
        error = path.string() + ": cannot open for writing";
        return false;
    }
    std::fprintf(f, "# fbtrace blob: %zu x %zu grid\n", g.rows, g.cols);
    blob_vertices(g, [&](const double* p, const double* nrm, const double* uv) {
        std::fprintf(f, "v %.7g %.7g %.7g\nvn %.6g %.6g %.6g\nvt %.6g %.6g\n", p[0], p[1], p[2],
                     nrm[0], nrm[1], nrm[2], uv[0], uv[1]);
    });
    written = 0;
    // Counter-clockwise seen from outside.
    blob_cells(g, [&](std::size_t v00, std::size_t v01, std::size_t v11, std::size_t v10) {
        std::fprintf(f, "f %zu/%zu/%zu %zu/%zu/%zu %zu/%zu/%zu\n", v00 + 1, v00 + 1, v00 + 1,
                     v01 + 1, v01 + 1, v01 + 1, v11 + 1, v11 + 1, v11 + 1);
        std::fprintf(f, "f %zu/%zu/%zu %zu/%zu/%zu %zu/%zu/%zu\n", v00 + 1, v00 + 1, v00 + 1,
                     v11 + 1, v11 + 1, v11 + 1, v10 + 1, v10 + 1, v10 + 1);
        written += 2;
    });
    return finish_file(f, path, error);
}

bool write_blob_mi(const std::filesystem::path& path, const std::string& object,
                   std::size_t triangles, std::size_t& written, std::string& error) {
    const BlobGrid g = blob_grid(triangles);
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
        error = path.string() + ": cannot open for writing";
        return false;
    }
    const std::size_t vertices = (g.rows + 1) * (g.cols + 1);
    written = 2 * g.rows * g.cols;
    std::fprintf(f, "# fbtrace blob: %zu x %zu grid\nobject \"%s\"\n", g.rows, g.cols,
                 object.c_str());
    std::fprintf(f, "    trilist vertex %zu p n t 2 triangle %zu\n    [\n", vertices, written);
    blob_vertices(g, [&](const double* p, const double* nrm, const double* uv) {
        std::fprintf(f, "    %.7g %.7g %.7g %.6g %.6g %.6g %.6g %.6g\n", p[0], p[1], p[2], nrm[0],
                     nrm[1], nrm[2], uv[0], uv[1]);
    });
    std::fprintf(f, "    ]\n    [\n");
    blob_cells(g, [&](std::size_t v00, std::size_t v01, std::size_t v11, std::size_t v10) {
        std::fprintf(f, "    %zu %zu %zu %zu %zu %zu\n", v00, v01, v11, v00, v11, v10);
    });
    std::fprintf(f, "    ]\n    end trilist\nend object\n");
    return finish_file(f, path, error);
}

}  // namespace fbtrace::tools
