// How a pixel on which SoftRenderer and an OpenGL backend disagree is
// classified (a depth tie, an edge pixel, or a defect), computed in double
// from the scene and the view's matrix, independently of any renderer:
// the GL differential test's rules, shared with the visibility backend
// test (tests/visibility/backend_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "common/ray_space.h"
#include "pixel_check.h"
#include "raster/renderer.h"
#include "raster/view.h"
#include "scene/scene.h"

namespace rc5d::testing {

// The unit roundoff of float.
inline constexpr double kFloatEps = 0x1p-24;

// Section: what rounding each backend's depth can carry.
//
// Depth below is reversed, r = (w - z) / 2w: 1 at the near plane, 0 at the
// far one, larger is nearer (SoftRenderer's depth, and GlDepth::k32f's
// window depth). For one triangle at one pixel centre, computed in double
// from the scene and the view's matrix, independently of any renderer.
struct TriangleAtPixel {
    double r = NAN;         // the exact reversed depth of the triangle's plane there
    double snap = 0.0;      // how far, in pixels, a corner may move: snapping, float positions
    double float_r = 0.0;   // the rounding bound of r with float clip coordinates (soft, 32f)
    double float_24 = 0.0;  // the same for the classic window depth, 24-bit buffer (k24)
};

class DepthModel {
public:
    DepthModel(const scene::Scene& scene, const raster::View& view)
        : scene_(scene), view_(view), inverse_(glm::inverse(view.world_to_clip)) {
        const glm::dmat4& m = view.world_to_clip;  // m[column][row]
        for (int c = 0; c < 4; ++c) {
            rows_[0][c] = m[c][0];
            rows_[1][c] = m[c][1];
            rows_[2][c] = m[c][2];
            rows_[3][c] = m[c][3];
            rows_[4][c] = 0.5 * (m[c][3] - m[c][2]);  // e: the reversed depth's numerator
        }
    }

    // Row `r` (x, y, z, w, e) at p, and the sum of its terms' magnitudes.
    [[nodiscard]] double row(int r, const glm::dvec3& p) const {
        return rows_[r][0] * p.x + rows_[r][1] * p.y + rows_[r][2] * p.z + rows_[r][3];
    }
    [[nodiscard]] double magnitude(int r, const glm::dvec3& p) const {
        return std::abs(rows_[r][0] * p.x) + std::abs(rows_[r][1] * p.y) +
               std::abs(rows_[r][2] * p.z) + std::abs(rows_[r][3]);
    }

    // The point of triangle `id`'s plane that the line of sight through
    // window position (px, py) (pixels, rows down) meets; nothing when it
    // runs parallel to the plane.
    [[nodiscard]] std::optional<glm::dvec3> point(std::uint32_t id, double px, double py) const {
        const double x = 2.0 * px / view_.width - 1.0;
        const double y = 1.0 - 2.0 * py / view_.height;
        const glm::dvec3 a = unproject(x, y, -1.0), b = unproject(x, y, 1.0);
        const auto v = scene_.vertices(id);
        const glm::dvec3 p0(v[0]), n = glm::cross(glm::dvec3(v[1]) - p0, glm::dvec3(v[2]) - p0);
        const double denominator = glm::dot(n, b - a);
        if (denominator == 0.0) return std::nullopt;
        return a + glm::dot(n, p0 - a) / denominator * (b - a);
    }
    [[nodiscard]] double reversed_depth(std::uint32_t id, double px, double py) const {
        const auto p = point(id, px, py);
        return p ? row(4, *p) / row(3, *p) : NAN;
    }

    // Everything classify() needs about triangle `id` at pixel (i, j).
    //
    // The bounds, with u = 2^-24 (float's unit roundoff):
    // - Clip coordinates: each row is the double matrix rounded to float, then
    //   three products and three sums in float, so a corner's row value is
    //   off by at most 8u times the sum of its terms' magnitudes (S). A
    //   corner's r = e / w is then off by 8u (S_e + |r| S_w) / w + u |r|, its
    //   classic window depth (z / w + 1) / 2 by 8u (S_z + |z / w| S_w) / 2w
    //   + u. Interpolation between the corners with weights in [0, 1] keeps
    //   the largest corner's error. Corners that clipping replaces (behind
    //   the eye, or nearer than half the near plane, where SoftRenderer
    //   clips) are replaced by points on the near plane, whose clip
    //   coordinates come from the corners' own: 16u (max S_e + 2 max S_w) /
    //   w_near there.
    // - Snapping: both backends snap corners to 1/256 pixel, rounding to
    //   nearest, so a snapped corner lies within sqrt(2)/512 pixel (plus
    //   its float position error, (W/2) 8u (S_x + |x/w| S_w) / w and the
    //   same in y) of the exact one; the plane through the snapped corners
    //   at a covered pixel centre is the exact plane at a point displaced by
    //   at most that (barycentric weights in [0, 1]): |grad r| times it.
    // - Plane set-up and evaluation in float: the value at the pixel is a
    //   sum of an origin value and two steps, each rounded (4u (R + |grad
    //   r| L), R the corners' largest |r|, L the triangle's extent in
    //   pixels); llvmpipe forms the gradient in float from the corners'
    //   differences over twice the area A, which for a sliver multiplies
    //   the corners' rounding by L^2 / A: 16u R L^2 / A.
    // - A 24-bit buffer rounds the classic window depth to 2^-24.
    [[nodiscard]] TriangleAtPixel at(std::uint32_t id, int i, int j) const {
        TriangleAtPixel t;
        const double px = i + 0.5, py = j + 0.5;
        t.r = reversed_depth(id, px, py);
        // A triangle edge-on to the line of sight (its plane parallel to
        // it: an area-sample's direction along a wall) has no depth there,
        // but its snap bound still counts: it projects to a segment, every
        // pixel it covers lies on its edges.
        const bool edge_on = !std::isfinite(t.r);
        double gradient = 0.0;
        if (!edge_on) {
            const double gx =
                (reversed_depth(id, px + 1.0, py) - reversed_depth(id, px - 1.0, py)) / 2;
            const double gy =
                (reversed_depth(id, px, py + 1.0) - reversed_depth(id, px, py - 1.0)) / 2;
            gradient = std::hypot(gx, gy);
        }

        const auto v = scene_.vertices(id);
        double vertex_r = 0.0, vertex_24 = 0.0, position = 0.0, big_r = 0.0;
        double max_s[5] = {};
        bool clipped = false;
        glm::dvec2 window[3];
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 p(v[std::size_t(k)]);
            double s[5];
            for (int r = 0; r < 5; ++r) {
                s[r] = magnitude(r, p);
                max_s[r] = std::max(max_s[r], s[r]);
            }
            const double w = row(3, p), e = row(4, p), z = row(2, p);
            if (!(w > 0.0) || e > 2.0 * w) {
                clipped = true;
                continue;
            }
            const double r = e / w;
            big_r = std::max(big_r, std::abs(r));
            vertex_r = std::max(vertex_r, 8 * kFloatEps * (s[4] + std::abs(r) * s[3]) / w +
                                              kFloatEps * std::abs(r));
            vertex_24 = std::max(
                vertex_24, 8 * kFloatEps * (s[2] + std::abs(z / w) * s[3]) / (2 * w) + kFloatEps);
            const double x = row(0, p) / w, y = row(1, p) / w;
            position = std::max(
                {position, view_.width / 2.0 * 8 * kFloatEps * (s[0] + std::abs(x) * s[3]) / w,
                 view_.height / 2.0 * 8 * kFloatEps * (s[1] + std::abs(y) * s[3]) / w});
            window[k] = {(x + 1) / 2 * view_.width, (1 - y) / 2 * view_.height};
        }
        double extent = view_.width + view_.height, area = 0.0;
        if (clipped) {
            // w at the near plane along this pixel's line of sight.
            const double x = 2.0 * px / view_.width - 1.0;
            const double y = 1.0 - 2.0 * py / view_.height;
            const double w_near = row(3, unproject(x, y, -1.0));
            const double near = 16 * kFloatEps * (max_s[4] + 2 * max_s[3]) / w_near;
            vertex_r = std::max(vertex_r, near + kFloatEps);
            vertex_24 = std::max(vertex_24, near + kFloatEps);
            big_r = std::max(big_r, 1.0);
        } else {
            const glm::dvec2 e1 = window[1] - window[0], e2 = window[2] - window[0];
            area = std::abs(e1.x * e2.y - e1.y * e2.x);
            extent = std::min(extent, std::max({glm::length(e1), glm::length(e2),
                                                glm::length(window[2] - window[1])}));
        }
        t.snap = std::sqrt(2.0) / 512 + position;
        if (edge_on) return t;
        const double evaluation = 4 * kFloatEps * (big_r + gradient * extent);
        const double sliver = area > 0.0 ? 16 * kFloatEps * big_r * extent * extent / area : 0.0;
        t.float_r = vertex_r + gradient * t.snap + evaluation + sliver;
        t.float_24 = vertex_24 + gradient * t.snap + evaluation + sliver + kFloatEps;
        return t;
    }

private:
    [[nodiscard]] glm::dvec3 unproject(double x, double y, double z) const {
        const glm::dvec4 p = inverse_ * glm::dvec4(x, y, z, 1.0);
        return glm::dvec3(p) / p.w;
    }

    const scene::Scene& scene_;
    raster::View view_;
    glm::dmat4 inverse_;
    double rows_[5][4] = {};
};

// Section: the classes.
//
// At a pixel where the soft id `a` and the GL id `b` differ (either may be
// kNoItem), in this order:
// - edge: the pixel centre lies within 1/256 pixel plus the float position
//   error (TriangleAtPixel::snap's part beyond snapping) of an edge of `a`
//   or of `b`, as the view projects it in double. Snapping moves each
//   corner by at most sqrt(2)/512 < 1/256 pixel, so whether the triangle
//   covers that centre is decided by the snapped corners' rounding and the
//   fill rule: on an edge the two share, either may take it; on a
//   silhouette, the one in front may or may not.
// - tie: both backends drew something, and the backend whose choice the
//   exact depths contradict (the one that showed the farther triangle, or
//   on exactly equal depth the larger id) got it within its own rounding:
//   the exact difference is at most that backend's bound for the two
//   triangles together (TriangleAtPixel: float_r for soft and 32f,
//   float_24 for 24). Counted apart as coplanar where the exact depths are
//   equal to 1e-12 relative (overlapping coplanar faces). Or the triangle that backend did not show
//   lies within its bound of the near plane (r = 1) or the far plane (r = 0), where clipping
//   decides whether it is drawn at all; a backend that drew nothing is judged this way.
// - defect: any other: one backend's triangle is nearer by more than the
//   rounding of the backend that showed the other (or it drew nothing
//   where a triangle lies well inside the view's volume, away from its
//   edges).
enum class PixelClass { kEqual, kTie, kEdge, kDefect };

inline constexpr double kEdgePixels = 1.0 / 256.0;

struct Judgement {
    PixelClass kind = PixelClass::kEqual;
    std::string detail;     // for defects
    bool coplanar = false;  // a tie whose exact depths are equal (to 1e-12 relative)
};

inline Judgement classify(const DepthModel& model, const rc5d::testing::PixelCheck& edges,
                          raster::GlDepth depth, std::uint32_t a, std::uint32_t b, int i, int j) {
    if (a == b) return {};
    std::optional<TriangleAtPixel> ta, tb;
    if (a != kNoItem) ta = model.at(a, i, j);
    if (b != kNoItem) tb = model.at(b, i, j);
    if (ta && edges.edge_distance(a, i, j) <= kEdgePixels + (ta->snap - std::sqrt(2.0) / 512)) {
        return {PixelClass::kEdge, {}};
    }
    if (tb && edges.edge_distance(b, i, j) <= kEdgePixels + (tb->snap - std::sqrt(2.0) / 512)) {
        return {PixelClass::kEdge, {}};
    }
    auto bound = [&](const TriangleAtPixel& t, bool gl) {
        return gl && depth == raster::GlDepth::k24 ? t.float_24 : t.float_r;
    };
    // The backend that was wrong (gl or soft), the triangle it should have
    // shown and the one it showed (if any).
    bool wrong_is_gl;
    const TriangleAtPixel* missed;
    const TriangleAtPixel* shown;
    if (ta && tb) {
        const bool soft_right = ta->r > tb->r || (ta->r == tb->r && a < b);
        wrong_is_gl = soft_right;
        missed = soft_right ? &*ta : &*tb;
        shown = soft_right ? &*tb : &*ta;
        const double difference = missed->r - shown->r;
        if (difference <= bound(*missed, wrong_is_gl) + bound(*shown, wrong_is_gl)) {
            // Exactly coplanar (to double's rounding): which of the two a
            // float renderer shows is up to its rounding alone.
            const double scale = std::max(std::abs(missed->r), std::abs(shown->r));
            if (difference <= 1e-12 * scale) return {PixelClass::kTie, {}, true};
            return {PixelClass::kTie, {}};
        }
    } else {
        wrong_is_gl = ta.has_value();  // GL drew nothing where soft drew a
        missed = ta ? &*ta : &*tb;
        shown = nullptr;
    }
    const double e = bound(*missed, wrong_is_gl);
    if (std::abs(missed->r - 1.0) <= e || std::abs(missed->r) <= e) return {PixelClass::kTie, {}};
    char text[256];
    std::snprintf(text, sizeof text,
                  "pixel %d,%d: soft %u (r %.9g, bound %.3g) vs gl %u (r %.9g, bound %.3g)", i, j,
                  a, ta ? ta->r : NAN, ta ? bound(*ta, false) : NAN, b, tb ? tb->r : NAN,
                  tb ? bound(*tb, true) : NAN);
    return {PixelClass::kDefect, text};
}

}  // namespace rc5d::testing
