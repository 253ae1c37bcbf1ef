// What one render is asked to draw: a world-to-clip matrix and a viewport
// (DESIGN.md, Samples). The two sample kinds of the visibility module and the
// pinhole camera of `render` each build one, and each also knows the exact ray
// it means by every pixel, so that tests can hold the rasteriser against ray
// casting.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "common/ray.h"
#include "common/ray_space.h"
#include "scene/camera.h"

namespace rc5d::raster {

inline constexpr int kMaxViewportSize = 4096;

// OpenGL conventions: clip = world_to_clip * (x, y, z, 1), visible where
// -w <= x, y, z <= w, with window x = (x/w + 1) / 2 * width. Rows are stored
// top to bottom: row j is window y = height - j from the bottom, so clip
// y = +w is the top edge of row 0.
//
// A view may be a window of a larger frame: the matrix then maps to a
// frame_width x frame_height viewport, and the picture is that viewport's
// pixels [x0, x0 + width) x [y0, y0 + height) (rows down from the top).
// SoftRenderer snaps corners and places depth planes in the frame's pixel
// grid, so a window's pixels are those of the whole frame's render, bit for
// bit; the OpenGL backends offset their viewport, and their own float
// viewport transform may round an edge pixel differently. frame_width == 0
// (the default): no window, the frame is the picture.
struct View {
    glm::dmat4 world_to_clip{1.0};
    int width = 1;   // 1 .. kMaxViewportSize
    int height = 1;  // 1 .. kMaxViewportSize
    int x0 = 0, y0 = 0;
    int frame_width = 0, frame_height = 0;  // 0, or 1 .. kMaxViewportSize

    // The viewport the matrix maps to.
    [[nodiscard]] int full_width() const { return frame_width == 0 ? width : frame_width; }
    [[nodiscard]] int full_height() const { return frame_height == 0 ? height : frame_height; }
    // The window [x0, x0 + width) x [y0, y0 + height) of this view's picture
    // (which must hold it), in the same frame.
    [[nodiscard]] View window(int x0, int y0, int width, int height) const;
};

// A point-sample: from `origin`, the directions of one face whose (u, v) lie
// in [u0, u1] x [v0, v1], as an off-axis perspective frustum (glFrustum-like)
// whose image rectangle is exactly that range. Pixel (i, j) is the ray from
// the origin with u = u0 + (i + 0.5)(u1 - u0)/W, v = v0 + (j + 0.5)(v1 - v0)/H;
// depth runs along the face's axis from `near` to `far` (both > 0).
struct PointSampleView {
    glm::dvec3 origin{0.0};
    DirectionFace face{0};
    double u0 = -1.0, u1 = 1.0, v0 = -1.0, v1 = 1.0;
    double near = 1e-3, far = 1.0;

    [[nodiscard]] View view(int width, int height) const;
    // The ray of pixel (i, j): tmin = near, tmax = far, the direction with
    // |d[axis]| = 1, so t is the distance along the axis.
    [[nodiscard]] Ray pixel_ray(int i, int j, int width, int height) const;
};

// An area-sample: parallel rays in the fixed direction (u, v) of a face,
// leaving a rectangle of the origin box's surface (the face of `box` whose
// normal is `normal_axis`, on its low side or high side). A sheared
// orthographic view with the rectangle itself as the front clipping plane.
// Pixel (i, j) is the ray from the rectangle's point at fractional
// coordinates ((i + 0.5)/W, (j + 0.5)/H) along the axes (n + 1) % 3 and
// (n + 2) % 3, n = normal_axis. The direction must not be parallel to the
// rectangle and must leave the box through it (d[normal_axis] > 0 on the
// high side, < 0 on the low side); depth runs from the rectangle to `far`
// in units of the direction (t along d, |d[face axis]| = 1).
struct AreaSampleView {
    glm::dvec3 box_lo{0.0}, box_hi{1.0};
    int normal_axis = 0;
    bool high_side = true;
    DirectionFace face{0};
    double u = 0.0, v = 0.0;
    double far = 1.0;

    [[nodiscard]] View view(int width, int height) const;
    // tmin = 0, tmax = far.
    [[nodiscard]] Ray pixel_ray(int i, int j, int width, int height) const;
};

// The view of a pinhole camera's picture (same pixels as its primary rays).
[[nodiscard]] View camera_view(const scene::PinholeCamera& camera, double near, double far);

}  // namespace rc5d::raster
