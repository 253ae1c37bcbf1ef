// The ray sets are functions of their arguments and seed alone (ray_sets.h):
// the same on every compiler and machine, which a pinned digest shows.
#include <gtest/gtest.h>

#include <xxhash.h>

#include <string>
#include <vector>

#include "scene/scene.h"
#include "tracer/ray_sets.h"

namespace rc5d::tracer {
namespace {

std::string digest(const std::vector<Ray>& rays) {
    static_assert(sizeof(Ray) == 8 * sizeof(float), "Ray holds eight floats, no padding");
    return scene::hash_hex(XXH64(rays.data(), rays.size() * sizeof(Ray), 0));
}

scene::Scene two_triangles() {
    return scene::Scene({{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0, 5}}, {{0, 1, 2}, {0, 2, 3}},
                        "two triangles");
}

// Two random draws passed as the arguments of one call are made in an
// unspecified order (GCC right to left, Clang left to right), which once
// gave random_rays a different set under Clang. These digests are of the
// sets as they are; a compiler that gives others has found such a call.
TEST(RaySets, AreTheSameOnEveryCompiler) {
    const scene::Scene s = two_triangles();
    scene::Viewpoint view;
    view.position = {1, 1, 8};
    EXPECT_EQ(digest(random_rays(s, 64, 5)), "faf46b52e25b29c0");
    EXPECT_EQ(digest(surface_rays(s, 64, 6)), "74b9fad8a7524711");
    EXPECT_EQ(digest(sampled_primary_rays({&view, 1}, 32, 24, 64, 7)), "42718aa8b6b0c533");
}

// What the digests stand for: the seed changes the set.
TEST(RaySets, DifferentSeedsGiveDifferentRays) {
    const scene::Scene s = two_triangles();
    EXPECT_NE(digest(random_rays(s, 64, 5)), digest(random_rays(s, 64, 6)));
    EXPECT_NE(digest(surface_rays(s, 64, 6)), digest(surface_rays(s, 64, 7)));
}

}  // namespace
}  // namespace rc5d::tracer
