// Explaining a sample's pixel where it and ray casting (or two renders)
// disagree, shared by the sample and candidate-set tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "../raster/pixel_check.h"
#include "raster/view.h"
#include "scene/scene.h"

namespace rc5d::visibility::testing {

// Explaining a pixel on which a sample and ray casting (or two renders)
// disagree, in the sample's own terms: its centre lies within 1/128 pixel of
// an edge of either triangle (pixel_check.h), or the two triangles' planes
// meet the pixel's line at the same distance up to the float rounding of the
// vertex transform and the tilt of either plane over 1/128 pixel (a tie:
// coplanar overlapping triangles, which the z-buffer's smaller-id rule and
// the ray's float t break differently), or one of them meets it that close
// to the near or far plane (clipping decides), or runs along it (edge-on).
// Distances are measured along the line, not in window depth: a
// point-sample's near plane is so close that its window depth puts the
// whole scene within 1e-5 of 1, where pixel_check.h's depth tolerance would
// explain anything.
struct PixelLine {
    glm::dvec3 o, d;
};

// The line of sight through window position (x, y) (pixel centres at +0.5),
// as the views define their pixels' rays, in double.
inline PixelLine pixel_line(const raster::PointSampleView& v, int w, int h, double x, double y) {
    return {v.origin, v.face.direction(v.u0 + x * (v.u1 - v.u0) / w, v.v0 + y * (v.v1 - v.v0) / h)};
}
inline PixelLine pixel_line(const raster::AreaSampleView& v, int w, int h, double x, double y) {
    const int n = v.normal_axis, p = (n + 1) % 3, q = (n + 2) % 3;
    glm::dvec3 o(0.0);
    o[n] = v.high_side ? v.box_hi[n] : v.box_lo[n];
    o[p] = v.box_lo[p] + x / w * (v.box_hi[p] - v.box_lo[p]);
    o[q] = v.box_lo[q] + y / h * (v.box_hi[q] - v.box_lo[q]);
    return {o, v.face.direction(v.u, v.v)};
}
inline double near_of(const raster::PointSampleView& v) { return v.near; }
inline double near_of(const raster::AreaSampleView&) { return 0.0; }

class SampleCheck {
public:
    template <typename SampleView>
    SampleCheck(const scene::Scene& s, const SampleView& view, int width, int height)
        : scene_(s),
          pixels_(s, view.view(width, height)),
          line_([view, width, height](double x, double y) {
              return pixel_line(view, width, height, x, y);
          }),
          near_(near_of(view)),
          far_(view.far) {
        const glm::dvec3 lo(s.bounds().lo), hi(s.bounds().hi);
        magnitude_ = std::max({glm::length(lo), glm::length(hi), glm::length(line_(0, 0).o)});
    }

    bool explained(std::uint32_t a, std::uint32_t b, int i, int j, std::string* why) const {
        const auto say = [&](const char* reason) {
            *why = reason;
            return true;
        };
        if (a != kNoItem && pixels_.near_edge(a, i, j)) return say("edge");
        if (b != kNoItem && pixels_.near_edge(b, i, j)) return say("edge");
        const double x = i + 0.5, y = j + 0.5;
        const auto slack = [&](std::uint32_t id, double t) {
            // Float transform of corners and origin, and the plane's tilt.
            double s = 0x1p-20 * (magnitude_ + std::abs(t));
            const double h = rc5d::testing::kEdgeTolerancePixels;
            for (const auto& [dx, dy] : {std::pair{h, 0.0}, {-h, 0.0}, {0.0, h}, {0.0, -h}}) {
                s = std::max(s, 0x1p-20 * (magnitude_ + std::abs(t)) +
                                    std::abs(plane_t(id, x + dx, y + dy) - t));
            }
            return s;
        };
        for (const std::uint32_t id : {a, b}) {
            if (id == kNoItem) continue;
            const double t = plane_t(id, x, y);
            if (!std::isfinite(t)) return say("edge-on");
            const double tolerance = slack(id, t);
            if (std::abs(t - near_) <= tolerance || std::abs(t - far_) <= tolerance) {
                return say("near or far plane");
            }
        }
        if (a == kNoItem || b == kNoItem) return false;
        const double ta = plane_t(a, x, y), tb = plane_t(b, x, y);
        if (std::abs(ta - tb) <= slack(a, ta) + slack(b, tb)) return say("tie");
        return false;
    }

private:
    // Where the line through (x, y) meets the plane of triangle `id`
    // (infinite when it runs along it).
    [[nodiscard]] double plane_t(std::uint32_t id, double x, double y) const {
        const PixelLine line = line_(x, y);
        const auto v = scene_.vertices(id);
        const glm::dvec3 p0(v[0]);
        const glm::dvec3 n = glm::cross(glm::dvec3(v[1]) - p0, glm::dvec3(v[2]) - p0);
        const double along = glm::dot(n, line.d);
        if (std::abs(along) <= 1e-9 * glm::length(n) * glm::length(line.d)) return INFINITY;
        return glm::dot(n, p0 - line.o) / along;
    }

    const scene::Scene& scene_;
    rc5d::testing::PixelCheck pixels_;
    std::function<PixelLine(double, double)> line_;
    double near_, far_, magnitude_ = 0.0;
};

}  // namespace rc5d::visibility::testing
