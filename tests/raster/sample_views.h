// Views for the raster tests: pinhole views from a scene's real viewpoints,
// and point-samples and area-samples of random 5D cells (DESIGN.md,
// Samples), with the rays each pixel stands for.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "raster/view.h"
#include "scene/camera.h"
#include "scene/scene.h"
#include "scene/views.h"
#include "test_support.h"

namespace rc5d::testing {

struct TestView {
    std::string name;
    raster::View view;
    std::function<Ray(int, int)> pixel_ray;  // the ray each pixel stands for
};

inline double scene_diagonal(const scene::Scene& s) {
    return glm::length(glm::dvec3(s.bounds().extent()));
}

inline TestView camera_test_view(const scene::Scene& s, const scene::Viewpoint& vp, int w, int h,
                                 const std::string& name) {
    const scene::PinholeCamera camera(vp, w, h);
    const double diagonal = scene_diagonal(s);
    TestView t;
    t.name = name;
    t.view = raster::camera_view(camera, 1e-3 * diagonal, 3.0 * diagonal);
    t.pixel_ray = [camera](int i, int j) { return camera.ray(i, j); };
    return t;
}

// A random cell: the root box (scene bounds grown by 1e-3) and [-1, 1]^2,
// halved `splits` times along random dimensions.
struct RandomCell {
    glm::dvec3 lo, hi;
    int face;
    double u0, u1, v0, v1;
};

inline RandomCell random_cell(const scene::Scene& s, TestRng& rng, int splits) {
    RandomCell c;
    const glm::dvec3 margin = 1e-3 * glm::dvec3(s.bounds().extent()) + 1e-6;
    c.lo = glm::dvec3(s.bounds().lo) - margin;
    c.hi = glm::dvec3(s.bounds().hi) + margin;
    c.face = int(rng.below(6));
    c.u0 = c.v0 = -1.0;
    c.u1 = c.v1 = 1.0;
    for (int k = 0; k < splits; ++k) {
        const std::uint32_t dim = rng.below(5);
        const bool upper = rng.below(2) == 1;
        auto halve = [&](double& lo, double& hi) {
            const double mid = 0.5 * (lo + hi);
            (upper ? lo : hi) = mid;
        };
        if (dim < 3) {
            halve(c.lo[int(dim)], c.hi[int(dim)]);
        } else if (dim == 3) {
            halve(c.u0, c.u1);
        } else {
            halve(c.v0, c.v1);
        }
    }
    return c;
}

// The exit faces of a cell (DESIGN.md, Candidate sets): (normal axis, high side).
inline std::vector<std::pair<int, bool>> exit_faces(const RandomCell& c) {
    const DirectionFace f{c.face};
    std::vector<std::pair<int, bool>> faces = {{f.axis(), f.sign() > 0}};
    if (c.u1 > 0) faces.push_back({f.u_axis(), true});
    if (c.u0 < 0) faces.push_back({f.u_axis(), false});
    if (c.v1 > 0) faces.push_back({f.v_axis(), true});
    if (c.v0 < 0) faces.push_back({f.v_axis(), false});
    return faces;
}

inline TestView point_sample_test_view(const scene::Scene& s, TestRng& rng, int w, int h) {
    const RandomCell c = random_cell(s, rng, int(rng.below(8)));
    const auto faces = exit_faces(c);
    const auto [normal, high] = faces[rng.below(std::uint32_t(faces.size()))];
    raster::PointSampleView p;
    for (int k = 0; k < 3; ++k) p.origin[k] = rng.uniform(c.lo[k], c.hi[k]);
    p.origin[normal] = high ? c.hi[normal] : c.lo[normal];
    p.face = DirectionFace{c.face};
    p.u0 = c.u0;
    p.u1 = c.u1;
    p.v0 = c.v0;
    p.v1 = c.v1;
    const double diagonal = scene_diagonal(s);
    p.near = 1e-4 * diagonal;
    p.far = 3.0 * diagonal;
    TestView t;
    t.name = "point-sample face " + std::to_string(c.face) + " " + std::to_string(w) + "x" +
             std::to_string(h);
    t.view = p.view(w, h);
    t.pixel_ray = [p, w, h](int i, int j) { return p.pixel_ray(i, j, w, h); };
    return t;
}

inline TestView area_sample_test_view(const scene::Scene& s, TestRng& rng, int w, int h) {
    while (true) {
        const RandomCell c = random_cell(s, rng, int(rng.below(8)));
        const auto faces = exit_faces(c);
        const auto [normal, high] = faces[rng.below(std::uint32_t(faces.size()))];
        raster::AreaSampleView a;
        a.box_lo = c.lo;
        a.box_hi = c.hi;
        a.normal_axis = normal;
        a.high_side = high;
        a.face = DirectionFace{c.face};
        a.u = rng.uniform(c.u0, c.u1);
        a.v = rng.uniform(c.v0, c.v1);
        const glm::dvec3 d = a.face.direction(a.u, a.v);
        // The direction must leave through this face.
        if ((high ? d[normal] : -d[normal]) <= 0.0) continue;
        a.far = 1.5 * scene_diagonal(s);
        TestView t;
        t.name = "area-sample face " + std::to_string(c.face) + " normal " +
                 std::to_string(normal) + " " + std::to_string(w) + "x" + std::to_string(h);
        t.view = a.view(w, h);
        t.pixel_ray = [a, w, h](int i, int j) { return a.pixel_ray(i, j, w, h); };
        return t;
    }
}

}  // namespace rc5d::testing
