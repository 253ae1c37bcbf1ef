#include "scene/camera.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "common/check.h"

namespace rc5d::scene {

PinholeCamera::PinholeCamera(const Viewpoint& view, int width, int height)
    : width_(width), height_(height), eye_(view.position) {
    RC5D_CHECK(width >= 1 && height >= 1);
    RC5D_CHECK(viewpoint_problem(view).empty());
    forward_ = unit_vector(view.direction);
    right_ = unit_vector(glm::cross(forward_, view.up));
    up_ = glm::cross(right_, forward_);
    half_height_ = std::tan(view.fovy_degrees * std::numbers::pi / 360.0);
    half_width_ = half_height_ * double(width) / double(height);
}

glm::dvec3 PinholeCamera::direction(double x, double y) const {
    const double sx = (2.0 * x / width_ - 1.0) * half_width_;
    const double sy = (1.0 - 2.0 * y / height_) * half_height_;
    return forward_ + sx * right_ + sy * up_;
}

Ray PinholeCamera::ray(int i, int j) const {
    const glm::dvec3 d = glm::normalize(direction(i + 0.5, j + 0.5));
    Ray ray;
    ray.org = glm::vec3(eye_);
    ray.dir = glm::vec3(d);
    return ray;
}

glm::dmat4 PinholeCamera::world_to_clip(double near, double far) const {
    RC5D_CHECK(near > 0.0 && far > near);
    // Eye space: x right, y up, looking down -z (OpenGL).
    glm::dmat4 view(1.0);
    for (int k = 0; k < 3; ++k) {
        view[k][0] = right_[k];
        view[k][1] = up_[k];
        view[k][2] = -forward_[k];
    }
    view[3][0] = -glm::dot(right_, eye_);
    view[3][1] = -glm::dot(up_, eye_);
    view[3][2] = glm::dot(forward_, eye_);
    // Symmetric frustum with the image plane at unit distance spanning
    // [-half_width, half_width] x [-half_height, half_height]. OpenGL's
    // window y grows upwards, so row 0 (top) is window y = height - 1;
    // the rasteriser flips rows, not this matrix.
    glm::dmat4 projection(0.0);
    projection[0][0] = 1.0 / half_width_;
    projection[1][1] = 1.0 / half_height_;
    projection[2][2] = -(far + near) / (far - near);
    projection[2][3] = -1.0;
    projection[3][2] = -2.0 * far * near / (far - near);
    return projection * view;
}

}  // namespace rc5d::scene
