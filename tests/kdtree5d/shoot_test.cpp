// 5D ray shooting: for every ray, the hit is exactly brute force over the
// candidates of the leaf classify() finds (the exact reference's nearest-hit
// routine over that list), whichever order the candidates are walked in and
// whether the early stop cuts the walk; so the only way it can differ from
// the exact reference is a falsely excluded triangle.
#include "kdtree5d/shoot.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdio>
#include <vector>

#include "kdtree5d/build.h"
#include "kdtree5d/classify.h"
#include "kdtree5d/file.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "scene/views.h"
#include "test_support.h"
#include "tracer/bvh.h"
#include "tracer/nearest_hit.h"
#include "tracer/ray_sets.h"
#include "tree_check.h"

namespace rc5d::kdtree5d {
namespace {

using rc5d::testing::TestRng;

bool same_hit(const tracer::Hit& a, const tracer::Hit& b) {
    return a.id == b.id && std::bit_cast<std::uint32_t>(a.t) == std::bit_cast<std::uint32_t>(b.t) &&
           std::bit_cast<std::uint32_t>(a.u) == std::bit_cast<std::uint32_t>(b.u) &&
           std::bit_cast<std::uint32_t>(a.v) == std::bit_cast<std::uint32_t>(b.v);
}

// Primary rays of the views, surface rays (secondary rays from triangles,
// tmin 0 and > 0) and random rays from in and around the box.
std::vector<Ray> test_rays(const scene::Scene& scene, std::span<const scene::Viewpoint> views,
                           int size) {
    std::vector<Ray> rays = tracer::primary_rays(views, size, size);
    const auto surface = tracer::surface_rays(scene, 20000, 5);
    const auto random = tracer::random_rays(scene, 20000, 6);
    rays.insert(rays.end(), surface.begin(), surface.end());
    rays.insert(rays.end(), random.begin(), random.end());
    return rays;
}

struct Comparison {
    std::size_t rays = 0, classified = 0, hits = 0, mismatches = 0;
    ShootStats nearest, list, mixed;
};

// Every ray: both orders and the batch form against brute force over the
// leaf's candidates, and leaf_of against classify.
Comparison compare_with_brute_force(const scene::Scene& scene, const Tree5D& tree,
                                    std::span<const Ray> rays) {
    const VisibilityTree nearest(scene, tree, "tree",
                                 {.order = CandidateOrder::kNearestFirst,
                                  .bvh_min_candidates = ShootConfig::kNever});
    const VisibilityTree list(scene, tree, "tree",
                              {.order = CandidateOrder::kListOrder,
                               .bvh_min_candidates = ShootConfig::kNever});
    const VisibilityTree scalar(scene, tree, "tree",
                                {.order = CandidateOrder::kNearestFirst,
                                 .bvh_min_candidates = ShootConfig::kNever,
                                 .simd = false});
    // The default: the larger leaves through BVHs of their own.
    const VisibilityTree mixed(scene, tree, "tree", {.bvh_min_candidates = 16});
    EXPECT_GT(mixed.bvh_block_count(), 0u);
    EXPECT_LT(mixed.bvh_block_count(), mixed.block_count());
    std::vector<tracer::Hit> batch(rays.size());
    ShootStats batch_stats;
    nearest.intersect(rays, batch, &batch_stats);
    Comparison c;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const Ray& ray = rays[i];
        ++c.rays;
        const auto leaf = classify(tree, ray);
        const auto leaf_node = nearest.leaf_of(ray);
        if (leaf.has_value() != leaf_node.has_value()) {
            ADD_FAILURE() << "ray " << i << ": classify and leaf_of disagree on a leaf";
            ++c.mismatches;
            continue;
        }
        tracer::Hit expected;
        if (leaf) {
            ++c.classified;
            EXPECT_EQ(leaf->node, *leaf_node) << "ray " << i;
            expected = tracer::nearest_hit(scene, candidates(tree, *leaf), ray);
        }
        const tracer::Hit a = nearest.intersect(ray, &c.nearest);
        const tracer::Hit b = list.intersect(ray, &c.list);
        const tracer::Hit m = mixed.intersect(ray, &c.mixed);
        const tracer::Hit s = scalar.intersect(ray);
        c.hits += expected.hit() ? 1 : 0;
        const bool ok = same_hit(a, expected) && same_hit(b, expected) && same_hit(m, expected) &&
                        same_hit(s, expected) &&
                        same_hit(batch[i], a);
        if (!ok && ++c.mismatches <= 5) {
            ADD_FAILURE() << "ray " << i << ": brute force " << expected.id << " at " << expected.t
                          << ", nearest-first " << a.id << " at " << a.t << ", list order "
                          << b.id << ", batch " << batch[i].id;
        }
    }
    EXPECT_EQ(batch_stats.rays, c.nearest.rays);
    EXPECT_EQ(batch_stats.triangle_tests, c.nearest.triangle_tests);
    EXPECT_EQ(batch_stats.classification_steps, c.nearest.classification_steps);
    EXPECT_EQ(c.nearest.classified, c.classified);
    return c;
}

TEST(Shoot, EqualsBruteForceOverTheLeafsCandidatesOnEveryRay) {
    const scene::Scene& scene = testing::small_scene();
    BuildConfig config = testing::small_config(Strategy::kSize, 10);
    config.balance = true;
    const Tree5D tree = build_tree(scene, config);
    const auto views = scene::generate_rooms(
                           scene::RoomsConfig{.rooms_x = 1, .rooms_y = 2, .seed = 3, .detail = 1})
                           .views;
    ASSERT_FALSE(views.empty());
    const std::vector<Ray> rays = test_rays(scene, views, 64);
    const Comparison c = compare_with_brute_force(scene, tree, rays);
    std::printf(
        "%zu rays, %zu classified, %zu hit; tests per ray: nearest-first %.1f, list %.1f, "
        "with leaf BVHs %.1f\n",
        c.rays, c.classified, c.hits, double(c.nearest.triangle_tests) / double(c.rays),
        double(c.list.triangle_tests) / double(c.rays),
        double(c.mixed.triangle_tests) / double(c.rays));
    EXPECT_EQ(c.mismatches, 0u);
    EXPECT_GT(c.hits, c.rays / 2);
    // The early stop does cut the walk (list order tests every candidate).
    EXPECT_LT(c.nearest.triangle_tests, c.list.triangle_tests);
    EXPECT_LT(c.mixed.triangle_tests, c.nearest.triangle_tests);
}

TEST(Shoot, EqualsBruteForceOnARealScene) {
    const auto obj = rc5d::testing::shared_scene("teapot.obj");
    const auto views_file = rc5d::testing::shared_scene("teapot.views");
    if (!obj || !views_file) GTEST_SKIP() << "../shared/scenes/teapot.{obj,views} not found";
    const scene::Scene scene = scene::load_obj(*obj);
    const std::vector<scene::Viewpoint> views = scene::load_views(*views_file);
    const Tree5D tree = build_tree(scene, testing::small_config(Strategy::kSize, 8));
    const Comparison c = compare_with_brute_force(scene, tree, test_rays(scene, views, 48));
    EXPECT_EQ(c.mismatches, 0u);
    EXPECT_GT(c.hits, 1000u);
}

TEST(Shoot, RaysThatFallInNoLeafHitNothing) {
    const scene::Scene& scene = testing::small_scene();
    const Tree5D tree = build_tree(scene, testing::small_config(Strategy::kSize, 4));
    const VisibilityTree vt(scene, tree);
    const glm::vec3 far = glm::vec3(tree.root_hi) + glm::vec3(10.0f);
    ShootStats stats;
    EXPECT_FALSE(vt.intersect(Ray{far, {1, 0, 0}}, &stats).hit());  // leaves the box's side
    EXPECT_FALSE(vt.intersect(Ray{glm::vec3(0.0f), {0, 0, 0}}, &stats).hit());
    EXPECT_FALSE(vt.leaf_of(Ray{far, {1, 1, 1}}));
    EXPECT_EQ(stats.rays, 2u);
    EXPECT_EQ(stats.classified, 0u);
    EXPECT_EQ(stats.triangle_tests, 0u);
}

TEST(Shoot, ATreeOfAnotherSceneIsRefusedNamingBothHashes) {
    const scene::Scene& scene = testing::small_scene();
    Tree5D tree = build_tree(scene, testing::small_config(Strategy::kSize, 2));
    tree.scene_hash ^= 1;
    const std::string message = rc5d::testing::expect_error(
        [&] { (void)VisibilityTree(scene, tree, "other.rc5d"); }, ErrorKind::kBadInput,
        {"other.rc5d", "another scene", scene::hash_hex(scene.hash()),
         scene::hash_hex(tree.scene_hash)});
    (void)message;

    // Through the file, load_rc5d refuses it the same way.
    rc5d::testing::TempDir dir;
    write_rc5d(dir / "t.rc5d", tree);
    rc5d::testing::expect_error(
        [&] { (void)VisibilityTree::load(scene, (dir / "t.rc5d").string()); },
        ErrorKind::kBadInput, {"t.rc5d", scene::hash_hex(scene.hash())});
}

}  // namespace
}  // namespace rc5d::kdtree5d
