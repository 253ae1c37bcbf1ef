// Pinhole camera from a viewpoint: the primary rays of `render` and `eval`,
// and the frustum a rasteriser uses for the same picture.
//
// Pixel (i, j), rows top to bottom, has its centre at (i + 0.5, j + 0.5);
// its ray leaves the eye through that centre of the image plane at unit
// distance along the view direction. Computed in double, then rounded once.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "common/ray.h"
#include "scene/views.h"

namespace rc5d::scene {

class PinholeCamera {
public:
    // `view` must pass viewpoint_problem(); width and height >= 1.
    PinholeCamera(const Viewpoint& view, int width, int height);

    [[nodiscard]] int width() const { return width_; }
    [[nodiscard]] int height() const { return height_; }
    [[nodiscard]] const glm::dvec3& eye() const { return eye_; }
    [[nodiscard]] const glm::dvec3& forward() const { return forward_; }  // unit
    [[nodiscard]] const glm::dvec3& right() const { return right_; }      // unit
    [[nodiscard]] const glm::dvec3& up() const { return up_; }            // unit, orthogonal

    // The direction through a point of the image given in pixel units
    // (x to the right, y downwards from the top-left corner); not unit length:
    // its component along forward() is 1.
    [[nodiscard]] glm::dvec3 direction(double x, double y) const;
    // The primary ray of pixel (i, j): origin at the eye, unit direction.
    [[nodiscard]] Ray ray(int i, int j) const;

    // OpenGL world-to-clip matrix (clip z in [-w, w] between `near` and
    // `far`) whose viewport mapping puts pixel centres where ray() shoots,
    // with rows counted from the top.
    [[nodiscard]] glm::dmat4 world_to_clip(double near, double far) const;

private:
    int width_;
    int height_;
    glm::dvec3 eye_;
    glm::dvec3 forward_;
    glm::dvec3 right_;
    glm::dvec3 up_;
    double half_height_;  // tan(fovy / 2)
    double half_width_;   // tan(fovy / 2) * width / height
};

}  // namespace rc5d::scene
