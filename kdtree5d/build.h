// Building the 5D ray-space tree (paper section 3, the algorithm box; 3.2.2
// subdivision strategies; 3.2.3 inheritance and the sample cache).
//
// Each cell's candidate set is computed from its parent's (the render set
// is the parent's candidates, 3.2.3), with the samples inherit() keeps and
// the rest through one SampleCache shared by the whole build. Subtrees are
// TBB tasks; the tree does not depend on the thread count, the scheduling
// or the SIMD target (DESIGN.md, Determinism): every decision is a function
// of the cell's candidate set, which is a pure function of the scene, the
// cell, the render set and the config, and the nodes are assembled in
// depth-first pre-order with equal lists shared in first-occurrence order.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "kdtree5d/tree.h"
#include "scene/scene.h"
#include "visibility/sample_cache.h"
#include "visibility/sampling.h"

namespace rc5d::kdtree5d {

// Progress of a build, as the callback sees it.
struct BuildProgress {
    std::size_t cells = 0;             // candidate sets computed so far
    std::size_t leaves = 0;            // of them, leaves
    std::size_t queued = 0;            // cells whose candidate set is still to be computed
    std::size_t set_size = 0;          // the candidate set of the cell just decided
    std::size_t samples_rendered = 0;  // renders through the cache so far
    // The share of ray space (the six roots' 5D volume) that leaves decided
    // so far cover, 0..1: a leaf at depth d adds 2^-d / 6. It grows however
    // deep the tree still goes, so that elapsed * (1 - done) / done
    // estimates the time left (as if the rest cost what the done part did).
    double done_share = 0.0;
};

struct BuildConfig {
    // Strategy A (paper 3.2.2): cheap, and the size bound is what a ray
    // query's cost follows; naive cannot adapt and separation samples every
    // candidate split, five times the renders near the root.
    Strategy strategy = Strategy::kSize;
    // A leaf's list may hold this many triangles (size and separation):
    // a few dozen triangle tests cost about one BVH descent, so smaller
    // lists buy little for many more cells. Measured on `gen rooms --rooms
    // 2x2` (10,364 triangles), default sampling, one thread, at cell depth
    // 16: 16 gave 237,702 cells (52 triangles a cell on average, 14.2 MB,
    // 3.9 M renders), 32 gave 172,762 (67, 12.7 MB, 2.9 M), 64 gave 111,552
    // (92, 10.8 MB, 1.9 M): at that depth most leaves still sit at the
    // depth bound, so the bound, not this threshold, sets the tree's size.
    std::uint32_t max_candidates = 32;
    // The deepest cell (splits from its root), a bound on the tree's size
    // and the build's time whatever the scene. Measured on the rooms scene
    // above (max_candidates 32): depth 12 gave 19,988 cells averaging 114
    // triangles (2.5 MB, 0.54 M renders), 14 gave 53,835 (97, 5.9 MB,
    // 1.1 M), 16 gave 172,762 (67, 12.7 MB, 2.9 M), 18 gave 400,554 (46,
    // 22.7 MB, 6.8 M; 17 s, 21 s, 47 s and 96 s on a shared 2-core
    // machine), two to three times the cells per two levels; a build at 24
    // did not finish within ten minutes. 14 is within the paper's trials
    // (10 to 15), builds a 10k-triangle scene in well under a minute, and
    // already holds a leaf to about 1% of that scene; deeper trees are for
    // those who set --max-depth and can wait.
    std::uint32_t max_depth = 14;
    // How cells are sampled (its own defaults are measured, sampling.h).
    visibility::SamplingConfig sampling{};
    // The renderer of the samples (raster::make_renderer): "soft" is ours
    // and deterministic everywhere.
    std::string backend = "soft";
    // TBB threads; 0: all the machine has.
    int threads = 0;
    // Merge sibling leaves with equal lists afterwards (paper 3.2.2: a
    // split that separated nothing is only a deeper walk).
    bool balance = true;
    // Called now and then from worker threads, one call at a time.
    std::function<void(const BuildProgress&)> progress;
    // Checked before every cell: when it turns true, build_tree throws
    // Error(kFailure, "interrupted").
    std::atomic<bool>* cancel = nullptr;

    // Throws kBadInput naming the field.
    void validate() const;
};

// What separation (strategy B) estimated for one cell it split: for each
// dimension the sum of the two children's estimated set sizes (kNoEstimate
// when the dimension cannot be split), and the dimension it took.
struct SeparationRecord {
    static constexpr std::uint64_t kNoEstimate = ~std::uint64_t{0};
    int face = 0;
    int depth = 0;
    std::array<std::uint64_t, kDims> estimates{};
    int chosen = 0;
};

struct DepthStats {
    double avg = 0.0;  // over leaves
    std::uint32_t max = 0;
};

// What the build did at one cell depth (before balancing): where a sampling
// schedule spends its renders. Samples taken were requested from the cache
// (rendered, or a hit); reused ones were inherited from the parent.
struct DepthCounts {
    std::size_t cells = 0;   // candidate sets computed
    std::size_t leaves = 0;  // of them, cells not split
    std::size_t point_samples_taken = 0, point_samples_reused = 0;
    std::size_t area_samples_taken = 0, area_samples_reused = 0;
    std::size_t candidates = 0;  // the cells' candidate set sizes, summed
    std::size_t render_set = 0;  // the cells' render set sizes (their parents' sets), summed
};

struct BuildStats {
    double seconds = 0.0;
    std::size_t cells = 0;   // candidate sets computed (before balancing)
    std::size_t leaves = 0;  // leaves of the final tree
    // Renders through the cache (cache.renders); separation's estimates
    // render outside it and are counted apart.
    std::size_t samples_rendered = 0;
    std::size_t estimate_sets = 0;  // separation: the children's sets it estimated
    visibility::SampleCacheStats cache;
    std::size_t peak_bytes = 0;  // the cache's peak
    double leaf_set_avg = 0.0;   // per leaf of the final tree
    std::size_t leaf_set_max = 0;
    DepthStats cell_depth;    // leaves of the final tree
    DepthStats sample_depth;  // leaves of the final tree
    // Balancing: splits removed and the leaves' depths before and after.
    std::size_t splits_removed = 0;
    DepthStats depth_before, depth_after;
    // Per cell depth 0 .. the deepest computed, separation's estimates left out.
    std::vector<DepthCounts> by_depth;
    // A debug record of separation's choices: the first kSeparationRecords
    // split cells in depth-first pre-order (face by face).
    static constexpr std::size_t kSeparationRecords = 256;
    std::vector<SeparationRecord> separation;
};

// The tree of `scene` (paper section 3): six roots over visibility::root_box,
// root f the direction face f.
[[nodiscard]] Tree5D build_tree(const scene::Scene& scene, const BuildConfig& config,
                                BuildStats* stats = nullptr);

}  // namespace rc5d::kdtree5d
