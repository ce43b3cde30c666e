// Triangulation of planar 3D polygons with holes: hole bridging, then ear clipping.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace fbtrace::render {

/// Newell normal of the loop `loop` (indices into `points`); its length is twice the area.
glm::dvec3 newell_normal(std::span<const glm::vec3> points, std::span<const std::uint32_t> loop);

/// Triangulates the planar polygon whose outer loop and holes are index lists into `points`.
/// Triangles index `points` and turn counter-clockwise seen from the front (the side from
/// which the outer loop turns counter-clockwise); zero-area parts produce no triangles.
std::vector<glm::uvec3> triangulate_polygon(std::span<const glm::vec3> points,
                                            std::span<const std::uint32_t> outer,
                                            std::span<const std::vector<std::uint32_t>> holes = {});

}  // namespace fbtrace::render
