#include "kdtree5d/build.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>

#include "common/check.h"
#include "common/error.h"
#include "raster/renderer.h"
#include "visibility/root_box.h"

namespace rc5d::kdtree5d {

void BuildConfig::validate() const {
    if (max_depth > 5 * kMaxDyadicLevel) {
        throw_bad_input("max_depth", "must be at most " + std::to_string(5 * kMaxDyadicLevel));
    }
    if (threads < 0) throw_bad_input("threads", "must be at least 0");
    sampling.validate();
}

namespace {

// A subtree as the build makes it: owned children, a leaf's list in place.
// Flattened into Tree5D once, in pre-order, after balancing.
struct Built {
    std::uint8_t dim = Node::kLeaf;
    std::uint8_t sample_depth = 0;
    std::vector<std::uint32_t> ids;  // a leaf's candidates
    std::array<std::unique_ptr<Built>, 2> child;
    std::optional<SeparationRecord> separation;
    [[nodiscard]] bool leaf() const { return dim == Node::kLeaf; }
};

using RendererPtr = std::unique_ptr<raster::Renderer>;

class Builder {
public:
    Builder(const scene::Scene& scene, const BuildConfig& config, const visibility::RootBox& box)
        : scene_(scene), config_(config), box_(box), cache_(box.lo, box.hi), renderers_([&config] {
              return raster::make_renderer(config.backend);
          }) {
        estimate_config_ = config.sampling;
        // Separation's limited sampling (3.2.2 B): the corners only, at a
        // low resolution, enough to rank five splits, not to find a set.
        estimate_config_.sample_depth = 0;
        estimate_config_.min_sample_depth = 0;
        estimate_config_.resolution = std::max(config.sampling.tiles, 16);
        estimate_config_.min_resolution =
            std::min(estimate_config_.resolution, config.sampling.min_resolution);
    }

    std::unique_ptr<Built> root(int face) {
        check_cancel();
        const Cell5D cell = Cell5D::root(DirectionFace{face}, box_.lo, box_.hi);
        std::vector<std::uint32_t> all(scene_.triangle_count());
        std::iota(all.begin(), all.end(), 0u);
        auto result = compute(cell, all, {});
        return grow(cell, 0, std::move(result));
    }

    [[nodiscard]] visibility::SampleCacheStats cache_stats() const { return cache_.stats(); }
    [[nodiscard]] std::size_t cells() const { return cells_.load(); }
    [[nodiscard]] std::size_t estimates() const { return estimates_.load(); }
    [[nodiscard]] std::vector<DepthCounts> by_depth() const {
        const std::lock_guard lock(depth_mutex_);
        return by_depth_;
    }

private:
    void check_cancel() const {
        if (config_.cancel != nullptr && config_.cancel->load()) {
            throw Error(ErrorKind::kFailure, "interrupted");
        }
    }

    visibility::SampleCache::CellResult compute(const Cell5D& cell,
                                                std::span<const std::uint32_t> render_set,
                                                const visibility::InheritedSamples& inherited) {
        // The renderer is this thread's; candidate_set spawns no tasks, so no
        // other task of this thread can use it meanwhile.
        raster::Renderer& renderer = *renderers_.local();
        auto result =
            cache_.candidate_set(scene_, cell, render_set, inherited, config_.sampling, renderer);
        ++cells_;
        --queued_;
        const visibility::CandidateStats& c = result.set.stats;
        const auto depth = std::size_t(visibility::cell_depth(cell));
        const std::lock_guard lock(depth_mutex_);
        if (by_depth_.size() <= depth) by_depth_.resize(depth + 1);
        DepthCounts& d = by_depth_[depth];
        ++d.cells;
        d.point_samples_taken += c.point_samples_taken;
        d.point_samples_reused += c.point_samples_reused;
        d.area_samples_taken += c.area_samples_taken;
        d.area_samples_reused += c.area_samples_reused;
        d.candidates += result.set.ids.size();
        d.render_set += render_set.size();
        return result;
    }

    void count_leaf(int depth) {
        const std::lock_guard lock(depth_mutex_);
        ++by_depth_.at(std::size_t(depth)).leaves;
    }

    void report(bool leaf, int depth, std::size_t set_size) {
        if (leaf) {
            ++leaves_;
            // Fixed point, 2^kShareBits a root: exact, whatever the order.
            if (depth <= kShareBits) done_volume_ += std::uint64_t{1} << (kShareBits - depth);
        } else {
            queued_ += 2;
        }
        if (!config_.progress) return;
        // Read under the lock, so that the calls see the counts grow.
        const std::lock_guard lock(progress_mutex_);
        const std::size_t samples = cache_.stats().renders;
        const double share = double(done_volume_.load()) / (6.0 * double(std::uint64_t{1} << kShareBits));
        config_.progress(BuildProgress{cells_.load(), leaves_.load(), queued_.load(), set_size,
                                       samples, share});
    }

    // Paper 3.2.2: which dimension to split `cell` in, or none (a leaf).
    std::optional<Dim> choose(const Cell5D& cell, int depth, const visibility::CandidateSet& set,
                              std::optional<SeparationRecord>* record) {
        if (std::uint32_t(depth) >= config_.max_depth) return std::nullopt;
        // Naive and size cycle x, y, z, u, v with depth, as Arvo and Kirk do,
        // so that every dimension halves once per five levels.
        const Dim cyclic = Dim(depth % kDims);
        switch (config_.strategy) {
            case Strategy::kNaive:
                break;
            case Strategy::kSize:
                if (set.ids.size() <= config_.max_candidates) return std::nullopt;
                break;
            case Strategy::kSeparation: {
                if (set.ids.size() <= config_.max_candidates) return std::nullopt;
                SeparationRecord r;
                r.face = cell.face.face;
                r.depth = depth;
                std::optional<Dim> best;
                raster::Renderer& renderer = *renderers_.local();
                for (int d = 0; d < kDims; ++d) {
                    check_cancel();  // ten candidate sets: keep cancelling prompt
                    r.estimates[std::size_t(d)] = SeparationRecord::kNoEstimate;
                    if (!cell.can_split(Dim(d))) continue;
                    std::uint64_t sum = 0;
                    for (const Cell5D& child : cell.split(Dim(d))) {
                        // Direct renders, not through the cache: the
                        // estimate's low-resolution samples serve no cell.
                        sum +=
                            visibility::candidate_set(scene_, child, set.ids, {}, estimate_config_,
                                                      renderer, box_.lo, box_.hi)
                                .ids.size();
                        ++estimates_;
                    }
                    r.estimates[std::size_t(d)] = sum;
                    // Ties go to the lower dimension.
                    if (!best || sum < r.estimates[std::size_t(int(*best))]) best = Dim(d);
                }
                if (!best) return std::nullopt;
                r.chosen = int(*best);
                *record = r;
                return best;
            }
        }
        if (!cell.can_split(cyclic)) return std::nullopt;
        return cyclic;
    }

    std::unique_ptr<Built> grow(const Cell5D& cell, int depth,
                                visibility::SampleCache::CellResult result) {
        auto node = std::make_unique<Built>();
        node->sample_depth = std::uint8_t(std::clamp(result.set.stats.max_sample_depth, 0, 255));
        const std::optional<Dim> dim = choose(cell, depth, result.set, &node->separation);
        if (!dim) {
            count_leaf(depth);
            result.hold.release();
            node->ids = std::move(result.set.ids);
            report(true, depth, node->ids.size());
            return node;
        }
        report(false, depth, result.set.ids.size());
        node->dim = std::uint8_t(int(*dim));
        const std::array<Cell5D, 2> halves = cell.split(*dim);
        std::array<visibility::InheritedSamples, 2> inherited;
        for (int s = 0; s < 2; ++s) {
            inherited[std::size_t(s)] =
                visibility::inherit(result.set.samples, halves[std::size_t(s)]);
            cache_.count_refusals(inherited[std::size_t(s)]);
        }
        // Memory bound: the children have what they keep; the parent's
        // references go, and the cache frees what no other cell holds.
        result.hold.release();
        result.set.samples = {};
        const std::vector<std::uint32_t> render_set = std::move(result.set.ids);
        const auto child = [&](int s) {
            check_cancel();
            auto r = compute(halves[std::size_t(s)], render_set, inherited[std::size_t(s)]);
            inherited[std::size_t(s)] = {};
            node->child[std::size_t(s)] = grow(halves[std::size_t(s)], depth + 1, std::move(r));
        };
        tbb::parallel_invoke([&] { child(0); }, [&] { child(1); });
        return node;
    }

    const scene::Scene& scene_;
    const BuildConfig& config_;
    visibility::RootBox box_;
    visibility::SamplingConfig estimate_config_;
    visibility::SampleCache cache_;
    tbb::enumerable_thread_specific<RendererPtr> renderers_;
    std::atomic<std::size_t> cells_{0}, leaves_{0}, estimates_{0};
    // Cells still to be computed: the six roots at first; a split adds its
    // two children before either is computed, a computed set takes one off.
    std::atomic<std::size_t> queued_{6};
    // The volume of the leaves decided, 2^kShareBits per root (a leaf
    // deeper than kShareBits adds less than a 2^-kShareBits share: nothing).
    static constexpr int kShareBits = 58;
    std::atomic<std::uint64_t> done_volume_{0};
    std::mutex progress_mutex_;
    mutable std::mutex depth_mutex_;
    std::vector<DepthCounts> by_depth_;  // by cell depth
};

// Balancing (paper 3.2.2) -------------------------------------------------------------

// Merges, bottom-up, inner nodes whose two children are leaves with equal
// lists; a merge can make the parent's parent mergeable in turn.
std::size_t balance(Built& node) {
    if (node.leaf()) return 0;
    std::size_t removed = balance(*node.child[0]) + balance(*node.child[1]);
    Built& a = *node.child[0];
    Built& b = *node.child[1];
    if (a.leaf() && b.leaf() && a.ids == b.ids) {
        node.dim = Node::kLeaf;
        // The shallower sampling of the two is what the merged set is sure of.
        node.sample_depth = std::min(a.sample_depth, b.sample_depth);
        node.ids = std::move(a.ids);
        node.child = {};
        node.separation.reset();
        ++removed;
    }
    return removed;
}

struct DepthAccumulator {
    double sum = 0.0, sample_sum = 0.0, set_sum = 0.0;
    std::size_t leaves = 0, set_max = 0;
    std::uint32_t max = 0, sample_max = 0;
    void add(const Built& node, std::uint32_t depth) {
        if (node.leaf()) {
            ++leaves;
            sum += depth;
            max = std::max(max, depth);
            sample_sum += node.sample_depth;
            sample_max = std::max<std::uint32_t>(sample_max, node.sample_depth);
            set_sum += double(node.ids.size());
            set_max = std::max(set_max, node.ids.size());
            return;
        }
        add(*node.child[0], depth + 1);
        add(*node.child[1], depth + 1);
    }
    [[nodiscard]] DepthStats depth() const {
        return {leaves == 0 ? 0.0 : sum / double(leaves), max};
    }
    [[nodiscard]] DepthStats samples() const {
        return {leaves == 0 ? 0.0 : sample_sum / double(leaves), sample_max};
    }
};

void collect_separation(const Built& node, std::vector<SeparationRecord>& out) {
    if (node.leaf() || out.size() >= BuildStats::kSeparationRecords) return;
    if (node.separation) out.push_back(*node.separation);
    collect_separation(*node.child[0], out);
    collect_separation(*node.child[1], out);
}

// Pre-order, lower child first; a list is stored at its first occurrence
// and shared by every later leaf with the same set (DESIGN.md, Determinism).
class Flattener {
public:
    explicit Flattener(Tree5D& tree) : tree_(tree) {}
    std::uint32_t add(const Built& built) {
        const auto index = std::uint32_t(tree_.nodes.size());
        tree_.nodes.emplace_back();
        if (built.leaf()) {
            const auto [it, inserted] =
                lists_.try_emplace(built.ids, std::uint32_t(tree_.lists.size()));
            if (inserted) tree_.lists.push_back(built.ids);
            Node& n = tree_.nodes[index];
            n.sample_depth = built.sample_depth;
            n.list = it->second;
            return index;
        }
        const std::uint32_t lower = add(*built.child[0]);
        const std::uint32_t upper = add(*built.child[1]);
        Node& n = tree_.nodes[index];
        n.dim = built.dim;
        n.child[0] = lower;
        n.child[1] = upper;
        return index;
    }

private:
    Tree5D& tree_;
    std::map<std::vector<std::uint32_t>, std::uint32_t> lists_;
};

BuildParameters parameters_of(const BuildConfig& c) {
    BuildParameters p;
    p.strategy = c.strategy;
    p.max_candidates = c.max_candidates;
    p.max_depth = c.max_depth;
    const visibility::SamplingConfig& s = c.sampling;
    p.sample_depth = std::uint32_t(s.sample_depth);
    p.min_sample_depth = std::uint32_t(s.min_sample_depth);
    p.sample_depth_fall = std::uint32_t(s.sample_depth_fall);
    p.resolution = std::uint32_t(s.resolution);
    p.min_resolution = std::uint32_t(s.min_resolution);
    p.resolution_fall = std::uint32_t(s.resolution_fall);
    p.tiles = std::uint32_t(s.tiles);
    p.error_threshold = s.error_threshold;
    p.point_depth = std::uint32_t(s.point_depth);
    p.minor_depth_drop = std::uint32_t(s.minor_depth_drop);
    p.backend = c.backend;
    p.balanced = c.balance;
    return p;
}

}  // namespace

Tree5D build_tree(const scene::Scene& scene, const BuildConfig& config, BuildStats* stats) {
    config.validate();
    const auto start = std::chrono::steady_clock::now();
    const visibility::RootBox box = visibility::root_box(scene);
    // Fails here, before any work, when the backend cannot start.
    (void)raster::make_renderer(config.backend);

    Builder builder(scene, config, box);
    std::array<std::unique_ptr<Built>, 6> roots;
    tbb::task_arena arena(config.threads == 0 ? tbb::task_arena::automatic : config.threads);
    arena.execute([&] {
        tbb::parallel_for(0, 6, [&](int face) { roots[std::size_t(face)] = builder.root(face); });
    });

    BuildStats s;
    DepthAccumulator before;
    for (const auto& r : roots) before.add(*r, 0);
    for (const auto& r : roots) collect_separation(*r, s.separation);
    if (config.balance) {
        for (auto& r : roots) s.splits_removed += balance(*r);
    }
    DepthAccumulator after;
    for (const auto& r : roots) after.add(*r, 0);

    Tree5D tree;
    tree.scene_hash = scene.hash();
    tree.triangle_count = scene.triangle_count();
    tree.root_lo = box.lo;
    tree.root_hi = box.hi;
    tree.parameters = parameters_of(config);
    Flattener flat(tree);
    for (int f = 0; f < 6; ++f) tree.roots[std::size_t(f)] = flat.add(*roots[std::size_t(f)]);

    if (stats != nullptr) {
        s.cells = builder.cells();
        s.leaves = after.leaves;
        s.cache = builder.cache_stats();
        s.samples_rendered = s.cache.renders;
        s.estimate_sets = builder.estimates();
        s.peak_bytes = s.cache.peak_bytes;
        s.leaf_set_avg = after.leaves == 0 ? 0.0 : after.set_sum / double(after.leaves);
        s.leaf_set_max = after.set_max;
        s.cell_depth = after.depth();
        s.sample_depth = after.samples();
        s.depth_before = before.depth();
        s.depth_after = after.depth();
        s.by_depth = builder.by_depth();
        s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        *stats = std::move(s);
    }
    return tree;
}

}  // namespace rc5d::kdtree5d
