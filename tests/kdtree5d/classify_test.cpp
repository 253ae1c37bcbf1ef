// Classification (paper section 3, the query): the leaf found is the one
// whose Cell5D contains the ray, with Cell5D's half-open rule on split
// planes and u, v boundaries; rays from outside enter the root box first;
// rays that miss it or have no direction get nothing. And the tree's
// lists hold the exact first hit of nearly every ray (aggressive, 3.3).
#include "kdtree5d/classify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "kdtree5d/build.h"
#include "test_support.h"
#include "tracer/bvh.h"
#include "tree_check.h"

namespace rc5d::kdtree5d {
namespace {

using rc5d::testing::TestRng;

// A hand-made tree over [-4, 4]^3: each root splits x at 0, its upper half
// splits u at 0, and that upper half splits y at 0; leaf lists name the
// face and the leaf, so that the test sees where a ray went.
Tree5D hand_tree() {
    Tree5D t;
    t.root_lo = glm::dvec3(-4.0);
    t.root_hi = glm::dvec3(4.0);
    t.triangle_count = 100;
    for (int f = 0; f < 6; ++f) {
        const auto base = std::uint32_t(t.nodes.size());
        const auto list = std::uint32_t(t.lists.size());
        for (std::uint32_t k = 0; k < 4; ++k) t.lists.push_back({std::uint32_t(f * 10) + k});
        t.roots[std::size_t(f)] = base;
        // base: x; base+1 leaf 0; base+2: u; base+3 leaf 1; base+4: y; base+5 leaf 2; base+6 leaf 3
        t.nodes.push_back({.dim = 0, .child = {base + 1, base + 2}});
        t.nodes.push_back({.list = list + 0});
        t.nodes.push_back({.dim = 3, .child = {base + 3, base + 4}});
        t.nodes.push_back({.list = list + 1});
        t.nodes.push_back({.dim = 1, .child = {base + 5, base + 6}});
        t.nodes.push_back({.list = list + 2});
        t.nodes.push_back({.list = list + 3});
    }
    return t;
}

// Which leaf of hand_tree (face * 10 + leaf), or -1.
int where(const Tree5D& t, const glm::vec3& org, const glm::vec3& dir) {
    const auto leaf = classify(t, Ray{org, dir});
    if (!leaf) return -1;
    const auto ids = candidates(t, *leaf);
    EXPECT_EQ(ids.size(), 1u);
    const auto p = ray_point(t, Ray{org, dir});
    EXPECT_TRUE(p && leaf->cell.contains(p->origin, p->direction));
    return int(ids[0]);
}

TEST(Classify, SplitPlanesGoToTheUpperChild) {
    const Tree5D t = hand_tree();
    // +X: x < 0 leaf 0; x >= 0: u < 0 leaf 1; u >= 0: y < 0 leaf 2, else 3.
    EXPECT_EQ(where(t, {-0.5f, 0, 0}, {1, 0.5f, 0}), 0);
    EXPECT_EQ(where(t, {0.0f, 0, 0}, {1, -0.5f, 0}), 1);   // x on the plane
    EXPECT_EQ(where(t, {-0.0f, 0, 0}, {1, -0.5f, 0}), 1);  // -0 is 0
    EXPECT_EQ(where(t, {1, -1, 0}, {1, 0, 0}), 2);         // u = 0 on the plane
    EXPECT_EQ(where(t, {1, -1, 0}, {1, -0.0f, 0}), 2);     // u = -0
    EXPECT_EQ(where(t, {1, 0, 0}, {1, 0.25f, 0}), 3);      // y on the plane
    EXPECT_EQ(where(t, {1, -0.0f, 0}, {1, 0.25f, 0}), 3);  // y = -0
    EXPECT_EQ(where(t, {1, -0.0001f, 0}, {1, 0.25f, 0}), 2);
    // u = 1 and the box's upper side are closed: the last interval.
    EXPECT_EQ(where(t, {4, 4, 4}, {1, 1, 1}), 3);
    EXPECT_EQ(where(t, {1, 0, 0}, {1, -1, -1}), 1);  // u = -1, v = -1: lower bounds
    // Other faces: -Z's u is x (d.x / |d.z|).
    EXPECT_EQ(where(t, {0, -1, 0}, {0.5f, 0, -1}), 52);
    EXPECT_EQ(where(t, {0, 0, 0}, {-0.5f, 0, -1}), 51);
    EXPECT_EQ(where(t, {-1, 0, 0}, {0, 0, -1}), 50);    // along an axis
    EXPECT_EQ(where(t, {0, 3, 0}, {0, -1, 0}), 33);     // -Y: u is d.z = 0, upper; y = 3
    EXPECT_EQ(where(t, {0, 0, 0}, {0, 0, -0.0f}), -1);  // no direction
}

TEST(Classify, RaysFromOutsideEnterTheBoxAndMissesGetNothing) {
    const Tree5D t = hand_tree();
    // Enters at x = -4 (x < 0): leaf 0 of +X.
    EXPECT_EQ(where(t, {-10, 0, 0}, {1, 0.1f, 0}), 0);
    // Enters at x = 4 (closed upper side), direction -X.
    EXPECT_EQ(where(t, {10, -1, 0}, {-1, 0, 0}), 12);
    // Misses: points away, passes beside, stops short, no direction, NaN, inf.
    EXPECT_EQ(where(t, {10, 0, 0}, {1, 0, 0}), -1);
    EXPECT_EQ(where(t, {10, 10, 0}, {-1, 0, 0}), -1);
    EXPECT_FALSE(classify(t, Ray{{10, 0, 0}, {-1, 0, 0}, 0.0f, 5.0f}));
    EXPECT_TRUE(classify(t, Ray{{10, 0, 0}, {-1, 0, 0}, 0.0f, 7.0f}));
    EXPECT_FALSE(classify(t, Ray{{0, 0, 0}, {0, 0, 0}}));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    EXPECT_FALSE(classify(t, Ray{{0, 0, 0}, {nan, 0, 1}}));
    EXPECT_FALSE(classify(t, Ray{{0, 0, 0}, {inf, 0, 1}}));
    EXPECT_FALSE(classify(t, Ray{{nan, 0, 0}, {1, 0, 0}}));
}

// The tree the random-ray tests walk: built once.
const Tree5D& built_tree() {
    static const Tree5D tree = [] {
        BuildConfig c = testing::small_config(Strategy::kSize, 10);
        // Finer than the light sampling, for the false-exclusion check.
        c.sampling.resolution = 32;
        c.sampling.sample_depth = 2;
        c.balance = true;
        return build_tree(testing::small_scene(), c);
    }();
    return tree;
}

// A random direction: components in [-1, 1], some exactly 0 or -0.
glm::vec3 random_direction(TestRng& rng) {
    glm::vec3 d;
    for (int a = 0; a < 3; ++a) {
        const std::uint32_t kind = rng.below(16);
        d[a] = kind == 0 ? 0.0f : kind == 1 ? -0.0f : float(rng.uniform(-1.0, 1.0));
    }
    return d;
}

TEST(Classify, AMillionRandomRaysLandInALeafWhoseCellContainsThem) {
    const Tree5D& tree = built_tree();
    TestRng rng(11);
    const glm::dvec3 lo = tree.root_lo, hi = tree.root_hi, size = hi - lo;
    std::size_t inside = 0, entered = 0, missed = 0, failures = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < 1000000; ++k) {
        Ray ray;
        const bool outside = rng.below(2) == 0;
        for (int a = 0; a < 3; ++a) {
            ray.org[a] = outside ? float(rng.uniform(lo[a] - size[a], hi[a] + size[a]))
                                 : float(rng.uniform(lo[a], hi[a]));
        }
        ray.dir = random_direction(rng);
        const auto leaf = classify(tree, ray);
        const auto p = ray_point(tree, ray);
        ASSERT_EQ(leaf.has_value(), p.has_value()) << "ray " << k;
        if (!leaf) {
            ++missed;
            continue;
        }
        (outside ? entered : inside) += 1;
        const bool ok =
            tree.nodes[leaf->node].leaf() && leaf->cell.contains(p->origin, p->direction);
        if (!ok && ++failures < 10) ADD_FAILURE() << "ray " << k << " is not in its leaf's cell";
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%zu inside, %zu entered, %zu missed, %.2f s\n", inside, entered, missed, seconds);
    EXPECT_EQ(failures, 0u);
    EXPECT_GT(entered, 0u);
    EXPECT_GT(missed, 0u);
}

TEST(Classify, TheExactFirstHitIsAmongTheLeafsCandidates) {
    const Tree5D& tree = built_tree();
    const tracer::Bvh bvh(testing::small_scene());
    TestRng rng(13);
    std::size_t hits = 0, found = 0;
    for (int k = 0; k < 20000; ++k) {
        Ray ray;
        for (int a = 0; a < 3; ++a) {
            ray.org[a] = float(rng.uniform(tree.root_lo[a], tree.root_hi[a]));
            ray.dir[a] = float(rng.uniform(-1.0, 1.0));
        }
        const tracer::Hit hit = bvh.closest_hit(ray);
        if (!hit.hit()) continue;
        const auto leaf = classify(tree, ray);
        ASSERT_TRUE(leaf);
        const auto ids = candidates(tree, *leaf);
        ++hits;
        found += std::binary_search(ids.begin(), ids.end(), hit.id) ? 1 : 0;
    }
    const double share = double(found) / double(hits);
    std::printf("first hit among the candidates for %zu of %zu rays (%.4f)\n", found, hits, share);
    EXPECT_GT(hits, 1000u);
    EXPECT_GE(share, 0.99);
}

}  // namespace
}  // namespace rc5d::kdtree5d
