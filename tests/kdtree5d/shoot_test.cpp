// 5D ray shooting: for every ray, the hit is exactly brute force over the
// candidates of the leaf classify() finds (the exact reference's nearest-hit
// routine over that list), whichever order the candidates are walked in and
// whether the early stop cuts the walk; so the only way it can differ from
// the exact reference is a falsely excluded triangle.
#include "kdtree5d/shoot.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <array>
#include <bit>
#include <cmath>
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
    ShootStats nearest, list, mixed, cursor;
};

// Every ray: both orders, the batch form and shooting through one cursor (the
// rays in the given order) against brute force over the leaf's candidates,
// and leaf_of against classify.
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
    // The batch form's other choices: leaf BVHs grouped by leaf, and each
    // run in order without grouping; and the counters on one thread and two
    // (the same, whatever the scheduling).
    const VisibilityTree in_order(scene, tree, "tree",
                                  {.bvh_min_candidates = 16, .group_batches = false});
    std::vector<tracer::Hit> grouped(rays.size()), ungrouped(rays.size());
    ShootStats grouped_stats[2], ungrouped_stats;
    for (const int threads : {1, 2}) {
        tbb::task_arena arena(threads);
        arena.execute([&] { mixed.intersect(rays, grouped, &grouped_stats[threads - 1]); });
    }
    in_order.intersect(rays, ungrouped, &ungrouped_stats);
    for (const ShootStats* s : {&grouped_stats[1], &ungrouped_stats}) {
        EXPECT_EQ(s->rays, grouped_stats[0].rays);
        EXPECT_EQ(s->classified, grouped_stats[0].classified);
        EXPECT_EQ(s->classification_steps, grouped_stats[0].classification_steps);
        EXPECT_EQ(s->triangle_tests, grouped_stats[0].triangle_tests);
        EXPECT_EQ(s->bvh_node_visits, grouped_stats[0].bvh_node_visits);
    }
    Comparison c;
    VisibilityTree::Cursor cursor;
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
        const tracer::Hit k = mixed.intersect(ray, cursor, &c.cursor);
        c.hits += expected.hit() ? 1 : 0;
        const bool ok = same_hit(a, expected) && same_hit(b, expected) && same_hit(m, expected) &&
                        same_hit(s, expected) && same_hit(k, expected) &&
                        same_hit(batch[i], a) && same_hit(grouped[i], a) &&
                        same_hit(ungrouped[i], a);
        if (!ok && ++c.mismatches <= 5) {
            ADD_FAILURE() << "ray " << i << ": brute force " << expected.id << " at " << expected.t
                          << ", nearest-first " << a.id << " at " << a.t << ", list order "
                          << b.id << ", batch " << batch[i].id;
        }
    }
    EXPECT_EQ(batch_stats.rays, c.nearest.rays);
    EXPECT_EQ(batch_stats.triangle_tests, c.nearest.triangle_tests);
    // The batch form shoots through a cursor per run of rays.
    EXPECT_LE(batch_stats.classification_steps, c.nearest.classification_steps);
    EXPECT_EQ(c.nearest.classified, c.classified);
    // The cursor changes how leaves are found, not what is tested.
    EXPECT_EQ(c.cursor.classified, c.mixed.classified);
    EXPECT_EQ(c.cursor.triangle_tests, c.mixed.triangle_tests);
    EXPECT_LE(c.cursor.classification_steps, c.mixed.classification_steps);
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

    // Primary rays pixel by pixel mostly stay in the last ray's leaf: the
    // cursor skips most of the walk.
    const VisibilityTree vt(scene, tree);
    ShootStats walked, through_cursor;
    VisibilityTree::Cursor cursor;
    for (const Ray& ray : tracer::primary_rays(views, 64, 64)) {
        (void)vt.intersect(ray, &walked);
        (void)vt.intersect(ray, cursor, &through_cursor);
    }
    std::printf("primary rays: %.2f steps per ray walking, %.2f through a cursor\n",
                double(walked.classification_steps) / double(walked.rays),
                double(through_cursor.classification_steps) / double(through_cursor.rays));
    EXPECT_EQ(through_cursor.triangle_tests, walked.triangle_tests);
    EXPECT_LT(through_cursor.classification_steps, walked.classification_steps / 2);
}

// The point of the cell: its centre, as a ray (origin in float, the
// direction of face (u, v) with u, v floats, so that direction_coordinates
// gives them back exactly), with one coordinate replaced.
Ray centre_ray(const Cell5D& cell, Dim dim, double value) {
    double c[kDims];
    for (int k = 0; k < kDims; ++k) c[k] = 0.5 * (cell.lower(Dim(k)) + cell.upper(Dim(k)));
    c[int(dim)] = value;
    Ray ray;
    ray.org = glm::vec3(float(c[0]), float(c[1]), float(c[2]));
    ray.dir = glm::vec3(cell.face.direction(double(float(c[3])), double(float(c[4]))));
    return ray;
}

// The float on each side of a split value: the greatest below it and the
// least at or above it.
std::pair<float, float> floats_around(double split) {
    const float f = float(split);
    const float below = double(f) < split ? f : std::nextafter(f, -INFINITY);
    const float at = double(f) >= split ? f : std::nextafter(f, INFINITY);
    return {below, at};
}

// A cursor left in the leaf on one side of a split must not keep a ray on
// the other side, down to the split plane itself (half open: the midpoint
// belongs to the upper child), in every dimension: for every inner node, a
// ray just below its split and one on or just above it, shot one after the
// other through one cursor in both orders, each equal to brute force over
// classify's leaf, and the second of each pair walking (its leaf is not
// the first's).
TEST(Shoot, ACursorFollowsTheHalfOpenRuleAcrossEverySplit) {
    const scene::Scene& scene = testing::small_scene();
    const Tree5D tree = build_tree(scene, testing::small_config(Strategy::kSize, 9));
    const VisibilityTree vt(scene, tree, "tree", {.bvh_min_candidates = 16});
    std::size_t pairs = 0, on_plane = 0;
    std::array<std::size_t, kDims> per_dim{};
    for (int face = 0; face < 6; ++face) {
        std::vector<std::pair<std::uint32_t, Cell5D>> stack{
            {tree.roots[std::size_t(face)], tree.root_cell(face)}};
        while (!stack.empty()) {
            const auto [index, cell] = stack.back();
            stack.pop_back();
            const Node& node = tree.nodes[index];
            if (node.leaf()) continue;
            const Dim dim = Dim(node.dim);
            const auto halves = cell.split(dim);
            stack.emplace_back(node.child[0], halves[0]);
            stack.emplace_back(node.child[1], halves[1]);
            const auto [below, at] = floats_around(halves[0].upper(dim));
            const Ray low = centre_ray(cell, dim, below);
            const Ray high = centre_ray(cell, dim, at);
            const auto low_leaf = classify(tree, low);
            const auto high_leaf = classify(tree, high);
            ASSERT_TRUE(low_leaf && high_leaf);
            ASSERT_NE(low_leaf->node, high_leaf->node);
            for (const bool low_first : {true, false}) {
                const Ray& first = low_first ? low : high;
                const Ray& second = low_first ? high : low;
                const Leaf& second_leaf = low_first ? *high_leaf : *low_leaf;
                VisibilityTree::Cursor cursor;
                (void)vt.intersect(first, cursor);
                ShootStats stats;
                const tracer::Hit hit = vt.intersect(second, cursor, &stats);
                EXPECT_GT(stats.classification_steps, 0u) << "node " << index << " dim " << int(dim);
                EXPECT_TRUE(same_hit(
                    hit, tracer::nearest_hit(scene, candidates(tree, second_leaf), second)))
                    << "node " << index;
                // The same ray again stays in its leaf, without a walk.
                ShootStats again;
                EXPECT_TRUE(same_hit(vt.intersect(second, cursor, &again), hit));
                EXPECT_EQ(again.classification_steps, 0u);
            }
            ++pairs;
            ++per_dim[std::size_t(dim)];
            on_plane += double(at) == halves[0].upper(dim) ? 1 : 0;
        }
    }
    std::printf("%zu splits (x %zu, y %zu, z %zu, u %zu, v %zu), %zu with a ray on the plane\n",
                pairs, per_dim[0], per_dim[1], per_dim[2], per_dim[3], per_dim[4], on_plane);
    for (const std::size_t n : per_dim) EXPECT_GT(n, 0u);
    // Directions' splits are dyadic, floats themselves: those rays lie on
    // the plane exactly (origins' splits mostly fall between floats).
    EXPECT_GE(on_plane, per_dim[3] + per_dim[4]);
}

// A cursor taken to another tree starts afresh there: every ray walks as
// far as it does without a cursor.
TEST(Shoot, ACursorMovedToAnotherTreeWalksIt) {
    const scene::Scene& scene = testing::small_scene();
    const VisibilityTree coarse(scene, build_tree(scene, testing::small_config(Strategy::kSize, 3)));
    const VisibilityTree fine(scene, build_tree(scene, testing::small_config(Strategy::kSize, 8)));
    // Rays that fall in a leaf of each (one that falls in none leaves the
    // cursor where it was).
    std::vector<Ray> rays;
    for (const Ray& ray : tracer::random_rays(scene, 2000, 9)) {
        if (coarse.leaf_of(ray) && fine.leaf_of(ray)) rays.push_back(ray);
    }
    ASSERT_GT(rays.size(), 1000u);
    VisibilityTree::Cursor cursor;
    for (const Ray& ray : rays) {
        const VisibilityTree& vt = (&ray - rays.data()) % 2 == 0 ? coarse : fine;
        ShootStats stats, walked;
        const tracer::Hit hit = vt.intersect(ray, cursor, &stats);
        ASSERT_TRUE(same_hit(hit, vt.intersect(ray, &walked)));
        ASSERT_EQ(stats.classification_steps, walked.classification_steps);
    }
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
