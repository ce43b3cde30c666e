// CameraModel: raster position -> world-space ray for mental ray's pin-hole and
// orthographic cameras (SCENE.md "camera", SPEC.md "Raster and sample positions").
#pragma once

#include <glm/glm.hpp>

#include "renderer/world.h"

namespace fbtrace::render {

/// Maps raster (x, y) — pixel (i, j) covers [i, i+1) × [j, j+1), j = 0 the bottom row — to a
/// ray whose camera-space direction has z = −1, so the hit distance t equals the depth along
/// the view axis (the z buffer) for both projections. A moving camera is placed at the ray's
/// time by linear interpolation of world_from_camera over the motion interval 0..1, as Embree
/// interpolates the instances' matrices.
class CameraModel {
  public:
    CameraModel(const WorldCamera& camera, int width, int height);

    /// World-space origin and direction of the ray through raster (x, y) at `time`.
    void ray(float x, float y, float time, glm::vec3& origin, glm::vec3& direction) const {
        const float fx = (x - offset_x_) * sx_ - half_w_;
        const float fy = (y - offset_y_) * sy_ - half_h_;
        if (moving_) return moving_ray(fx, fy, time, origin, direction);
        if (orthographic_) {
            origin = eye_ + fx * axis_x_ + fy * axis_y_;
            direction = -axis_z_;
        } else {
            origin = eye_;
            direction = fx * axis_x_ + fy * axis_y_ - axis_z_;
        }
    }

    float clip_near() const { return near_; }
    float clip_far() const { return far_; }
    int width() const { return width_; }
    int height() const { return height_; }
    /// The world-space view axis (camera −Z) and camera position (ortho: the film centre), at
    /// time 0.
    glm::vec3 view_axis() const { return -axis_z_; }
    glm::vec3 eye() const { return eye_; }

    /// True when the camera moves over the motion interval (motion on).
    bool moving() const { return moving_; }
    /// A world point seen by the camera at the end of the interval, moved to where it lies
    /// relative to the camera at time 0: world_from_camera(0) · camera_from_world(1) · p.
    glm::vec3 relative_to_start(const glm::vec3& p_end) const {
        return glm::vec3(start_from_end_ * glm::vec4(p_end, 1.0f));
    }

  private:
    void moving_ray(float fx, float fy, float time, glm::vec3& origin, glm::vec3& direction) const;

    int width_, height_;
    bool orthographic_;
    float sx_, sy_, half_w_, half_h_;
    float offset_x_, offset_y_;
    float near_, far_;
    glm::vec3 eye_, axis_x_, axis_y_, axis_z_;
    bool moving_ = false;
    glm::vec3 end_eye_, end_axis_x_, end_axis_y_, end_axis_z_;  // at time 1
    glm::mat4 start_from_end_{1.0f};
};

}  // namespace fbtrace::render
