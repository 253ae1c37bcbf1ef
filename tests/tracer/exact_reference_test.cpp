// The exact reference (tracer/nearest_hit.h) on the rays that used to split
// it: rays built to lie in a triangle's plane, and within an ulp of it, on
// real scenes. The naive loop and the BVH must name the same triangle at the
// same t on every one of them; edge-on "hits" are refused by the triangle
// test, and hits seen at a real angle are not.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>
#include <numeric>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "tracer/bvh.h"
#include "tracer/naive.h"
#include "tracer/nearest_hit.h"
#include "tracer/ray_sets.h"
#include "tracer/watertight.h"

namespace rc5d::tracer {
namespace {

using rc5d::testing::TestRng;

glm::vec3 nudge(glm::vec3 p, int axis, int ulps) {
    for (int k = 0; k < std::abs(ulps); ++k) {
        p[axis] = std::nextafter(p[axis], ulps > 0 ? INFINITY : -INFINITY);
    }
    return p;
}

// Rays in the plane of random non-degenerate triangles of `scene`: from a
// point of the plane beside the triangle towards a point inside it, on an
// edge or at a corner; then the same with the origin moved by one or two
// ulps in each coordinate, so that some rays lie a hair off the plane.
std::vector<Ray> in_plane_rays(const scene::Scene& scene, std::size_t triangles, TestRng& rng) {
    std::vector<Ray> rays;
    for (std::size_t n = 0; n < triangles; ++n) {
        const std::uint32_t id = rng.below(scene.triangle_count());
        if (scene.is_degenerate(id)) continue;
        const auto v = scene.vertices(id);
        const glm::dvec3 a(v[0]), b(v[1]), c(v[2]);
        // The target: inside, on edge ab, or at corner c.
        const double s = rng.uniform(), t = rng.uniform() * (1.0 - s);
        const glm::dvec3 targets[] = {a + s * (b - a) + t * (c - a), a + s * (b - a), c};
        // The origin: in the plane, outside the triangle, up to 3 sizes away.
        const double p = rng.uniform(-3.0, 4.0), q = rng.uniform(-3.0, -0.5);
        const glm::dvec3 origin = a + p * (b - a) + q * (c - a);
        for (const glm::dvec3& target : targets) {
            Ray ray;
            ray.org = glm::vec3(origin);
            ray.dir = glm::vec3(target - origin);
            if (ray.dir == glm::vec3(0.0f)) continue;
            rays.push_back(ray);
            for (int axis = 0; axis < 3; ++axis) {
                for (int ulps : {-2, -1, 1, 2}) {
                    Ray r = ray;
                    r.org = nudge(r.org, axis, ulps);
                    rays.push_back(r);
                }
            }
        }
    }
    return rays;
}

struct Case {
    std::string name;
    scene::Scene scene;
};

std::vector<Case> scenes_for_in_plane_rays() {
    std::vector<Case> cases;
    cases.push_back({"rooms", scene::generate_rooms({}).scene});
    for (const char* name : {"stanford-bunny.obj", "teapot.obj", "oa_dm1.obj"}) {
        if (const auto path = rc5d::testing::shared_scene(name)) {
            cases.push_back({name, scene::load_obj(*path)});
        } else {
            std::printf("(shared scene %s not found: in-plane rays on rooms only)\n", name);
        }
    }
    return cases;
}

TEST(ExactReference, NaiveAndBvhAgreeOnRaysInAndNearTrianglePlanes) {
    TestRng rng(11);
    for (const Case& c : scenes_for_in_plane_rays()) {
        SCOPED_TRACE(c.name);
        const Bvh bvh(c.scene);
        // About 10^8 triangle tests of brute force per scene (13 rays for
        // each of 3 targets per triangle picked).
        const std::size_t picked = std::clamp<std::size_t>(
            std::size_t(1e8 / 39.0 / double(c.scene.triangle_count())), 50, 1000);
        const std::vector<Ray> rays = in_plane_rays(c.scene, picked, rng);
        ASSERT_GT(rays.size(), 1500u);
        std::atomic<int> mismatches{0};
        std::atomic<std::size_t> hits{0};
        std::mutex report;
        tbb::parallel_for(std::size_t{0}, rays.size(), [&](std::size_t i) {
            const Hit truth = naive_closest_hit(c.scene, rays[i]);
            const Hit got = bvh.closest_hit(rays[i]);
            hits += truth.hit();
            const bool same = got.id == truth.id &&
                              (!truth.hit() || std::memcmp(&got.t, &truth.t, sizeof(float)) == 0);
            if (!same && mismatches++ < 5) {
                std::lock_guard lock(report);
                ADD_FAILURE() << "ray " << i << ": bvh " << got.id << " at " << got.t << ", naive "
                              << truth.id << " at " << truth.t;
            }
        });
        EXPECT_EQ(mismatches.load(), 0);
        // Rays aimed into a mesh mostly hit a neighbour of their triangle.
        EXPECT_GT(hits, rays.size() / 10);
    }
}

// A soup of randomly oriented triangles at many scales, none axis aligned.
scene::Scene random_soup(std::size_t count, TestRng& rng) {
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;
    for (std::size_t n = 0; n < count; ++n) {
        const double scale = std::ldexp(1.0, int(rng.below(8)) - 4);
        const glm::dvec3 centre(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
        for (int k = 0; k < 3; ++k) {
            positions.emplace_back(centre + scale * glm::dvec3(rng.uniform(-1, 1),
                                                               rng.uniform(-1, 1),
                                                               rng.uniform(-1, 1)));
        }
        const auto first = std::uint32_t(3 * n);
        triangles.push_back({first, first + 1, first + 2});
    }
    return scene::Scene(std::move(positions), std::move(triangles), "random soup");
}

bool near_box(const glm::vec3& p, const Aabb& box) {
    const glm::vec3 pad = 1e-3f * (box.extent() + glm::vec3(1e-3f));
    return p.x >= box.lo.x - pad.x && p.x <= box.hi.x + pad.x && p.y >= box.lo.y - pad.y &&
           p.y <= box.hi.y + pad.y && p.z >= box.lo.z - pad.z && p.z <= box.hi.z + pad.z;
}

// The rays above do reach the hole: without the refusal, some of them "hit"
// their own triangle edge on, at a point off the triangle (beyond its box),
// which is how the BVH and the naive loop came to disagree. With it, every
// hit kept lies on the triangle's box.
TEST(ExactReference, InPlaneRaysWouldHitOffTheTriangleWithoutTheRefusal) {
    TestRng rng(12);
    const scene::Scene soup = random_soup(2000, rng);
    std::size_t refused = 0, refused_off_box = 0, kept = 0;
    // Each triangle alone, with rays in its own plane.
    for (std::uint32_t id = 0; id < soup.triangle_count(); ++id) {
        const auto v = soup.vertices(id);
        Aabb box;
        for (const glm::vec3& p : v) box.extend(p);
        scene::Scene one(std::vector<glm::vec3>(v.begin(), v.end()), {{0, 1, 2}}, "one");
        TestRng local = TestRng::stream(12, id);
        for (const Ray& ray : in_plane_rays(one, 3, local)) {
            const WatertightRay wray(ray);
            float t = 0, u = 0, w = 0, te = 0, ue = 0, we = 0;
            const bool loose =
                intersect_watertight<false>(wray, v[0], v[1], v[2], ray.tmax, t, u, w);
            const bool exact =
                intersect_watertight<true>(wray, v[0], v[1], v[2], ray.tmax, te, ue, we);
            ASSERT_TRUE(loose || !exact);
            if (loose && !exact) {
                ++refused;
                refused_off_box += !near_box(ray.org + t * ray.dir, box);
            }
            if (exact) {
                ++kept;
                EXPECT_TRUE(near_box(ray.org + te * ray.dir, box))
                    << "triangle " << id << " kept an edge-on hit off its box";
            }
        }
    }
    std::printf(
        "in-plane rays: %zu edge-on hits refused (%zu of them off the triangle's box), "
        "%zu kept\n",
        refused, refused_off_box, kept);
    EXPECT_GT(refused_off_box, 0u);
}

// Seen at a real angle, nothing is refused: the refusal only takes near
// edge-on views (watertight.h: s sin a / D below about 10^-5). Random
// triangles at many scales, from up to 256 sizes away, at least a degree off
// their plane: s sin a / D >= 6.8e-5.
TEST(ExactReference, HitsAtARealAngleAreNeverRefused) {
    TestRng rng(13);
    int compared = 0;
    for (int n = 0; n < 200000; ++n) {
        const double scale = std::ldexp(1.0, int(rng.below(40)) - 20);
        const glm::dvec3 centre(rng.uniform(-1, 1) * scale * 10, rng.uniform(-1, 1) * scale * 10,
                                rng.uniform(-1, 1) * scale * 10);
        glm::vec3 v[3];
        for (glm::vec3& p : v) {
            p = glm::vec3(centre + scale * glm::dvec3(rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                      rng.uniform(-1, 1)));
        }
        const glm::dvec3 e1 = glm::dvec3(v[1]) - glm::dvec3(v[0]);
        const glm::dvec3 e2 = glm::dvec3(v[2]) - glm::dvec3(v[0]);
        const glm::dvec3 normal = glm::cross(e1, e2);
        if (glm::length(normal) < 1e-3 * scale * scale) continue;  // near degenerate
        const double s = rng.uniform(0.05, 0.9), t = rng.uniform(0.05, 0.95 - s);
        const glm::dvec3 target = glm::dvec3(v[0]) + s * e1 + t * e2;
        const glm::dvec3 dir(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        const double sine = std::abs(glm::dot(glm::normalize(dir), glm::normalize(normal)));
        if (sine < std::sin(M_PI / 180.0)) continue;
        const double distance = scale * std::ldexp(1.0, int(rng.below(9)));
        const Ray ray{glm::vec3(target - distance * glm::normalize(dir)), glm::vec3(dir), 0.0f,
                      INFINITY};
        const WatertightRay wray(ray);
        float t0, u0, w0, t1, u1, w1;
        const bool loose =
            intersect_watertight<false>(wray, v[0], v[1], v[2], ray.tmax, t0, u0, w0);
        const bool exact = intersect_watertight<true>(wray, v[0], v[1], v[2], ray.tmax, t1, u1, w1);
        ASSERT_EQ(loose, exact) << "n " << n << " scale " << scale << " distance " << distance
                                << " sine " << sine;
        if (exact) {
            ASSERT_EQ(t0, t1);
            ++compared;
        }
    }
    EXPECT_GT(compared, 50000);
}

TEST(ExactReference, NearestHitOverAnIdListIsTheNaiveLoopInAnyOrder) {
    TestRng rng(14);
    const scene::Scene scene = scene::generate_rooms({}).scene;
    std::vector<std::uint32_t> ids(scene.triangle_count());
    std::iota(ids.begin(), ids.end(), 0u);
    for (std::size_t i = ids.size(); i > 1; --i)
        std::swap(ids[i - 1], ids[rng.below(std::uint32_t(i))]);
    const std::vector<Ray> rays = random_rays(scene, 1000, 15);
    std::size_t hits = 0;
    for (const Ray& ray : rays) {
        RayStats naive_stats, list_stats;
        const Hit truth = naive_closest_hit(scene, ray, &naive_stats);
        const Hit got = nearest_hit(scene, ids, ray, &list_stats);
        ASSERT_EQ(got.id, truth.id);
        ASSERT_EQ(got.t, truth.t);
        ASSERT_EQ(list_stats.triangle_tests, naive_stats.triangle_tests);
        hits += truth.hit();
    }
    EXPECT_GT(hits, rays.size() / 2);
    // A subset answers with the nearest of the subset.
    const std::vector<std::uint32_t> half(ids.begin(),
                                          ids.begin() + std::ptrdiff_t(ids.size() / 2));
    for (const Ray& ray : rays) {
        const Hit got = nearest_hit(scene, half, ray);
        Hit best;
        for (const std::uint32_t id : half) {
            if (scene.is_degenerate(id)) continue;
            const auto v = scene.vertices(id);
            float t, u, w;
            if (intersect_watertight(WatertightRay(ray), v[0], v[1], v[2], ray.tmax, t, u, w) &&
                best.loses_to(t, id)) {
                best = Hit{id, t, u, w};
            }
        }
        ASSERT_EQ(got.id, best.id);
    }
}

}  // namespace
}  // namespace rc5d::tracer
