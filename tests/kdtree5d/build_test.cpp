// The build (paper section 3, 3.2.2 strategies): each strategy's shape, the
// lists' invariants, determinism over threads, SIMD targets and runs
// (DESIGN.md, Determinism), balancing and cancellation.
#include "kdtree5d/build.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <map>
#include <vector>

#include "common/error.h"
#include "kdtree5d/classify.h"
#include "raster/soft_renderer.h"
#include "test_support.h"
#include "tree_check.h"

namespace rc5d::kdtree5d {
namespace {

using testing::small_config;
using testing::small_scene;
using testing::walk;

void print(const char* what, const BuildStats& s) {
    std::printf(
        "%s: %zu cells, %zu leaves, %.2f s, %zu renders, peak %zu bytes, leaf sets avg %.1f max "
        "%zu, depth avg %.2f max %u, sample depth avg %.2f max %u, %zu splits merged\n",
        what, s.cells, s.leaves, s.seconds, s.samples_rendered, s.peak_bytes, s.leaf_set_avg,
        s.leaf_set_max, s.cell_depth.avg, s.cell_depth.max, s.sample_depth.avg, s.sample_depth.max,
        s.splits_removed);
}

TEST(BuildTree, NaiveIsCompleteToMaxDepthCyclingDimensions) {
    const BuildConfig config = small_config(Strategy::kNaive, 4);
    BuildStats stats;
    const Tree5D tree = build_tree(small_scene(), config, &stats);
    print("naive depth 4", stats);
    EXPECT_EQ(tree.nodes.size(), 6u * 31u);
    EXPECT_EQ(stats.cells, 6u * 31u);
    walk(tree, [&](std::uint32_t n, std::int64_t, int depth) {
        const Node& node = tree.nodes[n];
        if (node.leaf()) {
            EXPECT_EQ(depth, 4);
        } else {
            EXPECT_EQ(node.dim, depth % kDims);
        }
    });
}

// The per-depth counts against the shape of a complete tree and the
// build's own totals: 6 2^k cells at depth k, leaves at the maximum depth
// only, the roots rendering the whole scene and each level's children
// rendering their parents' sets (two children each); the samples taken are
// the cache's requests.
TEST(BuildTree, PerDepthCountsAddUpToTheTreeAndTheTotals) {
    const scene::Scene& scene = small_scene();
    BuildStats stats;
    (void)build_tree(scene, small_config(Strategy::kNaive, 4), &stats);
    ASSERT_EQ(stats.by_depth.size(), 5u);
    std::size_t cells = 0, taken = 0, reused = 0;
    for (std::size_t k = 0; k < stats.by_depth.size(); ++k) {
        const DepthCounts& d = stats.by_depth[k];
        EXPECT_EQ(d.cells, 6u << k) << "depth " << k;
        EXPECT_EQ(d.leaves, k == 4 ? d.cells : 0u) << "depth " << k;
        if (k + 1 < stats.by_depth.size()) {
            EXPECT_EQ(stats.by_depth[k + 1].render_set, 2 * d.candidates) << "depth " << k;
        }
        cells += d.cells;
        taken += d.point_samples_taken + d.area_samples_taken;
        reused += d.point_samples_reused + d.area_samples_reused;
    }
    EXPECT_EQ(stats.by_depth[0].render_set, 6 * scene.triangle_count());
    EXPECT_EQ(stats.by_depth[0].point_samples_reused + stats.by_depth[0].area_samples_reused, 0u);
    EXPECT_GT(reused, 0u);
    EXPECT_EQ(cells, stats.cells);
    EXPECT_EQ(taken, stats.cache.requests);
}

TEST(BuildTree, SizeLeavesHoldAtMostMaxCandidatesOrSitAtMaxDepth) {
    const BuildConfig config = small_config(Strategy::kSize, 10);
    BuildStats stats;
    const Tree5D tree = build_tree(small_scene(), config, &stats);
    print("size", stats);
    std::size_t small = 0, deep = 0;
    walk(tree, [&](std::uint32_t n, std::int64_t, int depth) {
        const Node& node = tree.nodes[n];
        if (!node.leaf()) {
            EXPECT_EQ(node.dim, depth % kDims);
            return;
        }
        const std::size_t size = tree.lists[node.list].size();
        EXPECT_TRUE(size <= config.max_candidates || depth == int(config.max_depth))
            << "a leaf of " << size << " at depth " << depth;
        (size <= config.max_candidates ? small : deep) += 1;
    });
    EXPECT_GT(small, 0u);
    EXPECT_EQ(stats.leaves, small + deep);
    // Every cell let its samples go: nothing is held at the end, and the
    // peak was reached on the way.
    EXPECT_EQ(stats.cache.entries, 0u);
    EXPECT_EQ(stats.cache.bytes, 0u);
    EXPECT_GT(stats.peak_bytes, 0u);
    EXPECT_EQ(stats.samples_rendered, stats.cache.renders);
}

TEST(BuildTree, SeparationTakesTheSplitItsEstimateRatesBest) {
    const BuildConfig config = small_config(Strategy::kSeparation, 4);
    BuildStats stats;
    const Tree5D tree = build_tree(small_scene(), config, &stats);
    print("separation", stats);
    ASSERT_FALSE(stats.separation.empty());
    EXPECT_GT(stats.estimate_sets, 0u);
    std::vector<int> dims;  // the inner nodes' dimensions in pre-order
    walk(tree, [&](std::uint32_t n, std::int64_t, int) {
        if (!tree.nodes[n].leaf()) dims.push_back(tree.nodes[n].dim);
    });
    ASSERT_GE(dims.size(), stats.separation.size());
    std::map<int, int> chosen;
    for (std::size_t k = 0; k < stats.separation.size(); ++k) {
        const SeparationRecord& r = stats.separation[k];
        EXPECT_EQ(r.chosen, dims[k]) << "record " << k;
        ++chosen[r.chosen];
        const std::uint64_t best = r.estimates[std::size_t(r.chosen)];
        ASSERT_NE(best, SeparationRecord::kNoEstimate);
        for (int d = 0; d < kDims; ++d) {
            EXPECT_LE(best, r.estimates[std::size_t(d)]) << "record " << k << " dim " << d;
            // Ties go to the lower dimension.
            if (d < r.chosen) {
                EXPECT_LT(best, r.estimates[std::size_t(d)]);
            }
        }
    }
    for (const auto& [dim, count] : chosen)
        std::printf("dimension %d chosen %d times\n", dim, count);
}

TEST(BuildTree, ListsAreSortedInRangeAndWithinTheParentsSet) {
    // A naive tree one level shallower has exactly the parents' sets as its
    // leaves (the same cells from the same inputs), so each leaf of the
    // deeper tree must lie within its parent's leaf of the shallower one.
    const Tree5D deep = build_tree(small_scene(), small_config(Strategy::kNaive, 4));
    const Tree5D shallow = build_tree(small_scene(), small_config(Strategy::kNaive, 3));
    for (const auto& list : deep.lists) {
        EXPECT_TRUE(std::is_sorted(list.begin(), list.end()));
        EXPECT_TRUE(std::adjacent_find(list.begin(), list.end()) == list.end());
        for (std::uint32_t id : list) EXPECT_LT(id, deep.triangle_count);
    }
    // Pre-order of the shallow tree's leaves against the deep tree's
    // depth-3 nodes in pre-order.
    std::vector<std::uint32_t> parents;
    walk(shallow, [&](std::uint32_t n, std::int64_t, int) {
        if (shallow.nodes[n].leaf()) parents.push_back(shallow.nodes[n].list);
    });
    std::size_t k = 0, checked = 0;
    walk(deep, [&](std::uint32_t n, std::int64_t, int depth) {
        if (depth != 3) return;
        ASSERT_LT(k, parents.size());
        const auto& parent = shallow.lists[parents[k++]];
        for (std::uint32_t c : deep.nodes[n].child) {
            const auto& list = deep.lists[deep.nodes[c].list];
            EXPECT_TRUE(std::includes(parent.begin(), parent.end(), list.begin(), list.end()));
            ++checked;
        }
    });
    EXPECT_EQ(k, parents.size());
    EXPECT_EQ(checked, 6u * 16u);
}

TEST(BuildTree, EchoesTheSceneAndParameters) {
    BuildConfig config = small_config(Strategy::kSize, 6);
    const Tree5D tree = build_tree(small_scene(), config);
    EXPECT_EQ(tree.scene_hash, small_scene().hash());
    EXPECT_EQ(tree.triangle_count, small_scene().triangle_count());
    EXPECT_EQ(tree.parameters.strategy, Strategy::kSize);
    EXPECT_EQ(tree.parameters.max_depth, 6u);
    EXPECT_EQ(tree.parameters.resolution, 16u);
    EXPECT_EQ(tree.parameters.backend, "soft");
    EXPECT_FALSE(tree.parameters.balanced);
    // Pre-order: a node's children come after it.
    for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
        if (tree.nodes[n].leaf()) continue;
        EXPECT_GT(tree.nodes[n].child[0], n);
        EXPECT_GT(tree.nodes[n].child[1], tree.nodes[n].child[0]);
    }
    // Lists are distinct.
    std::vector<std::vector<std::uint32_t>> lists = tree.lists;
    std::sort(lists.begin(), lists.end());
    EXPECT_TRUE(std::adjacent_find(lists.begin(), lists.end()) == lists.end());
}

// Determinism ---------------------------------------------------------------------------

BuildConfig determinism_config() {
    BuildConfig c = small_config(Strategy::kSize, 8);
    c.balance = true;
    return c;
}

TEST(BuildTree, SameTreeForOneAndTwoThreadsAndTwoRuns) {
    BuildConfig config = determinism_config();
    config.threads = 1;
    const Tree5D one = build_tree(small_scene(), config);
    config.threads = 2;
    BuildStats stats;
    const Tree5D two = build_tree(small_scene(), config, &stats);
    const Tree5D again = build_tree(small_scene(), config);
    print("size, 2 threads", stats);
    EXPECT_TRUE(one == two);
    EXPECT_TRUE(two == again);
    BuildConfig separation = small_config(Strategy::kSeparation, 3);
    separation.threads = 1;
    const Tree5D s1 = build_tree(small_scene(), separation);
    separation.threads = 2;
    EXPECT_TRUE(s1 == build_tree(small_scene(), separation));
}

class PinnedTarget {
public:
    explicit PinnedTarget(std::int64_t bits) { raster::SoftRenderer::force_simd_target(bits); }
    ~PinnedTarget() { raster::SoftRenderer::force_simd_target(0); }
    PinnedTarget(const PinnedTarget&) = delete;
    PinnedTarget& operator=(const PinnedTarget&) = delete;
};

TEST(BuildTree, SameTreeOnEverySimdTarget) {
    BuildConfig config = small_config(Strategy::kSize, 6);
    const Tree5D want = build_tree(small_scene(), config);
    const auto targets = raster::SoftRenderer::simd_targets();
    ASSERT_FALSE(targets.empty());
    for (const auto& target : targets) {
        const PinnedTarget pin(target.bits);
        EXPECT_TRUE(build_tree(small_scene(), config) == want) << target.name;
    }
    std::printf("compared trees on %zu targets\n", targets.size());
}

// Balancing ------------------------------------------------------------------------------

TEST(BuildTree, BalancingMergesEqualSiblingsAndKeepsEveryRaysList) {
    BuildConfig config = small_config(Strategy::kNaive, 5);
    const Tree5D raw = build_tree(small_scene(), config);
    config.balance = true;
    BuildStats stats;
    const Tree5D balanced = build_tree(small_scene(), config, &stats);
    print("naive depth 5, balanced", stats);
    EXPECT_GT(stats.splits_removed, 0u);
    EXPECT_EQ(raw.nodes.size() - balanced.nodes.size(), 2 * stats.splits_removed);
    // The per-depth leaves are the tree's before balancing: each merge removes one.
    std::size_t leaves_before = 0;
    for (const DepthCounts& d : stats.by_depth) leaves_before += d.leaves;
    EXPECT_EQ(leaves_before, stats.leaves + stats.splits_removed);
    EXPECT_LE(stats.depth_after.avg, stats.depth_before.avg);
    EXPECT_EQ(stats.depth_before.max, 5u);
    for (const Node& node : balanced.nodes) {
        if (node.leaf()) continue;
        const Node& a = balanced.nodes[node.child[0]];
        const Node& b = balanced.nodes[node.child[1]];
        EXPECT_FALSE(a.leaf() && b.leaf() && a.list == b.list);
    }
    rc5d::testing::TestRng rng(7);
    const glm::dvec3 lo = raw.root_lo, hi = raw.root_hi;
    for (int k = 0; k < 20000; ++k) {
        Ray ray;
        for (int a = 0; a < 3; ++a) {
            ray.org[a] = float(rng.uniform(lo[a], hi[a]));
            ray.dir[a] = float(rng.uniform(-1.0, 1.0));
        }
        const auto p = classify(raw, ray), q = classify(balanced, ray);
        ASSERT_TRUE(p && q);
        const auto x = candidates(raw, *p), y = candidates(balanced, *q);
        EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << "ray " << k;
    }
}

TEST(BuildTree, CancellationThrowsInterrupted) {
    std::atomic<bool> cancel{true};
    BuildConfig config = small_config(Strategy::kSize, 8);
    config.cancel = &cancel;
    try {
        (void)build_tree(small_scene(), config);
        FAIL() << "no exception";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::kFailure);
        EXPECT_STREQ(e.what(), "interrupted");
    }
    // Set during the build, from the progress callback.
    cancel = false;
    std::size_t calls = 0;
    config.progress = [&](const BuildProgress& p) {
        ++calls;
        if (p.cells >= 20) cancel = true;
    };
    EXPECT_THROW((void)build_tree(small_scene(), config), Error);
    EXPECT_GT(calls, 0u);
}

TEST(BuildTree, ProgressCountsTheCellsDoneAndQueued) {
    BuildConfig config = small_config(Strategy::kSize, 8);
    std::vector<BuildProgress> seen;
    config.progress = [&](const BuildProgress& p) { seen.push_back(p); };
    BuildStats stats;
    const scene::Scene scene = small_scene();
    (void)build_tree(scene, config, &stats);
    ASSERT_FALSE(seen.empty());
    // One call per cell decided; the last finds nothing left to compute.
    EXPECT_EQ(seen.size(), stats.cells);
    EXPECT_EQ(seen.back().cells, stats.cells);
    EXPECT_EQ(seen.back().queued, 0u);
    EXPECT_EQ(seen.back().samples_rendered, stats.samples_rendered);
    // The leaves, once all decided, cover the whole of ray space.
    EXPECT_DOUBLE_EQ(seen.back().done_share, 1.0);
    for (std::size_t k = 0; k < seen.size(); ++k) {
        EXPECT_LE(seen[k].set_size, scene.triangle_count());
        if (k > 0) {
            EXPECT_GE(seen[k].samples_rendered, seen[k - 1].samples_rendered);
            EXPECT_GE(seen[k].done_share, seen[k - 1].done_share);
        }
    }
}

TEST(BuildTree, RefusesBadConfig) {
    BuildConfig config = small_config(Strategy::kSize, 8);
    config.threads = -1;
    EXPECT_THROW((void)build_tree(small_scene(), config), Error);
    config = small_config(Strategy::kSize, 8);
    config.sampling.resolution = 3;
    EXPECT_THROW((void)build_tree(small_scene(), config), Error);
    config = small_config(Strategy::kSize, 8);
    config.backend = "nonesuch";
    EXPECT_THROW((void)build_tree(small_scene(), config), Error);
}

}  // namespace
}  // namespace rc5d::kdtree5d
