// Candidate sets of single cells (paper 3.3) against independent truth: every
// sampled candidate has a ray of the cell whose exact first hit among the
// render set is it (aggressive: nothing invisible), the share of random rays
// of a cell whose exact first hit over the whole scene is missing (false
// exclusion) is small and falls with denser sampling, inherited samples give
// what fresh sampling gives, and the sets do not depend on threads or SIMD
// targets.
#include "visibility/sampling.h"

#include <gtest/gtest.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "candidate_check.h"
#include "raster/soft_renderer.h"
#include "sample_check.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "tracer/bvh.h"
#include "tracer/nearest_hit.h"
#include "visibility/box_overlap.h"

namespace rc5d::visibility {
namespace {

using testing::Digest;
using testing::digest;

using raster::ItemBuffer;
using raster::ItemSet;
using raster::SoftConfig;
using raster::SoftRenderer;
using rc5d::testing::TestRng;

using testing::false_exclusion;
using testing::fresh_set;
using testing::measure;
using testing::Measurement;
using testing::NamedScene;
using testing::random_cell;
using testing::root_box;
using testing::RootBox;
using testing::test_scenes;

// The quad error ---------------------------------------------------------------------------

TEST(QuadError, IsOneLessTheLeastWeightedShareOfTheCommonItems) {
    using raster::ItemCount;
    const std::vector<ItemCount> a = {{1, 30}, {2, 10}}, b = {{1, 5}, {2, 5}, {3, 10}};
    const std::vector<ItemCount> none;
    const auto err = [](const std::vector<ItemCount>& s0, const std::vector<ItemCount>& s1,
                        const std::vector<ItemCount>& s2, const std::vector<ItemCount>& s3,
                        double w = 1.0) {
        const std::array<CornerItems, 4> c = {CornerItems{s0, w}, {s1, w}, {s2, 0.5 * w}, {s3, w}};
        return quad_error(c);
    };
    EXPECT_EQ(err(a, a, a, a), 0.0);
    // ∩ = {1, 2}: a keeps 40 of 40, b 10 of 20.
    EXPECT_DOUBLE_EQ(err(a, b, a, a), 0.5);
    EXPECT_DOUBLE_EQ(err(a, b, a, a, 0.25), 0.5);  // a weight per sample cancels
    // A corner that saw nothing: ∩ is empty, the others keep nothing.
    EXPECT_EQ(err(a, a, none, a), 1.0);
    EXPECT_EQ(err(none, none, none, none), 0.0);
}

// Configuration ----------------------------------------------------------------------------

TEST(SamplingConfig, DefaultScheduleMovesFromAreaToPointSamplesAndFallsWithDepth) {
    const SamplingConfig c;
    EXPECT_NO_THROW(c.validate());
    EXPECT_GT(c.area_depth_at(0), c.point_depth_at(0));
    EXPECT_GT(c.point_depth_at(c.point_depth), c.area_depth_at(c.point_depth));
    for (int d = 0; d < 40; ++d) {
        EXPECT_LE(c.sample_depth_at(d + 1), c.sample_depth_at(d));
        EXPECT_LE(c.resolution_at(d + 1), c.resolution_at(d));
        EXPECT_GE(c.resolution_at(d), c.min_resolution);
        EXPECT_GE(c.point_depth_at(d), 0);
        EXPECT_GE(c.area_depth_at(d), 0);
    }
    EXPECT_EQ(c.resolution_at(0), c.resolution);
    EXPECT_EQ(c.sample_depth_at(0), c.sample_depth);
}

TEST(SamplingConfig, RejectsOutOfRangeFieldsNamingThem) {
    SamplingConfig c;
    c.resolution = 24;
    rc5d::testing::expect_error([&] { c.validate(); }, ErrorKind::kBadInput, {"resolution"});
    c = {};
    c.tiles = 3;
    rc5d::testing::expect_error([&] { c.validate(); }, ErrorKind::kBadInput, {"tiles"});
    c = {};
    c.error_threshold = -0.1;
    rc5d::testing::expect_error([&] { c.validate(); }, ErrorKind::kBadInput, {"error_threshold"});
}

// Aggressive: nothing invisible ------------------------------------------------------------

// The ray's origin lies on the closed box (up to its float rounding) and its
// direction in the closed rectangle of the cell's face (measured on that
// face: on the cube's edges, v = ±1, another face may claim it too).
bool is_ray_of(const Cell5D& c, const Ray& r) {
    const double slack = 1e-6;
    for (int k = 0; k < 3; ++k) {
        const double e = slack * (std::abs(c.lo[k]) + std::abs(c.hi[k]) + 1.0);
        if (r.org[k] < c.lo[k] - e || r.org[k] > c.hi[k] + e) return false;
    }
    const double along = double(r.dir[c.face.axis()]) * c.face.sign();
    if (!(along > 0.0)) return false;
    const double u = r.dir[c.face.u_axis()] / along, v = r.dir[c.face.v_axis()] / along;
    return u >= c.u0 - slack && u <= c.u1 + slack && v >= c.v0 - slack && v <= c.v1 + slack;
}

// Every candidate that does not overlap the box has a witness ray of the
// cell whose exact first hit among the render set is the candidate, or
// whose pixel lies on an edge or a tie (sample_check.h).
void expect_witnesses_hit(const NamedScene& s, const Cell5D& cell,
                          std::span<const std::uint32_t> render_set, const CandidateSet& set,
                          std::size_t& agree, std::size_t& explained, const std::string& what) {
    ASSERT_EQ(set.witnesses.size() + set.box_overlaps, set.ids.size()) << what;
    for (const Witness& w : set.witnesses) {
        ASSERT_TRUE(std::binary_search(set.ids.begin(), set.ids.end(), w.id)) << what;
        const auto v = s.scene.vertices(w.id);
        EXPECT_FALSE(triangle_overlaps_box(v[0], v[1], v[2], cell.lo, cell.hi)) << what;
        EXPECT_TRUE(is_ray_of(cell, w.ray))
            << what << ": witness of " << w.id << " org " << w.ray.org.x << "," << w.ray.org.y
            << "," << w.ray.org.z << " dir " << w.ray.dir.x << "," << w.ray.dir.y << ","
            << w.ray.dir.z << " box " << cell.lo.x << "," << cell.lo.y << "," << cell.lo.z << " "
            << cell.hi.x << "," << cell.hi.y << "," << cell.hi.z << " face " << cell.face.face
            << " uv " << cell.u0 << "," << cell.u1 << "," << cell.v0 << "," << cell.v1
            << (w.area ? " area" : " point");
        const std::uint32_t truth = tracer::nearest_hit(s.scene, render_set, w.ray).id;
        if (truth == w.id) {
            ++agree;
            continue;
        }
        // Explain it in the sample's render (pixel_check.h).
        std::string why;
        bool ok = false;
        if (w.area) {
            const AreaSample& a = *set.samples.areas[w.sample].sample;
            const TileGrid& g = a.grid();
            const testing::SampleCheck check(s.scene, a.view(), g.window().tiles_x * g.tile_width(),
                                             g.window().tiles_y * g.tile_height());
            ok = check.explained(w.id, truth, w.i + g.window().x0 * g.tile_width(),
                                 w.j + g.window().y0 * g.tile_height(), &why);
        } else {
            const PointSample& p = *set.samples.points[w.sample].sample;
            const TileGrid& g = p.grid();
            const testing::SampleCheck check(s.scene, p.view(), g.window().tiles_x * g.tile_width(),
                                             g.window().tiles_y * g.tile_height());
            ok = check.explained(w.id, truth, w.i + g.window().x0 * g.tile_width(),
                                 w.j + g.window().y0 * g.tile_height(), &why);
        }
        EXPECT_TRUE(ok) << what << ": witness of " << w.id << " hits " << truth;
        ++explained;
    }
}

TEST(CandidateSet, EverySampledCandidateHasARayOfTheCellThatHitsItFirst) {
    TestRng rng(101);
    SoftRenderer renderer;
    const SamplingConfig config;
    std::size_t agree = 0, explained = 0, cells = 0;
    for (const NamedScene& s : test_scenes()) {
        const RootBox root = root_box(s.scene);
        for (int k = 0; k < 6; ++k) {
            const Cell5D cell = random_cell(root, rng, 1 + int(rng.below(10)));
            const CandidateSet set = fresh_set(s, cell, config, renderer);
            expect_witnesses_hit(s, cell, s.all, set, agree, explained,
                                 s.name + " cell " + std::to_string(k));
            // And a child of it, rendering only the parent's candidates.
            const Cell5D child = cell.split(Dim(rng.below(5)))[rng.below(2)];
            const CandidateSet child_set =
                candidate_set(s.scene, child, set.ids, inherit(set.samples, child), config,
                              renderer, root.lo, root.hi);
            expect_witnesses_hit(s, child, set.ids, child_set, agree, explained,
                                 s.name + " child " + std::to_string(k));
            EXPECT_TRUE(std::includes(set.ids.begin(), set.ids.end(), child_set.ids.begin(),
                                      child_set.ids.end()));
            cells += 2;
        }
    }
    std::printf("%zu cells: %zu witnesses hit their candidate, %zu explained (edge, tie)\n", cells,
                agree, explained);
    EXPECT_GT(agree, 0u);
    EXPECT_GE(double(agree), 0.95 * double(agree + explained));
}

TEST(CandidateSet, HoldsEveryBoxOverlapAndSamplesEachExitSideByAQuadTree) {
    TestRng rng(102);
    SoftRenderer renderer;
    const NamedScene& s = test_scenes().front();
    for (int k = 0; k < 4; ++k) {
        const Cell5D cell = random_cell(root_box(s.scene), rng, 4 + k);
        const CandidateSet set = fresh_set(s, cell, {}, renderer);
        std::size_t overlaps = 0;
        for (const std::uint32_t id : s.all) {
            const auto v = s.scene.vertices(id);
            if (!triangle_overlaps_box(v[0], v[1], v[2], cell.lo, cell.hi)) continue;
            ++overlaps;
            EXPECT_TRUE(std::binary_search(set.ids.begin(), set.ids.end(), id));
        }
        EXPECT_EQ(set.box_overlaps, overlaps);
        EXPECT_TRUE(std::is_sorted(set.ids.begin(), set.ids.end()));
        EXPECT_EQ(std::adjacent_find(set.ids.begin(), set.ids.end()), set.ids.end());
        EXPECT_GT(set.stats.point_samples_taken, 0u);
        EXPECT_GT(set.stats.area_samples_taken, 0u);
        // Each side's quad-tree: distinct integer positions within the
        // (2^S + 1)^2 its depth allows, the four corners among them.
        const SamplingConfig config;
        const int depth = cell_depth(cell);
        EXPECT_LE(set.stats.max_sample_depth,
                  std::max(config.point_depth_at(depth), config.area_depth_at(depth)));
        for (const BoxSide side : cell.exit_sides()) {
            const auto check = [&](const auto& held, const char* kind) {
                std::vector<std::pair<int, int>> keys;
                int level = -1;
                for (const auto& h : held) {
                    if (h.key.side != side) continue;
                    keys.push_back({h.key.i, h.key.j});
                    level = h.key.level;
                }
                ASSERT_GE(level, 0) << kind;
                const int n = 1 << level;
                EXPECT_LE(keys.size(), std::size_t((n + 1) * (n + 1))) << kind;
                std::sort(keys.begin(), keys.end());
                EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end()) << kind;
                for (const auto& corner : {std::pair{0, 0}, {n, 0}, {0, n}, {n, n}}) {
                    EXPECT_TRUE(std::binary_search(keys.begin(), keys.end(), corner)) << kind;
                }
            };
            check(set.samples.points, "point-samples");
            check(set.samples.areas, "area-samples");
        }
    }
}

// False exclusion ----------------------------------------------------------------------------

TEST(CandidateSet, FalseExclusionIsRareWithTheDefaultConfig) {
    const Measurement m = measure({}, 40, 2000, 201);
    m.print("default config");
    EXPECT_LT(m.mean(), 0.005);
}

TEST(CandidateSet, DenserSamplingExcludesLess) {
    SamplingConfig sparse;
    sparse.sample_depth = 1;
    sparse.resolution = 32;
    sparse.error_threshold = 0.3;
    SamplingConfig dense;
    dense.sample_depth = 3;
    dense.resolution = 128;
    dense.error_threshold = 0.05;
    const Measurement a = measure(sparse, 12, 1500, 202);
    a.print("sparse (S 1, 32 px, E 0.3)");
    const Measurement b = measure({}, 12, 1500, 202);
    b.print("default (S 2, 64 px, E 0.1)");
    const Measurement c = measure(dense, 12, 1500, 202);
    c.print("dense (S 3, 128 px, E 0.05)");
    EXPECT_LE(b.mean(), a.mean());
    EXPECT_LE(c.mean(), b.mean());
    EXPECT_LT(c.mean(), a.mean());
}

// Inheritance -------------------------------------------------------------------------------

// A child's set from its parent's samples against the child sampled afresh
// with the same render set. Every sample the child inherited, kept as it was
// or restricted to the child's bounds, is the very sample a fresh render of
// its window with the child's set gives (DESIGN.md, Determinism: rendered
// with R, seeing V, V ⊆ R' ⊆ R; the window in the render's frame,
// PointSampleSpec::window), which is asserted bit for bit. Sampling afresh
// renders the child's ranges in frames of their own, whose pixel rays are
// the same but whose float transforms round differently, so the sets may
// differ where an edge or tie pixel does: the difference is counted and
// held small.
TEST(CandidateSet, InheritedSamplesGiveWhatFreshSamplingGives) {
    TestRng rng(301);
    SoftRenderer renderer;
    SamplingConfig config;
    config.resolution_fall = 100;  // the same pixels at parent and child
    config.sample_depth_fall = 100;
    config.point_depth = 100;
    std::size_t reused = 0, refused = 0, same_sets = 0, children = 0, exact_checked = 0;
    std::size_t symmetric = 0, total = 0;
    ItemBuffer scratch;
    for (const NamedScene& s : test_scenes()) {
        const RootBox root = root_box(s.scene);
        for (int k = 0; k < 5; ++k) {
            // Three splits of one dimension in a row: the third cuts tiles
            // of four in two, so restriction is refused there.
            Cell5D parent = random_cell(root, rng, 1 + int(rng.below(6)));
            CandidateSet p = fresh_set(s, parent, config, renderer);
            for (int level = 0; level < 3; ++level) {
                const Cell5D child = parent.split(Dim(k % 5))[rng.below(2)];
                const ItemSet render_set(s.scene, p.ids);
                const InheritedSamples inherited = inherit(p.samples, child);
                CandidateSet a = candidate_set(s.scene, child, p.ids, inherited, config, renderer,
                                               root.lo, root.hi);
                const CandidateSet b =
                    candidate_set(s.scene, child, p.ids, {}, config, renderer, root.lo, root.hi);
                EXPECT_EQ(a.box_overlaps, b.box_overlaps);
                EXPECT_EQ(b.stats.point_samples_reused + b.stats.area_samples_reused, 0u);
                reused += a.stats.point_samples_reused + a.stats.area_samples_reused;
                refused += a.stats.restriction_refusals;
                ++children;
                same_sets += a.ids == b.ids;
                std::vector<std::uint32_t> diff;
                std::set_symmetric_difference(a.ids.begin(), a.ids.end(), b.ids.begin(),
                                              b.ids.end(), std::back_inserter(diff));
                symmetric += diff.size();
                total += b.ids.size();
                // Inherited: exactly a fresh render of the window with the child's set.
                std::set<const void*> checked;  // a sample can sit at several keys
                const auto window_of = [](const TileGrid& g) {
                    const TileWindow& w = g.window();
                    return TileRange{w.x0, w.y0, w.columns, w.rows};
                };
                for (const HeldPointSample& h : a.samples.points) {
                    if (std::find(inherited.points.begin(), inherited.points.end(), h.sample) ==
                        inherited.points.end()) {
                        continue;
                    }
                    const raster::PointSampleView& v = h.sample->view();
                    const TileGrid& g = h.sample->grid();
                    const PointSampleSpec spec{v.origin,
                                               v.face,
                                               v.u0,
                                               v.u1,
                                               v.v0,
                                               v.v1,
                                               root.lo,
                                               root.hi,
                                               g.tile_width() * g.window().tiles_x,
                                               g.tile_height() * g.window().tiles_y,
                                               g.window().tiles_x,
                                               g.window().tiles_y,
                                               window_of(g)};
                    EXPECT_EQ(PointSample::render(renderer, render_set, spec, scratch).grid(), g);
                    exact_checked += checked.insert(h.sample.get()).second;
                }
                for (const HeldAreaSample& h : a.samples.areas) {
                    if (std::find(inherited.areas.begin(), inherited.areas.end(), h.sample) ==
                        inherited.areas.end()) {
                        continue;
                    }
                    const raster::AreaSampleView& v = h.sample->view();
                    const TileGrid& g = h.sample->grid();
                    const AreaSampleSpec spec{v.box_lo,
                                              v.box_hi,
                                              h.sample->side(),
                                              v.face,
                                              v.u,
                                              v.v,
                                              root.lo,
                                              root.hi,
                                              g.tile_width() * g.window().tiles_x,
                                              g.tile_height() * g.window().tiles_y,
                                              g.window().tiles_x,
                                              g.window().tiles_y,
                                              window_of(g)};
                    EXPECT_EQ(AreaSample::render(renderer, render_set, spec, scratch).grid(), g);
                    exact_checked += checked.insert(h.sample.get()).second;
                }
                parent = child;
                p = std::move(a);
            }
        }
    }
    std::printf(
        "%zu children: %zu samples inherited (%zu of them, kept or restricted, equal to fresh "
        "renders of their windows bit for bit), %zu restrictions refused; %zu sets equal to "
        "fresh sampling in the children's own frames, the rest differ in %zu of %zu ids\n",
        children, reused, exact_checked, refused, same_sets, symmetric, total);
    EXPECT_GT(reused, 0u);
    EXPECT_GT(refused, 0u);
    EXPECT_GT(exact_checked, 0u);
    EXPECT_LE(double(symmetric), 0.05 * double(total));
}

// Determinism -----------------------------------------------------------------------------

struct CellCase {
    const NamedScene* scene;
    Cell5D cell;
};

std::vector<CellCase> determinism_cases() {
    TestRng rng(401);
    std::vector<CellCase> cases;
    for (const NamedScene& s : test_scenes()) {
        for (int k = 0; k < 6; ++k) {
            cases.push_back({&s, random_cell(root_box(s.scene), rng, 2 + int(rng.below(9)))});
        }
    }
    return cases;
}

std::vector<Digest> parallel_sets(const std::vector<CellCase>& cases, int threads) {
    std::vector<Digest> out(cases.size());
    tbb::enumerable_thread_specific<SoftRenderer> renderers;
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(std::size_t(0), cases.size(), [&](std::size_t k) {
            out[k] = digest(fresh_set(*cases[k].scene, cases[k].cell, {}, renderers.local()));
        });
    });
    return out;
}

TEST(CandidateSet, SameSetsForOneAndTwoThreads) {
    const std::vector<CellCase> cases = determinism_cases();
    const std::vector<Digest> one = parallel_sets(cases, 1), two = parallel_sets(cases, 2);
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t k = 0; k < one.size(); ++k) EXPECT_TRUE(one[k] == two[k]) << "cell " << k;
}

class PinnedTarget {
public:
    explicit PinnedTarget(std::int64_t bits) { SoftRenderer::force_simd_target(bits); }
    ~PinnedTarget() { SoftRenderer::force_simd_target(0); }
    PinnedTarget(const PinnedTarget&) = delete;
    PinnedTarget& operator=(const PinnedTarget&) = delete;
};

TEST(CandidateSet, EverySimdTargetGivesTheScalarReferencesSets) {
    std::vector<CellCase> cases = determinism_cases();
    cases.resize(4);
    SoftRenderer reference(SoftConfig{.simd = false});
    std::vector<Digest> want;
    for (const CellCase& c : cases)
        want.push_back(digest(fresh_set(*c.scene, c.cell, {}, reference)));
    const auto targets = SoftRenderer::simd_targets();
    ASSERT_FALSE(targets.empty());
    for (const auto& target : targets) {
        const PinnedTarget pin(target.bits);
        SoftRenderer simd;
        for (std::size_t k = 0; k < cases.size(); ++k) {
            EXPECT_TRUE(digest(fresh_set(*cases[k].scene, cases[k].cell, {}, simd)) == want[k])
                << "cell " << k << " on " << target.name;
        }
    }
    std::printf("compared %zu candidate sets on each of %zu targets\n", want.size(),
                targets.size());
}

}  // namespace
}  // namespace rc5d::visibility
