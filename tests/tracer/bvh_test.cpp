// The BVH against the brute-force loop: the same id and the same t for every
// ray, on the shared scenes and on made-up cases; and the same tree for any
// number of threads.
#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cstring>
#include <mutex>

#include "closed_mesh.h"
#include "scene/obj.h"
#include "scene/views.h"
#include "tracer/bvh.h"
#include "tracer/naive.h"
#include "tracer/ray_sets.h"
#include "tracer/watertight.h"

namespace rc5d::tracer {
namespace {

using rc5d::testing::TestRng;

// Compares every ray, in parallel; reports the first few mismatches.
void expect_same_as_brute_force(const scene::Scene& scene, const Bvh& bvh,
                                const std::vector<Ray>& rays, const std::string& what) {
    std::atomic<int> mismatches{0};
    std::atomic<std::size_t> hits{0};
    std::mutex report;
    tbb::parallel_for(std::size_t{0}, rays.size(), [&](std::size_t i) {
        const Ray& ray = rays[i];
        const Hit truth = naive_closest_hit(scene, ray);
        const Hit got = bvh.closest_hit(ray);
        if (truth.hit()) ++hits;
        const bool same = got.id == truth.id &&
                          (!truth.hit() || std::memcmp(&got.t, &truth.t, sizeof(float)) == 0) &&
                          bvh.any_hit(ray) == truth.hit();
        if (!same && mismatches++ < 5) {
            std::lock_guard lock(report);
            ADD_FAILURE() << what << " ray " << i << " org (" << ray.org.x << ", " << ray.org.y
                          << ", " << ray.org.z << ") dir (" << ray.dir.x << ", " << ray.dir.y
                          << ", " << ray.dir.z << ") tmin " << ray.tmin << ": bvh id " << got.id
                          << " t " << got.t << ", brute force id " << truth.id << " t " << truth.t;
        }
    });
    EXPECT_EQ(mismatches.load(), 0) << what;
    // A set in which nothing is hit would prove nothing. (The teapot
    // covers under a tenth of its views' pictures.)
    EXPECT_GT(hits.load(), rays.size() / 20) << what;
}

struct SceneRays {
    const char* scene;
    std::size_t primary, random, surface;
};

void PrintTo(const SceneRays& p, std::ostream* out) { *out << p.scene; }

class BvhVsBruteForce : public ::testing::TestWithParam<SceneRays> {};

// 103,000 rays over the six smaller shared scenes, fewer on the larger
// ones so that the brute force stays within seconds.
TEST_P(BvhVsBruteForce, SameIdAndDistanceOnEveryRay) {
    const SceneRays& p = GetParam();
    RC5D_SHARED_SCENE_OR_SKIP(path, std::string(p.scene) + ".obj");
    const scene::Scene scene = scene::load_obj(path);
    const auto views = scene::load_views(path.parent_path() / (std::string(p.scene) + ".views"));
    const Bvh bvh(scene);
    expect_same_as_brute_force(scene, bvh, sampled_primary_rays(views, 320, 240, p.primary, 1),
                               "primary");
    expect_same_as_brute_force(scene, bvh, random_rays(scene, p.random, 2), "random");
    expect_same_as_brute_force(scene, bvh, surface_rays(scene, p.surface, 3), "surface");
}

INSTANTIATE_TEST_SUITE_P(Scenes, BvhVsBruteForce,
                         ::testing::Values(SceneRays{"oa_dm1", 10000, 7500, 7500},
                                           SceneRays{"oa_dm2", 8000, 6000, 6000},
                                           SceneRays{"oa_dm5", 4000, 3000, 3000},
                                           SceneRays{"islandctf", 8000, 6000, 6000},
                                           SceneRays{"stanford-bunny", 3000, 2500, 2500},
                                           SceneRays{"teapot", 8000, 6000, 6000}),
                         [](const auto& test) {
                             std::string name = test.param.scene;
                             for (char& c : name) {
                                 if (c == '-') c = '_';
                             }
                             return name;
                         });

TEST(Hit, LosesToNearerThenSmallerId) {
    const Hit h{7, 2.0f, 0.0f, 0.0f};
    EXPECT_TRUE(h.loses_to(1.5f, 9));
    EXPECT_TRUE(h.loses_to(2.0f, 6));
    EXPECT_FALSE(h.loses_to(2.0f, 7));
    EXPECT_FALSE(h.loses_to(2.0f, 8));
    EXPECT_FALSE(h.loses_to(2.5f, 0));
    EXPECT_TRUE(Hit{}.loses_to(1e30f, 0xFFFFFFFEu));
}

TEST(Bvh, TiesInDistanceGoToTheSmallerIdWhateverIsVisitedFirst) {
    // Two coplanar triangles overlapping on x in [-0.5, 0.5]: id 0 reaches
    // to +x, id 1 to -x, so the tree's lower child (visited first on a tie
    // of boxes) holds id 1. Rays along +z from z = 0 to the plane z = 1 get
    // t = 1 exactly from both.
    const scene::Scene s(
        {{-0.5f, -1, 1}, {4, -1, 1}, {-0.5f, 1, 1}, {0.5f, -1, 1}, {-4, -1, 1}, {0.5f, 1, 1}},
        {{0, 1, 2}, {3, 4, 5}}, "ties");
    const Bvh bvh(s, BvhConfig{.max_leaf_size = 1});
    TestRng rng(3);
    int ties = 0;
    for (int i = 0; i < 2000; ++i) {
        Ray ray;
        ray.org = glm::vec3{float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.2, 0.2)), 0.0f};
        ray.dir = glm::vec3(0, 0, 1);
        const Hit truth = naive_closest_hit(s, ray);
        const Hit got = bvh.closest_hit(ray);
        ASSERT_EQ(got.id, truth.id);
        ASSERT_EQ(got.t, truth.t);
        // Where both are hit at exactly the same t, id 0 must win.
        float t0, t1, u, v;
        const WatertightRay w(ray);
        const auto a = s.vertices(0), b = s.vertices(1);
        if (intersect_watertight(w, a[0], a[1], a[2], INFINITY, t0, u, v) &&
            intersect_watertight(w, b[0], b[1], b[2], INFINITY, t1, u, v) && t0 == t1) {
            ++ties;
            EXPECT_EQ(got.id, 0u);
        }
    }
    EXPECT_GT(ties, 1000);
}

TEST(Bvh, RaysFromFarAwayAgreeWithBruteForce) {
    // Origins 100 and 10,000 times the scene's size away, aimed at points
    // of the scene: the triangle test's rounding grows with the origin's
    // coordinates, and the traversal must widen its boxes to match.
    const scene::Scene mesh = rc5d::testing::icosphere(4, {3, -2, 1}, 1.0, 0.2, 8);
    const Bvh bvh(mesh);
    TestRng rng(13);
    for (double away : {100.0, 1e4}) {
        std::vector<Ray> rays;
        for (int i = 0; i < 4000; ++i) {
            const glm::dvec3 towards = random_direction(rng);
            const glm::dvec3 target = glm::dvec3(3, -2, 1) + 1.2 * towards * rng.uniform();
            const glm::dvec3 org = target + away * random_direction(rng);
            Ray ray;
            ray.org = glm::vec3(org);
            ray.dir = glm::vec3(glm::normalize(target - org));
            rays.push_back(ray);
        }
        expect_same_as_brute_force(mesh, bvh, rays, "from " + std::to_string(away) + " away");
    }
}

TEST(Bvh, EmptyAndTinyScenes) {
    const scene::Scene none({{0, 0, 0}, {1, 0, 0}}, {{0, 1, 1}}, "all degenerate");
    const Bvh empty(none);
    Ray ray;
    ray.org = {0.5f, 0, -1};
    EXPECT_FALSE(empty.closest_hit(ray).hit());
    EXPECT_FALSE(empty.any_hit(ray));

    const scene::Scene one({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, "one");
    const Bvh single(one);
    ray.org = {0.25f, 0.25f, -1};
    const Hit hit = single.closest_hit(ray);
    EXPECT_EQ(hit.id, 0u);
    EXPECT_FLOAT_EQ(hit.t, 1.0f);
    ray.tmax = 0.5f;
    EXPECT_FALSE(single.closest_hit(ray).hit());
    EXPECT_FALSE(single.any_hit(ray));
}

TEST(Bvh, AxisParallelRaysAndRaysStartingOnBoxFaces) {
    // A grid of boxes: rays along the axes starting exactly on the planes of
    // the boxes' faces, where a naive slab test produces 0 * inf.
    const scene::Scene grid = rc5d::testing::grid_box(6, {0, 0, 0}, {3, 3, 3});
    const Bvh bvh(grid);
    std::vector<Ray> rays;
    for (int i = 0; i <= 12; ++i) {
        for (int j = 0; j <= 12; ++j) {
            for (int axis = 0; axis < 3; ++axis) {
                for (float sign : {1.0f, -1.0f}) {
                    Ray ray;
                    ray.org = glm::vec3(0.25f * float(i), 0.25f * float(j), 1.5f);
                    std::swap(ray.org[axis], ray.org[2]);
                    ray.dir = glm::vec3(0);
                    ray.dir[axis] = sign;
                    rays.push_back(ray);
                }
            }
        }
    }
    expect_same_as_brute_force(grid, bvh, rays, "axis-parallel");
}

TEST(Bvh, RandomTriangleSoupsAtManyScales) {
    for (float scale : {1e-6f, 1.0f, 1e6f}) {
        TestRng rng(static_cast<std::uint64_t>(scale * 1000 + 1));
        std::vector<glm::vec3> positions;
        std::vector<scene::Triangle> triangles;
        for (std::uint32_t i = 0; i < 3000; ++i) {
            const glm::dvec3 c{rng.uniform(), rng.uniform(), rng.uniform()};
            const double size = rng.uniform() < 0.05 ? 0.5 : 0.02;
            for (int k = 0; k < 3; ++k) {
                positions.emplace_back(
                    double(scale) * (c + size * glm::dvec3{rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                           rng.uniform(-1, 1)}));
            }
            triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
        }
        const scene::Scene soup(std::move(positions), std::move(triangles), "soup");
        const Bvh bvh(soup);
        expect_same_as_brute_force(soup, bvh, random_rays(soup, 5000, 9),
                                   "soup at scale " + std::to_string(scale));
    }
}

TEST(Bvh, CoordinatesNearTheFloatLimitBuildAndAgreeWithBruteForce) {
    // Boxes at 3e38 have an infinite centre sum and centroid extent, which
    // once put NaN through a float-to-int cast in the binning (undefined);
    // rays from the ordinary part must still find what brute force finds.
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;
    TestRng rng(29);
    for (std::uint32_t i = 0; i < 200; ++i) {
        const bool huge = i % 4 == 0;
        const glm::vec3 c = huge ? glm::vec3{3e38f, float(i), 0.0f}
                                 : glm::vec3{float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)),
                                             float(rng.uniform(-1, 1))};
        positions.insert(positions.end(),
                         {c, c + glm::vec3(0.1f, 0.0f, 0.0f), c + glm::vec3(0.0f, 0.1f, 0.05f)});
        triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    }
    const scene::Scene soup(std::move(positions), std::move(triangles), "near the limit");
    const Bvh bvh(soup);
    std::vector<Ray> rays;
    for (int i = 0; i < 3000; ++i) {
        Ray ray;
        ray.org = glm::vec3{float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-1.5, 1.5)), -3.0f};
        ray.dir = glm::normalize(
            glm::vec3{float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.3, 0.3)), 1.0f});
        rays.push_back(ray);
    }
    expect_same_as_brute_force(soup, bvh, rays, "near the float limit");
}

TEST(Bvh, TheSameTreeForAnyThreadCount) {
    const scene::Scene mesh = rc5d::testing::icosphere(6, {0, 0, 0}, 1.0, 0.3, 4);
    ASSERT_GT(mesh.triangle_count(), 80000u);  // above the parallel grain
    const BvhConfig config{.parallel_grain = 256};
    std::uint64_t reference = 0;
    for (int threads : {1, 2, 3, 8}) {
        tbb::task_arena arena(threads);
        std::uint64_t hash = 0;
        arena.execute([&] { hash = Bvh(mesh, config).structure_hash(); });
        if (threads == 1) {
            reference = hash;
        } else {
            EXPECT_EQ(hash, reference) << threads << " threads";
        }
    }
}

TEST(Bvh, CountsWorkAndBeatsTheNaiveLoop) {
    const scene::Scene mesh = rc5d::testing::icosphere(5, {0, 0, 0}, 1.0, 0.0, 1);
    const Bvh bvh(mesh);
    RayStats bvh_stats, naive_stats;
    TestRng rng(5);
    const int rays = 500;
    for (int i = 0; i < rays; ++i) {
        Ray ray;
        ray.org = glm::vec3(0.3f * glm::vec3(random_direction(rng)));
        ray.dir = glm::vec3(random_direction(rng));
        (void)bvh.closest_hit(ray, &bvh_stats);
        (void)naive_closest_hit(mesh, ray, &naive_stats);
    }
    EXPECT_EQ(naive_stats.triangle_tests, std::uint64_t(rays) * mesh.triangle_count());
    EXPECT_GT(bvh_stats.triangle_tests, std::uint64_t(rays));
    EXPECT_GT(bvh_stats.node_visits, std::uint64_t(rays));
    // From inside a sphere of 20k triangles, a ray should test a few dozen.
    EXPECT_LT(bvh_stats.triangle_tests, std::uint64_t(rays) * 100);
}

}  // namespace
}  // namespace rc5d::tracer
