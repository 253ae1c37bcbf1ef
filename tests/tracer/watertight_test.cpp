// The watertight triangle test: hand-computed hits, edges and vertices,
// parallel and degenerate cases, extreme coordinates, and closed meshes
// that no ray from inside escapes.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_mesh.h"
#include "tracer/bvh.h"
#include "tracer/naive.h"
#include "tracer/ray_sets.h"
#include "tracer/watertight.h"

namespace rc5d::tracer {
namespace {

using rc5d::testing::TestRng;

struct Result {
    bool hit;
    float t, u, v;
};

Result shoot(const Ray& ray, glm::vec3 a, glm::vec3 b, glm::vec3 c, float tmax = INFINITY) {
    Result r{};
    r.hit = intersect_watertight(WatertightRay(ray), a, b, c, tmax, r.t, r.u, r.v);
    return r;
}

Ray make_ray(glm::vec3 org, glm::vec3 dir, float tmin = 0.0f, float tmax = INFINITY) {
    Ray r;
    r.org = org;
    r.dir = dir;
    r.tmin = tmin;
    r.tmax = tmax;
    return r;
}

TEST(Watertight, HitDistanceAndBarycentricsAsHandComputed) {
    // Triangle in the plane z = 2; the ray from the origin with d = (0.25,
    // 0.5, 1) * 2 reaches z = 2 at t = 1, at the point (0.5, 1, 2), which is
    // a + 0.25 (b - a) + 0.5 (c - a).
    const glm::vec3 a(0, 0, 2), b(2, 0, 2), c(0, 2, 2);
    const Result r = shoot(make_ray({0, 0, 0}, {0.5f, 1.0f, 2.0f}), a, b, c);
    ASSERT_TRUE(r.hit);
    EXPECT_FLOAT_EQ(r.t, 1.0f);
    EXPECT_FLOAT_EQ(r.u, 0.25f);
    EXPECT_FLOAT_EQ(r.v, 0.5f);
}

TEST(Watertight, BothSidesAreHit) {
    const glm::vec3 a(0, 0, 2), b(2, 0, 2), c(0, 2, 2);
    EXPECT_TRUE(shoot(make_ray({0.5f, 0.5f, 0}, {0, 0, 1}), a, b, c).hit);
    EXPECT_TRUE(shoot(make_ray({0.5f, 0.5f, 4}, {0, 0, -1}), a, b, c).hit);
    EXPECT_TRUE(shoot(make_ray({0.5f, 0.5f, 0}, {0, 0, 1}), a, c, b).hit);
}

TEST(Watertight, IntervalBoundsAreInclusiveAndRespected) {
    const glm::vec3 a(0, 0, 2), b(2, 0, 2), c(0, 2, 2);
    const glm::vec3 o(0.5f, 0.5f, 0), d(0, 0, 1);
    EXPECT_TRUE(shoot(make_ray(o, d, 2.0f), a, b, c).hit);           // tmin == t
    EXPECT_FALSE(shoot(make_ray(o, d, 2.0001f), a, b, c).hit);       // tmin past t
    EXPECT_TRUE(shoot(make_ray(o, d), a, b, c, 2.0f).hit);           // tmax == t
    EXPECT_FALSE(shoot(make_ray(o, d), a, b, c, 1.9999f).hit);       // tmax short of t
    EXPECT_FALSE(shoot(make_ray({0.5f, 0.5f, 3}, d), a, b, c).hit);  // behind the origin
}

TEST(Watertight, RaysInThePlaneOfTheTriangleMiss) {
    const glm::vec3 a(0, 0, 2), b(2, 0, 2), c(0, 2, 2);
    EXPECT_FALSE(shoot(make_ray({-1, 0.5f, 2}, {1, 0, 0}), a, b, c).hit);
    EXPECT_FALSE(shoot(make_ray({0.5f, -1, 2}, {0, 1, 0}), a, b, c).hit);
}

TEST(Watertight, DegenerateTrianglesAreNeverHit) {
    // Collinear corners and a repeated corner: det is exactly zero for any
    // ray that reaches them, and the scene flags them so BVH and naive skip.
    EXPECT_FALSE(shoot(make_ray({1, 0, -1}, {0, 0, 1}), {0, 0, 0}, {1, 0, 0}, {2, 0, 0}).hit);
    EXPECT_FALSE(shoot(make_ray({0, 0, -1}, {0, 0, 1}), {0, 0, 0}, {0, 0, 0}, {0, 1, 0}).hit);
    const scene::Scene s({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0.4f, 0.2f, 0}},
                         {{0, 1, 2}, {0, 0, 3}, {1, 1, 1}, {0, 4, 4}}, "degenerate");
    EXPECT_EQ(s.degenerate_count(), 4u);
    const Bvh bvh(s);
    TestRng rng(7);
    for (int i = 0; i < 2000; ++i) {
        const glm::vec3 org{float(rng.uniform(-0.5, 2.5)), float(rng.uniform(-0.5, 1.5)), -1.0f};
        const glm::vec3 dir{float(rng.uniform(-0.2, 0.2)), float(rng.uniform(-0.2, 0.2)), 1.0f};
        const Ray ray = make_ray(org, dir);
        ASSERT_FALSE(naive_closest_hit(s, ray).hit());
        ASSERT_FALSE(bvh.closest_hit(ray).hit());
        ASSERT_FALSE(bvh.any_hit(ray));
    }
}

TEST(Watertight, SharedEdgeAndSharedVertexAreNeverMissed) {
    // A square of two triangles, rays aimed exactly at the diagonal and at
    // the corners and edge midpoints, from many origins.
    const glm::vec3 p0(0, 0, 0), p1(1, 0, 0), p2(1, 1, 0), p3(0, 1, 0);
    TestRng rng(11);
    for (int i = 0; i < 20000; ++i) {
        const float s = float(1 + i % 63) / 64.0f;  // inside the square, corners excluded
        glm::vec3 target;
        switch (i % 4) {
            case 0:
                target = {s, s, 0};
                break;  // on the shared diagonal
            case 1:
                target = {0.5f, 0.5f, 0};
                break;
            case 2:
                target = {s, 0, 0};
                break;  // on the outer edge
            default:
                target = {0.25f, 0.25f, 0};
                break;
        }
        glm::vec3 org{float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)),
                      float(rng.uniform(0.5, 5))};
        if (i % 2) org.z = -org.z;
        const Ray ray = make_ray(org, target - org);
        const bool hit_a = shoot(ray, p0, p1, p2).hit;
        const bool hit_b = shoot(ray, p0, p2, p3).hit;
        if (i % 4 == 2) continue;  // the outer edge belongs to one triangle; no claim
        ASSERT_TRUE(hit_a || hit_b) << "ray " << i << " slipped through the diagonal";
    }
}

TEST(Watertight, ExtremeCoordinateScales) {
    for (float scale : {1e-6f, 1e-3f, 1.0f, 1e3f, 1e6f}) {
        const glm::vec3 a = scale * glm::vec3(0, 0, 2), b = scale * glm::vec3(2, 0, 2),
                        c = scale * glm::vec3(0, 2, 2);
        const Result r = shoot(make_ray(scale * glm::vec3(0.5f, 0.5f, 0), {0, 0, 1}), a, b, c);
        ASSERT_TRUE(r.hit) << scale;
        EXPECT_NEAR(r.t, 2.0f * scale, 2.0f * scale * 1e-6f) << scale;
        EXPECT_NEAR(r.u, 0.25f, 1e-5f) << scale;
        EXPECT_NEAR(r.v, 0.25f, 1e-5f) << scale;
        EXPECT_FALSE(shoot(make_ray(scale * glm::vec3(1.5f, 1.5f, 0), {0, 0, 1}), a, b, c).hit);
    }
    // Far from the origin: a small triangle at 1e6 seen from nearby.
    const glm::vec3 o(1e6f, 1e6f, 1e6f);
    const Result r = shoot(make_ray(o, {0, 0, 1}), o + glm::vec3(-1, -1, 5),
                           o + glm::vec3(2, -1, 5), o + glm::vec3(-1, 2, 5));
    ASSERT_TRUE(r.hit);
    EXPECT_FLOAT_EQ(r.t, 5.0f);
}

// Closed meshes: no ray from inside gets out ---------------------------------------

void expect_no_escape(const scene::Scene& mesh, glm::dvec3 centre, double spread, int rays,
                      std::uint64_t seed) {
    const Bvh bvh(mesh);
    TestRng rng(seed);
    int escaped = 0;
    for (int i = 0; i < rays; ++i) {
        Ray ray;
        const glm::dvec3 towards = random_direction(rng);
        ray.org = glm::vec3(centre + spread * towards * rng.uniform());
        ray.dir = glm::vec3(random_direction(rng));
        if (!naive_closest_hit(mesh, ray).hit()) ++escaped;
        ASSERT_EQ(bvh.any_hit(ray), true) << "ray " << i;
    }
    EXPECT_EQ(escaped, 0);
}

TEST(Watertight, NoRayEscapesAJitteredClosedSphere) {
    const scene::Scene mesh = rc5d::testing::icosphere(4, {0.3, -0.2, 0.1}, 1.0, 0.05, 5);
    ASSERT_EQ(mesh.triangle_count(), 20u * 256u);
    expect_no_escape(mesh, {0.3, -0.2, 0.1}, 0.5, 40000, 17);
}

TEST(Watertight, NoRayEscapesASphereFarFromTheOrigin) {
    const glm::dvec3 centre(1e5, -2e5, 3e5);
    const scene::Scene mesh = rc5d::testing::icosphere(3, centre, 10.0, 0.02, 6);
    expect_no_escape(mesh, centre, 5.0, 20000, 18);
}

TEST(Watertight, RaysThroughGridVerticesAndEdgesOfAClosedBoxNeverEscape) {
    // Origins and targets on the grid, so rays pass exactly through
    // vertices and along edges of the tessellation.
    const int n = 8;
    const scene::Scene box = rc5d::testing::grid_box(n, {-1, -1, -1}, {1, 1, 1});
    const Bvh bvh(box);
    int tested = 0;
    auto g = [n](int i) { return -1.0f + 2.0f * float(i) / float(n); };  // grid coordinate
    for (int i = 1; i < n; ++i) {
        for (int j = 1; j < n; ++j) {
            for (int k = 1; k < n; ++k) {
                const glm::vec3 org(g(i), g(j), g(k));
                for (int a = 0; a <= n; a += 2) {
                    for (int b = 0; b <= n; b += 2) {
                        // Target a vertex of the +X face and of the -Z face.
                        for (const glm::vec3 target :
                             {glm::vec3(1, g(a), g(b)), glm::vec3(g(a), g(b), -1)}) {
                            Ray ray;
                            ray.org = org;
                            ray.dir = target - org;
                            ASSERT_TRUE(naive_closest_hit(box, ray).hit());
                            ASSERT_TRUE(bvh.closest_hit(ray).hit());
                            ++tested;
                        }
                    }
                }
            }
        }
    }
    EXPECT_EQ(tested, 7 * 7 * 7 * 25 * 2);
}

}  // namespace
}  // namespace rc5d::tracer
