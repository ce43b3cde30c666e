// CameraModel: raster position -> world-space ray.
#include "renderer/camera_model.h"

namespace fbtrace::render {

CameraModel::CameraModel(const WorldCamera& camera, int width, int height)
    : width_(width), height_(height) {
    const Camera& c = *camera.desc;
    orthographic_ = c.orthographic;
    // Film: aperture wide, aperture / aspect high. Perspective film coordinates are divided
    // by the focal length so that the ray's camera-space z component is −1.
    const float film_w = c.aperture;
    const float film_h = c.aperture / c.aspect;
    const float scale = orthographic_ ? 1.0f : 1.0f / c.focal;
    sx_ = film_w * scale / static_cast<float>(width);
    sy_ = film_h * scale / static_cast<float>(height);
    half_w_ = 0.5f * film_w * scale;
    half_h_ = 0.5f * film_h * scale;
    // offset is given in the scene's raster; scale it with --resolution overrides.
    offset_x_ = c.offset_x * static_cast<float>(width) / static_cast<float>(c.width);
    offset_y_ = c.offset_y * static_cast<float>(height) / static_cast<float>(c.height);
    near_ = c.clip_near;
    far_ = c.clip_far;
    const glm::dmat4& m = camera.world_from_camera;
    eye_ = glm::vec3(m[3]);
    axis_x_ = glm::vec3(m[0]);
    axis_y_ = glm::vec3(m[1]);
    axis_z_ = glm::vec3(m[2]);
    moving_ = camera.moving;
    const glm::dmat4& e = camera.world_from_camera_at_end;
    end_eye_ = glm::vec3(e[3]);
    end_axis_x_ = glm::vec3(e[0]);
    end_axis_y_ = glm::vec3(e[1]);
    end_axis_z_ = glm::vec3(e[2]);
    start_from_end_ = glm::mat4(m * glm::inverse(e));
}

void CameraModel::moving_ray(float fx, float fy, float time, glm::vec3& origin,
                             glm::vec3& direction) const {
    // The columns of world_from_camera(t) = (1 − t)·M0 + t·M1.
    const float s = 1.0f - time;
    const glm::vec3 eye = s * eye_ + time * end_eye_;
    const glm::vec3 ax = s * axis_x_ + time * end_axis_x_;
    const glm::vec3 ay = s * axis_y_ + time * end_axis_y_;
    const glm::vec3 az = s * axis_z_ + time * end_axis_z_;
    if (orthographic_) {
        origin = eye + fx * ax + fy * ay;
        direction = -az;
    } else {
        origin = eye;
        direction = fx * ax + fy * ay - az;
    }
}

}  // namespace fbtrace::render
