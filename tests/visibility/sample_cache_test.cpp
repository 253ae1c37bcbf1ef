// The sample cache (paper 3.2.3) against rendering: what a hit returns is
// bit for bit what the requesting cell would have rendered, the V ⊆ R' ⊆ R
// rule refuses what it must, a small tree gives the same candidate sets with
// the cache, without it and on one or two threads, and every byte is freed
// when the tree's cells are done.
#include "visibility/sample_cache.h"

#include <gtest/gtest.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "candidate_check.h"
#include "raster/soft_renderer.h"

namespace rc5d::visibility {
namespace {

using testing::Digest;
using testing::digest;

using raster::ItemBuffer;
using raster::ItemSet;
using raster::SoftRenderer;
using testing::NamedScene;
using testing::root_box;
using testing::RootBox;
using testing::test_scenes;

// A small tree ---------------------------------------------------------------------------

// A cell of the tree, its candidate set and its Hold on the cache.
struct TreeCell {
    Cell5D cell;
    std::size_t parent = 0;  // index in the tree; the root is its own
    int depth = 0;
    CandidateSet set;
    SampleCache::Hold hold;
};

// Every cell of the +X root's tree to `depth`, splitting dimension
// (depth + seed) % 5 at each level (a naive subdivision, paper 3.2.2), level
// by level on `threads` threads, every cell's samples through `cache`. A
// level's Holds are released once the next level has inherited from them,
// the last level's at once (leaves), or all at the end. Returns each cell's
// digest, in tree order; `inherited_reuse` counts the samples cells took
// from their parents (inherit(), not the cache).
enum class Release { kAfterChildren, kAtTheEnd };

std::vector<Digest> run_tree(const NamedScene& s, SampleCache& cache, int depth, int threads,
                             int seed = 0, Release release = Release::kAfterChildren,
                             std::size_t* inherited_reuse = nullptr) {
    const RootBox root = root_box(s.scene);
    std::vector<TreeCell> tree;
    tree.push_back({Cell5D::root(DirectionFace{0}, root.lo, root.hi), 0, 0, {}, {}});
    const SamplingConfig config;
    tbb::enumerable_thread_specific<SoftRenderer> renderers;
    tbb::task_arena arena(threads);
    std::size_t level_begin = 0, level_end = 1;
    for (int level = 0; level <= depth; ++level) {
        arena.execute([&] {
            tbb::parallel_for(level_begin, level_end, [&](std::size_t k) {
                TreeCell& c = tree[k];
                const bool is_root = k == 0;
                const std::vector<std::uint32_t>& render_set =
                    is_root ? s.all : tree[c.parent].set.ids;
                const InheritedSamples inherited =
                    is_root ? InheritedSamples{} : inherit(tree[c.parent].set.samples, c.cell);
                SampleCache::CellResult r = cache.candidate_set(
                    s.scene, c.cell, render_set, inherited, config, renderers.local());
                c.set = std::move(r.set);
                c.hold = std::move(r.hold);
            });
        });
        // The parents' samples are inherited: release them.
        if (level > 0 && release == Release::kAfterChildren) {
            for (std::size_t k = 0; k < level_begin; ++k) tree[k].hold.release();
        }
        if (level == depth) break;
        const std::size_t next_begin = tree.size();
        for (std::size_t k = level_begin; k < level_end; ++k) {
            const Dim dim = Dim((level + seed) % kDims);
            if (!tree[k].cell.can_split(dim)) continue;
            for (const Cell5D& child : tree[k].cell.split(dim)) {
                tree.push_back({child, k, level + 1, {}, {}});
            }
        }
        level_begin = next_begin;
        level_end = tree.size();
    }
    for (TreeCell& c : tree) c.hold.release();
    if (inherited_reuse != nullptr) {
        for (const TreeCell& c : tree) {
            *inherited_reuse += c.set.stats.point_samples_reused + c.set.stats.area_samples_reused;
        }
    }
    std::vector<Digest> out;
    for (const TreeCell& c : tree) out.push_back(digest(c.set));
    return out;
}

void print_stats(const char* what, std::size_t cells, const SampleCacheStats& st) {
    std::printf(
        "%s: %zu cells, %zu requests, %zu hits within a branch, %zu across branches, %zu "
        "renders (%zu refused by V in R' in R, %zu duplicates), restrictions refused: %zu "
        "angular, %zu spatial; peak %.1f KiB\n",
        what, cells, st.requests, st.hits_within_branch, st.hits_across_branches, st.renders,
        st.rule_misses, st.duplicate_renders, st.angular_refusals, st.spatial_refusals,
        double(st.peak_bytes) / 1024.0);
}

const NamedScene& rooms() { return test_scenes().front(); }

TEST(SampleCache, FreesEveryByteWhenTheTreesCellsAreDone) {
    const RootBox root = root_box(rooms().scene);
    for (const Release release : {Release::kAfterChildren, Release::kAtTheEnd}) {
        SampleCache cache(root.lo, root.hi);
        std::size_t inherited = 0;
        const std::vector<Digest> sets = run_tree(rooms(), cache, 6, 1, 0, release, &inherited);
        const SampleCacheStats st = cache.stats();
        std::printf("%zu samples inherited from parents besides the cache's requests\n", inherited);
        print_stats(release == Release::kAfterChildren
                        ? "rooms, depth 6, cells released when their children are done"
                        : "rooms, depth 6, every cell held to the end",
                    sets.size(), st);
        EXPECT_GT(st.peak_bytes, 0u);
        EXPECT_GT(st.hits_within_branch + st.hits_across_branches, 0u);
        EXPECT_EQ(st.requests, st.hits_within_branch + st.hits_across_branches + st.renders);
        EXPECT_EQ(st.bytes, 0u);
        EXPECT_EQ(st.entries, 0u);
    }
}

TEST(SampleCache, DisabledGivesTheSameCandidateSetsRenderingEveryRequest) {
    const RootBox root = root_box(rooms().scene);
    SampleCache cached(root.lo, root.hi);
    SampleCache uncached(root.lo, root.hi, SampleCacheConfig{.enabled = false});
    const std::vector<Digest> a = run_tree(rooms(), cached, 4, 1, 1);
    const std::vector<Digest> b = run_tree(rooms(), uncached, 4, 1, 1);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(a[k] == b[k]) << "cell " << k;
    const SampleCacheStats on = cached.stats(), off = uncached.stats();
    EXPECT_EQ(off.renders, off.requests);
    EXPECT_EQ(off.hits_within_branch + off.hits_across_branches, 0u);
    EXPECT_EQ(off.peak_bytes, 0u);
    EXPECT_EQ(on.requests, off.requests);
    EXPECT_LT(on.renders, off.renders);
}

TEST(SampleCache, SameCandidateSetsForOneAndTwoThreadsSharingTheCache) {
    const RootBox root = root_box(rooms().scene);
    SampleCache one_cache(root.lo, root.hi), two_cache(root.lo, root.hi);
    const std::vector<Digest> one = run_tree(rooms(), one_cache, 4, 1, 2);
    const std::vector<Digest> two = run_tree(rooms(), two_cache, 4, 2, 2);
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t k = 0; k < one.size(); ++k) EXPECT_TRUE(one[k] == two[k]) << "cell " << k;
    EXPECT_EQ(two_cache.stats().bytes, 0u);
}

// Hits against fresh renders ---------------------------------------------------------------

// Passes every request to the cell's cache source and renders it afresh with
// the cell's render set beside it: the two must be equal bit for bit.
class FreshCheckingSource final : public SampleSource {
public:
    FreshCheckingSource(SampleCache& cache, SampleCache::Source& inner, const ItemSet& items,
                        raster::Renderer& renderer)
        : cache_(cache), inner_(inner), items_(items), renderer_(renderer) {}

    std::shared_ptr<const PointSample> point(const PointSampleSpec& spec,
                                             const PointSampleAddress& address) override {
        const std::size_t before = hits();
        auto s = inner_.point(spec, address);
        const PointSample fresh = PointSample::render(renderer_, items_, spec, scratch_);
        EXPECT_EQ(s->grid(), fresh.grid());
        EXPECT_EQ(s->view().origin, fresh.view().origin);
        count(hits() - before, *s);
        return s;
    }
    std::shared_ptr<const AreaSample> area(const AreaSampleSpec& spec,
                                           const AreaSampleAddress& address) override {
        const std::size_t before = hits();
        auto s = inner_.area(spec, address);
        const AreaSample fresh = AreaSample::render(renderer_, items_, spec, scratch_);
        EXPECT_EQ(s->grid(), fresh.grid());
        EXPECT_EQ(s->view().box_lo, fresh.view().box_lo);
        EXPECT_EQ(s->view().box_hi, fresh.view().box_hi);
        count(hits() - before, *s);
        return s;
    }

    std::size_t hits_checked = 0, hits_that_saw_something = 0;

private:
    template <typename Sample>
    void count(std::size_t hit, const Sample& s) {
        hits_checked += hit;
        if (!s.grid().items().empty()) hits_that_saw_something += hit;
    }
    std::size_t hits() const {
        const SampleCacheStats st = cache_.stats();
        return st.hits_within_branch + st.hits_across_branches;
    }
    SampleCache& cache_;
    SampleCache::Source& inner_;
    const ItemSet& items_;
    raster::Renderer& renderer_;
    ItemBuffer scratch_;
};

TEST(SampleCache, HitsEqualFreshRendersWithTheRequestersRenderSet) {
    SoftRenderer renderer;
    const SamplingConfig config;
    std::size_t all_hits = 0;
    for (const NamedScene& s : test_scenes()) {
        std::size_t hits = 0, seeing = 0;
        const RootBox root = root_box(s.scene);
        SampleCache cache(root.lo, root.hi);
        // Three levels of a tree whose splits make neighbours share sides
        // and boundary directions (y, then u, then z).
        struct Node {
            Cell5D cell;
            CandidateSet set;
            SampleCache::Hold hold;
        };
        std::vector<Node> level;
        level.push_back({Cell5D::root(DirectionFace{0}, root.lo, root.hi), {}, {}});
        const std::vector<std::uint32_t>* render_set = &s.all;
        std::vector<Node> parents;
        for (const Dim dim : {Dim::kY, Dim::kU, Dim::kZ, Dim::kV}) {
            for (std::size_t k = 0; k < level.size(); ++k) {
                Node& n = level[k];
                const Node* parent = parents.empty() ? nullptr : &parents[k / 2];
                render_set = parent == nullptr ? &s.all : &parent->set.ids;
                const InheritedSamples inherited =
                    parent == nullptr ? InheritedSamples{} : inherit(parent->set.samples, n.cell);
                const ItemSet items(s.scene, *render_set);
                SampleCache::Source source(cache, n.cell, *render_set, items, renderer);
                FreshCheckingSource checking(cache, source, items, renderer);
                n.set = candidate_set(s.scene, n.cell, *render_set, inherited, config, checking,
                                      root.lo, root.hi);
                n.hold = source.hold(n.set.samples);
                hits += checking.hits_checked;
                seeing += checking.hits_that_saw_something;
            }
            std::vector<Node> children;
            for (const Node& n : level) {
                for (const Cell5D& c : n.cell.split(dim)) children.push_back({c, {}, {}});
            }
            parents = std::move(level);
            level = std::move(children);
        }
        std::printf("%s: %zu hits checked against fresh renders, %zu of them seeing something\n",
                    s.name.c_str(), hits, seeing);
        all_hits += seeing;
    }
    EXPECT_GT(all_hits, 0u);
}

// The V ⊆ R' ⊆ R rule ----------------------------------------------------------------------

// The first point- and area-sample requests of a cell, as candidate_set
// makes them, whose samples saw something.
struct Requests {
    std::optional<std::pair<PointSampleSpec, PointSampleAddress>> point;
    std::optional<std::pair<AreaSampleSpec, AreaSampleAddress>> area;
};

class RecordingSource final : public SampleSource {
public:
    RecordingSource(const ItemSet& items, raster::Renderer& renderer) : inner_(renderer, items) {}
    std::shared_ptr<const PointSample> point(const PointSampleSpec& spec,
                                             const PointSampleAddress& address) override {
        auto got = inner_.point(spec, address);
        if (!requests.point && !got->items().empty()) requests.point.emplace(spec, address);
        return got;
    }
    std::shared_ptr<const AreaSample> area(const AreaSampleSpec& spec,
                                           const AreaSampleAddress& address) override {
        auto got = inner_.area(spec, address);
        if (!requests.area && !got->items().empty()) requests.area.emplace(spec, address);
        return got;
    }
    Requests requests;

private:
    RenderingSampleSource inner_;
};

template <typename Sample>
std::vector<std::uint32_t> visible_ids(const Sample& s) {
    std::vector<std::uint32_t> ids;
    for (const raster::ItemCount& c : s.items()) ids.push_back(c.id);
    return ids;
}

// One request of a sample through a fresh Source with `render_set`: whether
// it hit, and whether it equals a fresh render with that set.
struct Outcome {
    bool hit = false;
    bool equals_fresh = false;
    std::vector<std::uint32_t> visible;
};

template <typename Spec, typename Address>
Outcome request(SampleCache& cache, const NamedScene& s, const Cell5D& cell,
                const std::vector<std::uint32_t>& render_set, const Spec& spec,
                const Address& address, raster::Renderer& renderer,
                std::vector<SampleCache::Hold>& holds) {
    const ItemSet items(s.scene, render_set);
    SampleCache::Source source(cache, cell, render_set, items, renderer);
    const std::size_t renders = cache.stats().renders;
    Outcome out;
    ItemBuffer scratch;
    CellSamples held;
    if constexpr (std::is_same_v<Spec, PointSampleSpec>) {
        const auto got = source.point(spec, address);
        out.equals_fresh =
            got->grid() == PointSample::render(renderer, items, spec, scratch).grid();
        out.visible = visible_ids(*got);
        held.points.push_back({got, {}});
    } else {
        const auto got = source.area(spec, address);
        out.equals_fresh = got->grid() == AreaSample::render(renderer, items, spec, scratch).grid();
        out.visible = visible_ids(*got);
        held.areas.push_back({got, {}});
    }
    out.hit = cache.stats().renders == renders;
    holds.push_back(source.hold(held));
    return out;
}

template <typename Spec, typename Address>
void expect_rule(const NamedScene& s, const Cell5D& cell, const Spec& spec, const Address& address,
                 const char* kind) {
    SoftRenderer renderer;
    const RootBox root = root_box(s.scene);
    {
        // R = every triangle; V what it saw.
        SampleCache cache(root.lo, root.hi);
        std::vector<SampleCache::Hold> holds;  // (a Hold must not outlive its cache)
        const Outcome first = request(cache, s, cell, s.all, spec, address, renderer, holds);
        ASSERT_FALSE(first.hit) << kind;
        ASSERT_FALSE(first.visible.empty()) << kind;
        // R' = R, another copy: V ⊆ R' ⊆ R, a hit.
        const std::vector<std::uint32_t> copy = s.all;
        const Outcome same = request(cache, s, cell, copy, spec, address, renderer, holds);
        EXPECT_TRUE(same.hit) << kind;
        EXPECT_TRUE(same.equals_fresh) << kind;
        // R' lacks a visible item: a miss, which renders what R' gives.
        std::vector<std::uint32_t> lacking = s.all;
        lacking.erase(std::find(lacking.begin(), lacking.end(), first.visible.front()));
        const std::size_t rule_misses = cache.stats().rule_misses;
        const Outcome without = request(cache, s, cell, lacking, spec, address, renderer, holds);
        EXPECT_FALSE(without.hit) << kind;
        EXPECT_TRUE(without.equals_fresh) << kind;
        EXPECT_EQ(cache.stats().rule_misses, rule_misses + 1) << kind;
        holds.clear();
        EXPECT_EQ(cache.stats().bytes, 0u) << kind;
    }
    {
        // R = V and one triangle it did not see.
        SampleCache cache(root.lo, root.hi);
        std::vector<SampleCache::Hold> holds;
        std::vector<std::uint32_t> all_visible;
        {
            SampleCache probe(root.lo, root.hi);
            all_visible = request(probe, s, cell, s.all, spec, address, renderer, holds).visible;
            holds.clear();
        }
        std::vector<std::uint32_t> unseen;
        std::set_difference(s.all.begin(), s.all.end(), all_visible.begin(), all_visible.end(),
                            std::back_inserter(unseen));
        ASSERT_GE(unseen.size(), 2u) << kind;
        std::vector<std::uint32_t> r = all_visible;
        r.insert(std::upper_bound(r.begin(), r.end(), unseen[0]), unseen[0]);
        const Outcome base = request(cache, s, cell, r, spec, address, renderer, holds);
        ASSERT_FALSE(base.hit) << kind;
        EXPECT_EQ(base.visible, all_visible) << kind;
        // R' = V ⊆ R: a hit.
        const Outcome subset = request(cache, s, cell, all_visible, spec, address, renderer, holds);
        EXPECT_TRUE(subset.hit) << kind;
        EXPECT_TRUE(subset.equals_fresh) << kind;
        // R' has an item outside R: a miss, though V ⊆ R'.
        std::vector<std::uint32_t> outside = all_visible;
        outside.insert(std::upper_bound(outside.begin(), outside.end(), unseen[1]), unseen[1]);
        const Outcome extra = request(cache, s, cell, outside, spec, address, renderer, holds);
        EXPECT_FALSE(extra.hit) << kind;
        EXPECT_TRUE(extra.equals_fresh) << kind;
        holds.clear();
        EXPECT_EQ(cache.stats().bytes, 0u) << kind;
    }
}

TEST(SampleCache, HitOnlyWhenTheRenderSetHoldsWhatTheSampleSawAndLiesWithinItsOwn) {
    SoftRenderer renderer;
    for (const NamedScene& s : test_scenes()) {
        const RootBox root = root_box(s.scene);
        // Inside the root box, so that the samples of its sides see something.
        const Cell5D cell =
            Cell5D::root(DirectionFace{0}, root.lo, root.hi).split(Dim::kX)[0].split(Dim::kY)[0];
        const ItemSet items(s.scene, s.all);
        RecordingSource recording(items, renderer);
        (void)candidate_set(s.scene, cell, s.all, {}, SamplingConfig{}, recording, root.lo,
                            root.hi);
        ASSERT_TRUE(recording.requests.point && recording.requests.area);
        expect_rule(s, cell, recording.requests.point->first, recording.requests.point->second,
                    "point-sample");
        expect_rule(s, cell, recording.requests.area->first, recording.requests.area->second,
                    "area-sample");
    }
}

// Keys -------------------------------------------------------------------------------------

// Every request's address names the spec's coordinates: the root's bounds
// halved to the address give the spec's doubles exactly.
class AddressCheckingSource final : public SampleSource {
public:
    AddressCheckingSource(const RootBox& root, const ItemSet& items, raster::Renderer& renderer)
        : root_(root), inner_(renderer, items) {}
    std::shared_ptr<const PointSample> point(const PointSampleSpec& spec,
                                             const PointSampleAddress& a) override {
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(spec.origin[k], at(root_.lo[k], root_.hi[k], a.origin[std::size_t(k)]));
        }
        EXPECT_EQ(spec.u0, at(-1.0, 1.0, {a.u.level, a.u.index}));
        EXPECT_EQ(spec.u1, at(-1.0, 1.0, {a.u.level, a.u.index + 1}));
        EXPECT_EQ(spec.v0, at(-1.0, 1.0, {a.v.level, a.v.index}));
        EXPECT_EQ(spec.v1, at(-1.0, 1.0, {a.v.level, a.v.index + 1}));
        ++checked;
        return inner_.point(spec, a);
    }
    std::shared_ptr<const AreaSample> area(const AreaSampleSpec& spec,
                                           const AreaSampleAddress& a) override {
        for (int k = 0; k < 3; ++k) {
            const DyadicInterval d = a.box[std::size_t(k)];
            EXPECT_EQ(spec.box_lo[k], at(root_.lo[k], root_.hi[k], {d.level, d.index}));
            EXPECT_EQ(spec.box_hi[k], at(root_.lo[k], root_.hi[k], {d.level, d.index + 1}));
        }
        EXPECT_EQ(spec.u, at(-1.0, 1.0, a.u));
        EXPECT_EQ(spec.v, at(-1.0, 1.0, a.v));
        ++checked;
        return inner_.area(spec, a);
    }
    std::size_t checked = 0;

private:
    static double at(double lo, double hi, DyadicPoint p) {
        return tile_bound(lo, hi, int(p.index), 1 << p.level);
    }
    RootBox root_;
    RenderingSampleSource inner_;
};

TEST(SampleAddress, NamesTheSpecsCoordinatesExactly) {
    rc5d::testing::TestRng rng(501);
    SoftRenderer renderer;
    SamplingConfig config;
    config.resolution = 16;  // the addresses, not the pictures
    const NamedScene& s = rooms();
    const RootBox root = root_box(s.scene);
    const ItemSet items(s.scene, s.all);
    AddressCheckingSource checking(root, items, renderer);
    for (int k = 0; k < 30; ++k) {
        const Cell5D cell = testing::random_cell(root, rng, int(rng.below(20)));
        (void)candidate_set(s.scene, cell, s.all, {}, config, checking, root.lo, root.hi);
    }
    // And the parallel inset on narrow ranges: a cell 14 u-splits from 0.
    Cell5D narrow = Cell5D::root(DirectionFace{2}, root.lo, root.hi);
    for (int k = 0; k < 14; ++k) narrow = narrow.split(Dim::kU)[k == 0 ? 1 : 0];
    (void)candidate_set(s.scene, narrow, s.all, {}, config, checking, root.lo, root.hi);
    EXPECT_GT(checking.checked, 0u);
}

TEST(SampleKey, OnePointOneKeyAtAnyLevel) {
    PointSampleSpec spec;
    PointSampleAddress a, b;
    a.origin = {dyadic_point(1, 1), dyadic_point(0, 0), dyadic_point(0, 1)};
    b.origin = {DyadicPoint{3, 4}, DyadicPoint{2, 0}, DyadicPoint{5, 32}};  // not in lowest terms
    EXPECT_EQ(sample_key(spec, a), sample_key(spec, b));
    EXPECT_EQ(dyadic_point(3, 4), (DyadicPoint{1, 1}));
    b.origin[0] = DyadicPoint{3, 5};
    EXPECT_FALSE(sample_key(spec, a) == sample_key(spec, b));
    // Intervals keep their level: [0, 1/2] is not [0, 1].
    a = {};
    b = {};
    b.u = DyadicInterval{1, 0};
    EXPECT_FALSE(sample_key(spec, a) == sample_key(spec, b));
}

}  // namespace
}  // namespace rc5d::visibility
