// The opt-in long check (-DRC5D_LONG_TESTS=ON): a million rays over the
// shared scenes, each against the brute-force loop, same id and same t.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <atomic>
#include <cstring>

#include "scene/obj.h"
#include "scene/views.h"
#include "test_support.h"
#include "tracer/bvh.h"
#include "tracer/naive.h"
#include "tracer/ray_sets.h"

namespace rc5d::tracer {
namespace {

class BvhMillionRays : public ::testing::TestWithParam<const char*> {};

TEST_P(BvhMillionRays, SameAsBruteForce) {
    const std::string name = GetParam();
    RC5D_SHARED_SCENE_OR_SKIP(path, name + ".obj");
    const scene::Scene scene = scene::load_obj(path);
    const auto views = scene::load_views(path.parent_path() / (name + ".views"));
    const Bvh bvh(scene);
    // 1,000,002 rays over the six scenes: a third of each kind.
    std::vector<Ray> rays = sampled_primary_rays(views, 640, 480, 55556, 11);
    for (const Ray& r : random_rays(scene, 55556, 12)) rays.push_back(r);
    for (const Ray& r : surface_rays(scene, 55555, 13)) rays.push_back(r);
    std::atomic<int> mismatches{0};
    tbb::parallel_for(std::size_t{0}, rays.size(), [&](std::size_t i) {
        const Hit truth = naive_closest_hit(scene, rays[i]);
        const Hit got = bvh.closest_hit(rays[i]);
        if (got.id != truth.id || std::memcmp(&got.t, &truth.t, sizeof(float)) != 0 ||
            bvh.any_hit(rays[i]) != truth.hit())
            ++mismatches;
    });
    EXPECT_EQ(mismatches.load(), 0) << name << ": " << rays.size() << " rays";
}

INSTANTIATE_TEST_SUITE_P(Scenes, BvhMillionRays,
                         ::testing::Values("oa_dm1", "oa_dm2", "oa_dm5", "islandctf",
                                           "stanford-bunny", "teapot"),
                         [](const auto& test) {
                             std::string n = test.param;
                             for (char& c : n) {
                                 if (c == '-') c = '_';
                             }
                             return n;
                         });

}  // namespace
}  // namespace rc5d::tracer
