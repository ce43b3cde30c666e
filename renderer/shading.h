// Shading: mib_illum_lambert / mib_illum_phong with point, spot and infinite lights.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "renderer/world.h"

namespace fbtrace::render {

/// The light arriving at a surface point from one light, before shadowing.
struct LightSample {
    glm::vec3 to_light;  // unit vector towards the light
    float distance;      // to the light; infinite lights: +inf
    float cosine;        // between the shading normal and to_light, > 0
    glm::vec3 color;     // light colour times the spot falloff
};

/// Fills `out` for light `l` at point `p` with shading normal `n`; false if the light
/// cannot reach the front of the surface (behind it, outside a spot cone, zero colour).
inline bool sample_light(const WorldLight& l, const glm::vec3& p, const glm::vec3& n,
                         LightSample& out) {
    glm::vec3 d;
    if (l.type == LightType::kInfinite) {
        d = -l.direction;
        out.distance = INFINITY;
    } else {
        d = l.position - p;
        const float len = glm::length(d);
        if (!(len > 0.0f)) return false;
        d /= len;
        out.distance = len;
    }
    out.cosine = glm::dot(n, d);
    if (!(out.cosine > 0.0f)) return false;
    out.color = l.color;
    if (l.type == LightType::kSpot) {
        // spread: cosine of the outer cone; cone: cosine of the inner, fully lit cone.
        const float c = glm::dot(-d, l.direction);
        if (c < l.spread) return false;
        if (l.cone > l.spread && c < l.cone) out.color *= (c - l.spread) / (l.cone - l.spread);
    }
    out.to_light = d;
    return out.color.r > 0.0f || out.color.g > 0.0f || out.color.b > 0.0f;
}

/// Adds one light's diffuse and Phong specular terms; `view` points from the surface to the
/// eye; `visibility` is 1 unshadowed, the light's factor when occluded.
inline void add_light(const WorldMaterial& m, const LightSample& ls, float visibility,
                      const glm::vec3& n, const glm::vec3& view, glm::vec3& diffuse,
                      glm::vec3& specular) {
    const glm::vec3 light = ls.color * visibility;
    diffuse += m.diffuse * light * ls.cosine;
    if (m.model == ShaderModel::kPhong) {
        const glm::vec3 r = 2.0f * ls.cosine * n - ls.to_light;  // mirror of to_light
        const float rv = glm::dot(r, view);
        if (rv > 0.0f) specular += m.specular * light * std::pow(rv, m.exponent);
    }
}

}  // namespace fbtrace::render
