// Explaining a pixel on which two item buffers (or an item buffer and ray
// casting) disagree: its centre lies within 1/128 pixel of an edge of one
// of the two triangles involved, or their depths there differ by less than
// a stated tolerance, or one of them lies that close to the near or far
// plane (where clipping decides whether it is drawn). Computed in double from the scene and the
// view's matrix, independently of any renderer.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>

#include "raster/view.h"
#include "scene/scene.h"

namespace rc5d::testing {

inline constexpr double kEdgeTolerancePixels = 1.0 / 128.0;
// Window depth ([0, 1]): our float resolves about 6e-8 near 1 (as a 24-bit
// buffer does). It interpolates from vertices rounded to 1/256 pixel, so a
// triangle's depth may also be off by what its plane changes over a few
// 1/256 pixel; disagreements are explained within kDepthTolerance plus the
// change of either plane over kEdgeTolerancePixels. (The GL differential
// test derives tighter bounds of its own: gl_differential_test.cpp.)
inline constexpr double kDepthTolerance = 1e-5;

class PixelCheck {
public:
    PixelCheck(const scene::Scene& scene, const raster::View& view)
        : scene_(scene), view_(view), inverse_(glm::inverse(view.world_to_clip)) {}

    // Distance in pixels from the centre of pixel (i, j) to the nearest edge
    // of triangle `id` as the view projects it: to the segment where both
    // ends are in front of the eye, else to the line through the edge (whose
    // projection then passes through infinity).
    [[nodiscard]] double edge_distance(std::uint32_t id, int i, int j) const {
        const auto v = scene_.vertices(id);
        glm::dvec3 h[3];
        for (int k = 0; k < 3; ++k) h[k] = window_homogeneous(glm::dvec3(v[k]));
        const glm::dvec2 p(i + 0.5, j + 0.5);
        double best = INFINITY;
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 &a = h[k], &b = h[(k + 1) % 3];
            if (a.z > 0.0 && b.z > 0.0) {
                const glm::dvec2 a2 = glm::dvec2(a) / a.z, b2 = glm::dvec2(b) / b.z;
                const glm::dvec2 ab = b2 - a2;
                const double len2 = glm::dot(ab, ab);
                const double s =
                    len2 > 0.0 ? std::clamp(glm::dot(p - a2, ab) / len2, 0.0, 1.0) : 0.0;
                best = std::min(best, glm::length(p - (a2 + s * ab)));
                continue;
            }
            const glm::dvec3 line = glm::cross(a, b);
            const double norm = std::hypot(line.x, line.y);
            if (norm == 0.0) continue;  // the edge projects to a point
            best = std::min(best, std::abs(glm::dot(line, glm::dvec3(p, 1.0))) / norm);
        }
        return best;
    }
    [[nodiscard]] bool near_edge(std::uint32_t id, int i, int j) const {
        return edge_distance(id, i, j) <= kEdgeTolerancePixels;
    }

    // Window depth of triangle `id`'s plane where the pixel centre's line of
    // sight meets it (NaN when it runs parallel to the plane).
    [[nodiscard]] double depth(std::uint32_t id, int i, int j) const {
        return depth_at(id, i + 0.5, j + 0.5);
    }
    // How much that depth changes over kEdgeTolerancePixels in x or y.
    [[nodiscard]] double depth_change(std::uint32_t id, int i, int j) const {
        const double h = kEdgeTolerancePixels;
        const double x = i + 0.5, y = j + 0.5;
        return std::max(std::abs(depth_at(id, x + h, y) - depth_at(id, x - h, y)),
                        std::abs(depth_at(id, x, y + h) - depth_at(id, x, y - h))) /
               2.0;
    }
    [[nodiscard]] double depth_at(std::uint32_t id, double px, double py) const {
        const double x = 2.0 * px / view_.width - 1.0;
        const double y = 1.0 - 2.0 * py / view_.height;
        const glm::dvec3 a = unproject(x, y, -1.0), b = unproject(x, y, 1.0);
        const auto v = scene_.vertices(id);
        const glm::dvec3 p0(v[0]), n = glm::cross(glm::dvec3(v[1]) - p0, glm::dvec3(v[2]) - p0);
        const double denominator = glm::dot(n, b - a);
        if (denominator == 0.0) return NAN;
        const double s = glm::dot(n, p0 - a) / denominator;
        const glm::dvec4 clip = view_.world_to_clip * glm::dvec4(a + s * (b - a), 1.0);
        return 0.5 * clip.z / clip.w + 0.5;
    }

    // Whether a disagreement between `a` and `b` (either may be kNoItem) at
    // pixel (i, j) is explained; `why` says how.
    bool explained(std::uint32_t a, std::uint32_t b, int i, int j,
                   std::string* why = nullptr) const {
        auto say = [&](const char* reason) {
            if (why != nullptr) *why = reason;
            return true;
        };
        if (a != kNoItem && near_edge(a, i, j)) return say("edge");
        if (b != kNoItem && near_edge(b, i, j)) return say("edge");
        if (a != kNoItem && b != kNoItem) {
            const double da = depth(a, i, j), db = depth(b, i, j);
            const double tolerance =
                kDepthTolerance + depth_change(a, i, j) + depth_change(b, i, j);
            if (std::abs(da - db) < tolerance) return say("depth");
        }
        // Either one lies on the near or far plane there: clipping decides
        // whether it is drawn at all (and the other side, or nothing, shows
        // instead), and the clipped edge is no edge of the triangle's own.
        for (const std::uint32_t id : {a, b}) {
            if (id == kNoItem) continue;
            const double d = depth(id, i, j);
            const double tolerance = kDepthTolerance + depth_change(id, i, j);
            if (std::abs(d) < tolerance || std::abs(d - 1.0) < tolerance) return say("depth");
        }
        return false;
    }

private:
    // Window position in homogeneous form (x w, y w, w), rows down.
    [[nodiscard]] glm::dvec3 window_homogeneous(const glm::dvec3& p) const {
        const glm::dvec4 c = view_.world_to_clip * glm::dvec4(p, 1.0);
        return {(c.x + c.w) * 0.5 * view_.width, (c.w - c.y) * 0.5 * view_.height, c.w};
    }
    [[nodiscard]] glm::dvec3 unproject(double x, double y, double z) const {
        const glm::dvec4 p = inverse_ * glm::dvec4(x, y, z, 1.0);
        return glm::dvec3(p) / p.w;
    }

    const scene::Scene& scene_;
    raster::View view_;
    glm::dmat4 inverse_;
};

}  // namespace rc5d::testing
