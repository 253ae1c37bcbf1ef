// Point-samples and area-samples against independent truth: every witness
// pixel's exact ray against the BVH (or explained as an edge or tie,
// pixel_check.h), the tile lists against a brute-force recount of the item
// buffer, restriction against fresh renders of the child's range at the same
// pixel pitch, a render with any set between the visible items and the
// full set against the full render (DESIGN.md, Determinism), and every SIMD
// target against the scalar reference.
#include "visibility/sample.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../raster/pixel_check.h"
#include "raster/soft_renderer.h"
#include "sample_check.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "tracer/bvh.h"
#include "tracer/nearest_hit.h"
#include "visibility/root_box.h"

namespace rc5d::visibility {
namespace {

using raster::ItemBuffer;
using raster::ItemCount;
using raster::ItemSet;
using raster::SoftConfig;
using raster::SoftRenderer;
using rc5d::testing::TestRng;
using testing::SampleCheck;

struct NamedScene {
    std::string name;
    scene::Scene scene;
};

// The rooms scene, and oa_dm1 when the shared scenes are there.
const std::vector<NamedScene>& test_scenes() {
    static const std::vector<NamedScene> scenes = [] {
        std::vector<NamedScene> out;
        out.push_back({"rooms", scene::generate_rooms({}).scene});
        if (const auto path = rc5d::testing::shared_scene("oa_dm1.obj")) {
            out.push_back({"oa_dm1", scene::load_obj(*path)});
        } else {
            std::printf("shared scenes not found in %s: testing on the rooms scene only\n",
                        rc5d::testing::shared_scenes_dir().c_str());
        }
        return out;
    }();
    return scenes;
}

// A root cell halved `splits` times along random dimensions (Cell5D::split).
Cell5D random_cell(const RootBox& root, TestRng& rng, int splits) {
    Cell5D c = Cell5D::root(DirectionFace{int(rng.below(6))}, root.lo, root.hi);
    for (int k = 0; k < splits; ++k) {
        const Dim dim = Dim(rng.below(5));
        if (c.can_split(dim)) c = c.split(dim)[rng.below(2)];
    }
    return c;
}

BoxSide random_exit_side(const Cell5D& c, TestRng& rng) {
    const Cell5D::ExitSides sides = c.exit_sides();
    return sides.sides[rng.below(std::uint32_t(sides.count))];
}

PointSampleSpec random_point_spec(const RootBox& root, TestRng& rng, int splits) {
    const Cell5D c = random_cell(root, rng, splits);
    const BoxSide side = random_exit_side(c, rng);
    PointSampleSpec spec;
    for (int k = 0; k < 3; ++k) spec.origin[k] = rng.uniform(c.lo[k], c.hi[k]);
    spec.origin[side.axis] = side.high ? c.hi[side.axis] : c.lo[side.axis];
    spec.face = c.face;
    spec.u0 = c.u0;
    spec.u1 = c.u1;
    spec.v0 = c.v0;
    spec.v1 = c.v1;
    spec.root_lo = root.lo;
    spec.root_hi = root.hi;
    return spec;
}

// A coordinate in [lo, hi] of the sign `positive`, not 0 (the range allows one:
// the side is an exit side).
double signed_in(double lo, double hi, bool positive, TestRng& rng) {
    const double a = positive ? std::max(lo, 0.0) : lo, b = positive ? hi : std::min(hi, 0.0);
    while (true) {
        const double x = rng.uniform(a, b);
        if (x != 0.0) return x;
    }
}

AreaSampleSpec random_area_spec(const RootBox& root, TestRng& rng, int splits) {
    const Cell5D c = random_cell(root, rng, splits);
    AreaSampleSpec spec;
    spec.box_lo = c.lo;
    spec.box_hi = c.hi;
    spec.side = random_exit_side(c, rng);
    spec.face = c.face;
    spec.u = rng.uniform(c.u0, c.u1);
    spec.v = rng.uniform(c.v0, c.v1);
    // The direction must leave through the side.
    if (spec.side.axis == c.face.u_axis()) spec.u = signed_in(c.u0, c.u1, spec.side.high, rng);
    if (spec.side.axis == c.face.v_axis()) spec.v = signed_in(c.v0, c.v1, spec.side.high, rng);
    spec.root_lo = root.lo;
    spec.root_hi = root.hi;
    return spec;
}

std::vector<std::uint32_t> ids_of(const std::vector<ItemCount>& items) {
    std::vector<std::uint32_t> ids;
    for (const ItemCount& c : items) ids.push_back(c.id);
    return ids;
}

// Tile bounds -----------------------------------------------------------------------

TEST(TileBound, MidpointSplitsOfACellLineUpWithTileBoundsBitForBit) {
    TestRng rng(11);
    for (int trial = 0; trial < 200; ++trial) {
        Cell5D c = Cell5D::root(DirectionFace{0}, glm::dvec3(rng.uniform(-50, 0)),
                                glm::dvec3(rng.uniform(1, 50)));
        // Start at a random dyadic range, then follow up to 3 halvings in u.
        for (int k = int(rng.below(10)); k > 0; --k) c = c.split(Dim::kU)[rng.below(2)];
        const double lo = c.u0, hi = c.u1;
        int first = 0, count = 8;  // the current range is tiles [first, first + count) of 8
        for (int level = 0; level < 3; ++level) {
            ASSERT_EQ(tile_bound(lo, hi, first, 8), c.u0);
            ASSERT_EQ(tile_bound(lo, hi, first + count, 8), c.u1);
            const int which = int(rng.below(2));
            c = c.split(Dim::kU)[std::size_t(which)];
            count /= 2;
            first += which * count;
        }
        // A fresh tiling of the child has the parent's bounds over it.
        for (int k = 0; k <= 1; ++k) {
            EXPECT_EQ(tile_bound(c.u0, c.u1, k, 1), tile_bound(lo, hi, first + k, 8));
        }
    }
    EXPECT_EQ(tile_bound(-1.0, 1.0, 0, 4), -1.0);
    EXPECT_EQ(tile_bound(-1.0, 1.0, 1, 4), -0.5);
    EXPECT_EQ(tile_bound(-1.0, 1.0, 4, 4), 1.0);
}

// Planes ------------------------------------------------------------------------------

TEST(SamplePlanes, DependOnTheRootBoxOnlyAndCoverIt) {
    const glm::dvec3 lo(-2, 0, 1), hi(6, 1, 3);  // largest extent 8
    EXPECT_EQ(point_sample_near(lo, hi), 8.0 * 0x1p-20);
    for (int f = 0; f < 6; ++f) {
        const DirectionFace face{f};
        EXPECT_GT(point_sample_far(lo, hi, face), hi[face.axis()] - lo[face.axis()]);
    }
    // The least extent / |d[k]| (here 1 / 0.5 along y), grown a little.
    const glm::dvec3 d = DirectionFace{0}.direction(0.5, -0.25);
    const double far = area_sample_far(lo, hi, d);
    EXPECT_GT(far, 2.0);
    EXPECT_LT(far, 2.0 * 1.001);
}

// Witnesses against ray casting ---------------------------------------------------------

// How many answers agreed with the exact nearest hit, and how the others
// are explained (pixel_check.h).
struct Tally {
    std::size_t checked = 0, agree = 0, edge = 0, tie = 0, other = 0, unexplained = 0;

    // Counts pixel (i, j) of the render, where the sample shows `id` and the
    // exact nearest hit of its ray is `truth`.
    void add(const SampleCheck& check, std::uint32_t id, std::uint32_t truth, int i, int j,
             const std::string& what) {
        ++checked;
        if (id == truth) {
            ++agree;
            return;
        }
        if (std::string why; check.explained(id, truth, i, j, &why)) {
            ++(why == "edge" ? edge : why == "tie" ? tie : other);
            return;
        }
        if (unexplained++ < 3) {
            ADD_FAILURE() << what << ": pixel " << i << "," << j << " shows " << id
                          << ", its ray hits " << truth;
        }
    }
    [[nodiscard]] double agreement() const {
        return checked ? double(agree) / double(checked) : 1.0;
    }
    void print(const char* what) const {
        std::printf(
            "%s: %zu checked, agree %.5f, explained by edge %zu, by tie %zu, by near/far "
            "plane or edge-on %zu, unexplained %zu\n",
            what, checked, agreement(), edge, tie, other, unexplained);
    }
};

// Every witness of a fresh (unrestricted) sample against the exact nearest
// hit of its ray, and every covered pixel of its render (`buffer`) too.
template <typename Sample>
void check_against_rays(const scene::Scene& s, const tracer::Bvh& bvh, const Sample& sample,
                        const ItemBuffer& buffer, Tally& witnesses, Tally& pixels,
                        const std::string& what) {
    const SampleCheck check(s, sample.view(), buffer.width, buffer.height);
    const TileGrid& grid = sample.grid();
    for (int ty = 0; ty < grid.window().rows; ++ty) {
        for (int tx = 0; tx < grid.window().columns; ++tx) {
            for (const SampleEntry& e : grid.tile(tx, ty)) {
                ASSERT_EQ(buffer.id_at(e.i, e.j), e.id) << what;
                witnesses.add(check, e.id, bvh.closest_hit(sample.pixel_ray(e.i, e.j)).id, e.i, e.j,
                              what + " witness");
            }
        }
    }
    for (int j = 0; j < buffer.height; ++j) {
        for (int i = 0; i < buffer.width; ++i) {
            const std::uint32_t truth = bvh.closest_hit(sample.pixel_ray(i, j)).id;
            if (buffer.id_at(i, j) == kNoItem && truth == kNoItem) continue;
            pixels.add(check, buffer.id_at(i, j), truth, i, j, what);
        }
    }
}

// Every disagreement is explained, and at least 99% of the covered pixels
// agree exactly. Witnesses are the first pixel of an item in a tile, so they
// lie on the item's boundary far more often than pixels do, and on the
// overlaps of coplanar triangles (true ties, which the z-buffer's smaller-id
// rule and the ray's float t break differently): they are held to 98%.
void expect_tallies(const Tally& witnesses, const Tally& pixels, const char* what) {
    witnesses.print((std::string(what) + " witnesses").c_str());
    pixels.print((std::string(what) + " pixels").c_str());
    EXPECT_GT(witnesses.checked, 0u);
    EXPECT_EQ(witnesses.unexplained, 0u) << what;
    EXPECT_EQ(pixels.unexplained, 0u) << what;
    EXPECT_GE(pixels.agreement(), 0.99) << what;
    EXPECT_GE(witnesses.agreement(), 0.98) << what;
}

TEST(PointSample, EveryWitnessRayHitsItsItemOrLiesOnAnEdgeOrTie) {
    TestRng rng(21);
    SoftRenderer renderer;
    ItemBuffer scratch;
    Tally witnesses, pixels;
    for (const NamedScene& s : test_scenes()) {
        const RootBox root = root_box(s.scene);
        const ItemSet items(s.scene);
        const tracer::Bvh bvh(s.scene);
        for (int k = 0; k < 64; ++k) {
            const PointSampleSpec spec = random_point_spec(root, rng, int(rng.below(10)));
            const PointSample sample = PointSample::render(renderer, items, spec, scratch);
            check_against_rays(s.scene, bvh, sample, scratch, witnesses, pixels,
                               s.name + " point-sample " + std::to_string(k));
        }
    }
    expect_tallies(witnesses, pixels, "point-samples");
}

TEST(AreaSample, EveryWitnessRayHitsItsItemOrLiesOnAnEdgeOrTie) {
    TestRng rng(22);
    SoftRenderer renderer;
    ItemBuffer scratch;
    Tally witnesses, pixels;
    for (const NamedScene& s : test_scenes()) {
        const RootBox root = root_box(s.scene);
        const ItemSet items(s.scene);
        const tracer::Bvh bvh(s.scene);
        for (int k = 0; k < 64; ++k) {
            const AreaSampleSpec spec = random_area_spec(root, rng, int(rng.below(10)));
            const AreaSample sample = AreaSample::render(renderer, items, spec, scratch);
            check_against_rays(s.scene, bvh, sample, scratch, witnesses, pixels,
                               s.name + " area-sample " + std::to_string(k));
        }
    }
    expect_tallies(witnesses, pixels, "area-samples");
}

// The exact reference over the rendered set itself (not the whole scene):
// a subset's witnesses hit their items among that subset.
TEST(PointSample, WitnessesOfASubsetRenderHitTheirItemsAmongTheSubset) {
    TestRng rng(23);
    SoftRenderer renderer;
    ItemBuffer scratch;
    const scene::Scene& s = test_scenes().front().scene;
    const RootBox root = root_box(s);
    std::size_t entries = 0, agree = 0;
    for (int k = 0; k < 6; ++k) {
        std::vector<std::uint32_t> ids;
        for (std::uint32_t id = 0; id < s.triangle_count(); ++id) {
            if (rng.below(3) == 0) ids.push_back(id);
        }
        const ItemSet items(s, ids);
        const PointSampleSpec spec = random_point_spec(root, rng, int(rng.below(8)));
        const PointSample sample = PointSample::render(renderer, items, spec, scratch);
        const SampleCheck check(s, sample.view(), spec.width, spec.height);
        for (int ty = 0; ty < spec.tiles_v; ++ty) {
            for (int tx = 0; tx < spec.tiles_u; ++tx) {
                for (const SampleEntry& e : sample.grid().tile(tx, ty)) {
                    ++entries;
                    const std::uint32_t truth =
                        tracer::nearest_hit(s, ids, sample.pixel_ray(e.i, e.j)).id;
                    if (truth == e.id) {
                        ++agree;
                    } else {
                        std::string why;
                        EXPECT_TRUE(check.explained(e.id, truth, e.i, e.j, &why))
                            << "witness " << e.i << "," << e.j << " of " << e.id << " hits "
                            << truth;
                    }
                }
            }
        }
    }
    EXPECT_GT(entries, 0u);
    EXPECT_GE(double(agree), 0.99 * double(entries));
}

// Tile lists against the item buffer -------------------------------------------------------

// Brute force: each tile's pixels in row-major order; counts, and the first
// pixel of each id.
void expect_grid_is_recount(const TileGrid& grid, const ItemBuffer& buffer, int tiles_x,
                            int tiles_y, const std::string& what) {
    const int tw = buffer.width / tiles_x, th = buffer.height / tiles_y;
    ASSERT_EQ(grid.window().columns, tiles_x);
    ASSERT_EQ(grid.window().rows, tiles_y);
    for (int ty = 0; ty < tiles_y; ++ty) {
        for (int tx = 0; tx < tiles_x; ++tx) {
            std::map<std::uint32_t, SampleEntry> want;
            for (int y = ty * th; y < (ty + 1) * th; ++y) {
                for (int x = tx * tw; x < (tx + 1) * tw; ++x) {
                    const std::uint32_t id = buffer.id_at(x, y);
                    if (id == kNoItem) continue;
                    auto [it, fresh] = want.try_emplace(id, SampleEntry{id, 0, x, y});
                    ++it->second.pixels;
                }
            }
            std::vector<SampleEntry> want_list;
            for (const auto& [id, e] : want) want_list.push_back(e);
            EXPECT_TRUE(std::ranges::equal(grid.tile(tx, ty), want_list))
                << what << ": tile " << tx << "," << ty;
        }
    }
    // The union, against ItemBuffer's own count.
    EXPECT_EQ(grid.items(), buffer.visible()) << what;
    if (tiles_x == tiles_y) {
        // And per tile against ItemBuffer::tile_lists.
        const raster::TileLists lists = buffer.tile_lists(tiles_x);
        for (int ty = 0; ty < tiles_y; ++ty) {
            for (int tx = 0; tx < tiles_x; ++tx) {
                std::vector<ItemCount> got;
                for (const SampleEntry& e : grid.tile(tx, ty)) got.push_back({e.id, e.pixels});
                EXPECT_TRUE(std::ranges::equal(got, lists.tile(tx, ty))) << what;
            }
        }
    }
}

TEST(PointSample, TileListsAreABruteForceRecountOfTheItemBuffer) {
    TestRng rng(31);
    SoftRenderer renderer;
    ItemBuffer scratch;
    const scene::Scene& s = test_scenes().front().scene;
    const ItemSet items(s);
    const RootBox root = root_box(s);
    for (int k = 0; k < 12; ++k) {
        PointSampleSpec spec = random_point_spec(root, rng, int(rng.below(8)));
        if (k % 3 == 1) {
            spec.width = 64;
            spec.height = 16;
            spec.tiles_u = 8;
            spec.tiles_v = 2;
        } else if (k % 3 == 2) {
            spec.tiles_u = spec.tiles_v = 1;
        }
        const PointSample sample = PointSample::render(renderer, items, spec, scratch);
        expect_grid_is_recount(sample.grid(), scratch, spec.tiles_u, spec.tiles_v,
                               "point-sample " + std::to_string(k));
        EXPECT_EQ(sample.items(), scratch.visible());
        EXPECT_EQ(sample.weight_per_pixel(), 1.0);
        EXPECT_GT(sample.bytes(), sizeof(PointSample));
    }
}

TEST(AreaSample, TileListsAreABruteForceRecountOfTheItemBuffer) {
    TestRng rng(32);
    SoftRenderer renderer;
    ItemBuffer scratch;
    const scene::Scene& s = test_scenes().front().scene;
    const ItemSet items(s);
    const RootBox root = root_box(s);
    for (int k = 0; k < 12; ++k) {
        AreaSampleSpec spec = random_area_spec(root, rng, int(rng.below(8)));
        if (k % 2 == 1) {
            spec.width = 16;
            spec.height = 32;
            spec.tiles_x = 2;
            spec.tiles_y = 8;
        }
        const AreaSample sample = AreaSample::render(renderer, items, spec, scratch);
        expect_grid_is_recount(sample.grid(), scratch, spec.tiles_x, spec.tiles_y,
                               "area-sample " + std::to_string(k));
    }
}

// Weights and refusals --------------------------------------------------------------------

TEST(AreaSample, WeightPerPixelIsTheShearFactorOnSidesParallelToTheFaceAxis) {
    SoftRenderer renderer;
    ItemBuffer scratch;
    const ItemSet items;
    AreaSampleSpec spec;
    spec.box_lo = glm::dvec3(0.0);
    spec.box_hi = glm::dvec3(1.0);
    spec.root_lo = glm::dvec3(-1.0);
    spec.root_hi = glm::dvec3(2.0);
    spec.face = DirectionFace{2};  // +Y: u along z, v along x
    spec.u = -0.25;
    spec.v = 0.5;
    spec.side = {1, true};  // across the face's axis
    EXPECT_EQ(AreaSample::render(renderer, items, spec, scratch).weight_per_pixel(), 1.0);
    spec.side = {2, false};  // z low: parallel to the axis, d.z = u
    EXPECT_EQ(AreaSample::render(renderer, items, spec, scratch).weight_per_pixel(), 0.25);
    spec.side = {0, true};  // x high: d.x = v
    EXPECT_EQ(AreaSample::render(renderer, items, spec, scratch).weight_per_pixel(), 0.5);
}

TEST(AreaSampleDeathTest, RefusesDirectionsParallelToTheSide) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    AreaSampleSpec spec;
    spec.face = DirectionFace{0};
    spec.u = 0.0;  // d.y = 0
    spec.side = {1, true};
    spec.root_lo = glm::dvec3(-1.0);
    spec.root_hi = glm::dvec3(2.0);
    EXPECT_DEATH(
        {
            SoftRenderer renderer;
            ItemBuffer scratch;
            (void)AreaSample::render(renderer, ItemSet(), spec, scratch);
        },
        "d\\[n\\] != 0.0");
}

// Restriction -----------------------------------------------------------------------------

// A child's range, after `splits` halvings of the parent's (lower or upper
// half each time, from `path`'s bits), in the dimension `dim`.
Cell5D descend(Cell5D c, Dim dim, int splits, std::uint32_t path) {
    for (int k = 0; k < splits; ++k) c = c.split(dim)[(path >> k) & 1u];
    return c;
}

// A restricted sample against fresh renders of its range at the same pixel
// pitch, two ways. In the parent's frame (the spec's window: a window of
// the same matrix's viewport) it must be the same bit for bit: every tile
// list, witness and pixel (expect_window_render). In a frame of its own
// (the child's range as the whole picture) the matrices differ, so their
// float transforms round differently, and a pixel on an edge or a tie
// (coplanar overlapping triangles) can go either way; everything else must
// match (compare_restricted, which counts them).
struct RestrictionTally {
    std::size_t samples = 0, tiles = 0, same_tiles = 0, pixels_differ = 0, unexplained = 0;

    void print(const char* what) const {
        std::printf(
            "%s: %zu restrictions, %zu tiles, %zu the same as a fresh render; %zu "
            "pixels differ (on an edge or tie), %zu unexplained\n",
            what, samples, tiles, same_tiles, pixels_differ, unexplained);
    }
};

// `got` is a window of the fresh render `parent_buffer`; `fresh` is the fresh
// render of the window's range into `fresh_buffer` through `fresh_view`.
void compare_restricted(const TileGrid& got, const TileGrid& fresh, const ItemBuffer& parent_buffer,
                        const ItemBuffer& fresh_buffer, const SampleCheck& check,
                        RestrictionTally& tally, const std::string& what) {
    ++tally.samples;
    ASSERT_EQ(got.window().columns, fresh.window().columns) << what;
    ASSERT_EQ(got.window().rows, fresh.window().rows) << what;
    ASSERT_EQ(got.tile_width(), fresh.tile_width()) << what;
    ASSERT_EQ(got.tile_height(), fresh.tile_height()) << what;
    // The tile bounds line up bit for bit (the midpoint rule).
    EXPECT_TRUE(std::ranges::equal(got.u_bounds(), fresh.u_bounds())) << what;
    EXPECT_TRUE(std::ranges::equal(got.v_bounds(), fresh.v_bounds())) << what;
    const int di = got.window().x0 * got.tile_width(), dj = got.window().y0 * got.tile_height();
    const int tw = got.tile_width(), th = got.tile_height();
    for (int ty = 0; ty < got.window().rows; ++ty) {
        for (int tx = 0; tx < got.window().columns; ++tx) {
            ++tally.tiles;
            std::size_t differ = 0;
            for (int j = ty * th; j < (ty + 1) * th; ++j) {
                for (int i = tx * tw; i < (tx + 1) * tw; ++i) {
                    const std::uint32_t a = parent_buffer.id_at(i + di, j + dj);
                    const std::uint32_t b = fresh_buffer.id_at(i, j);
                    if (a == b) continue;
                    ++differ;
                    std::string why;
                    if (!check.explained(a, b, i, j, &why) && tally.unexplained++ < 3) {
                        ADD_FAILURE() << what << ": pixel " << i << "," << j << " restricted " << a
                                      << " fresh " << b;
                    }
                }
            }
            tally.pixels_differ += differ;
            const bool same = std::ranges::equal(got.tile(tx, ty), fresh.tile(tx, ty));
            if (same) ++tally.same_tiles;
            // The lists are a function of the tile's pixels.
            if (differ == 0) {
                EXPECT_TRUE(same) << what << ": tile " << tx << "," << ty;
            }
        }
    }
}

// `got`, restricted from a sample rendered into `parent_buffer`, against
// `windowed`, the fresh render of got's window alone (in the same frame)
// into `window_buffer`: equal as samples, and pixel for pixel.
template <typename Sample>
void expect_window_render(const Sample& got, const Sample& windowed,
                          const ItemBuffer& parent_buffer, const ItemBuffer& window_buffer,
                          const std::string& what) {
    EXPECT_TRUE(windowed.grid() == got.grid()) << what << ": the tile lists";
    EXPECT_EQ(windowed.pixel_ray(1, 2).org, got.pixel_ray(1, 2).org) << what;
    EXPECT_EQ(windowed.pixel_ray(1, 2).dir, got.pixel_ray(1, 2).dir) << what;
    const TileWindow& w = got.grid().window();
    ASSERT_EQ(window_buffer.width, got.grid().width()) << what;
    ASSERT_EQ(window_buffer.height, got.grid().height()) << what;
    std::size_t differ = 0;
    for (int j = 0; j < window_buffer.height; ++j) {
        for (int i = 0; i < window_buffer.width; ++i) {
            differ += window_buffer.id_at(i, j) !=
                      parent_buffer.id_at(i + w.x0 * got.grid().tile_width(),
                                          j + w.y0 * got.grid().tile_height());
        }
    }
    EXPECT_EQ(differ, 0u) << what << ": pixels of the window render";
}

void expect_restriction_tally(const RestrictionTally& t, const char* what) {
    t.print(what);
    EXPECT_GT(t.samples, 0u);
    EXPECT_EQ(t.unexplained, 0u);
    EXPECT_GE(double(t.same_tiles), 0.99 * double(t.tiles));
}

TEST(PointSample, RestrictionToAnAlignedChildEqualsAFreshRenderAtTheSamePitch) {
    TestRng rng(41);
    SoftRenderer renderer;
    ItemBuffer parent_buffer, fresh_buffer, window_buffer;
    std::size_t windows = 0;
    RestrictionStats stats;
    RestrictionTally tally;
    for (const NamedScene& s : test_scenes()) {
        const ItemSet items(s.scene);
        const RootBox root = root_box(s.scene);
        for (int k = 0; k < 300; ++k) {
            const PointSampleSpec spec = random_point_spec(root, rng, int(rng.below(8)));
            const PointSample parent = PointSample::render(renderer, items, spec, parent_buffer);
            Cell5D cell = Cell5D::root(spec.face, root.lo, root.hi);
            cell.u0 = spec.u0;
            cell.u1 = spec.u1;
            cell.v0 = spec.v0;
            cell.v1 = spec.v1;
            // Halves and quarters in u, in v, and in both.
            for (const auto& [su, sv] : {std::pair{1, 0}, {0, 1}, {2, 0}, {0, 2}, {1, 1}, {2, 2}}) {
                const std::uint32_t path_u = rng.below(4), path_v = rng.below(4);
                const Cell5D child =
                    descend(descend(cell, Dim::kU, su, path_u), Dim::kV, sv, path_v);
                const auto got = parent.restricted(child.u0, child.u1, child.v0, child.v1, &stats);
                ASSERT_TRUE(got.has_value());
                EXPECT_EQ(got->u0(), child.u0);
                EXPECT_EQ(got->u1(), child.u1);
                EXPECT_EQ(got->v0(), child.v0);
                EXPECT_EQ(got->v1(), child.v1);
                const TileWindow& w = got->grid().window();
                EXPECT_EQ(got->pixel_ray(1, 2).dir,
                          parent.pixel_ray(1 + w.x0 * 8, 2 + w.y0 * 8).dir);
                const std::string what = s.name + " point-sample " + std::to_string(k) + " u/" +
                                         std::to_string(1 << su) + " v/" + std::to_string(1 << sv);
                PointSampleSpec window_spec = spec;
                window_spec.window = {w.x0, w.y0, w.columns, w.rows};
                expect_window_render(
                    *got, PointSample::render(renderer, items, window_spec, window_buffer),
                    parent_buffer, window_buffer, what);
                ++windows;
                PointSampleSpec fresh_spec = spec;
                fresh_spec.u0 = child.u0;
                fresh_spec.u1 = child.u1;
                fresh_spec.v0 = child.v0;
                fresh_spec.v1 = child.v1;
                fresh_spec.tiles_u = spec.tiles_u >> su;
                fresh_spec.tiles_v = spec.tiles_v >> sv;
                fresh_spec.width = spec.width >> su;
                fresh_spec.height = spec.height >> sv;
                const PointSample fresh =
                    PointSample::render(renderer, items, fresh_spec, fresh_buffer);
                compare_restricted(
                    got->grid(), fresh.grid(), parent_buffer, fresh_buffer,
                    SampleCheck(s.scene, fresh.view(), fresh_spec.width, fresh_spec.height), tally,
                    what);
                // A further restriction while it lines up: a quarter of a half.
                if (su == 1) {
                    const Cell5D quarter = child.split(Dim::kU)[0];
                    const auto again =
                        got->restricted(quarter.u0, quarter.u1, quarter.v0, quarter.v1, &stats);
                    const auto direct =
                        parent.restricted(quarter.u0, quarter.u1, quarter.v0, quarter.v1, &stats);
                    ASSERT_TRUE(again && direct);
                    EXPECT_EQ(again->grid(), direct->grid()) << "quarter of a half";
                    EXPECT_EQ(again->pixel_ray(3, 5).dir, direct->pixel_ray(3, 5).dir);
                }
            }
            // An eighth does not line up with 4 tiles.
            const std::size_t refused = stats.refused;
            const Cell5D eighth = descend(cell, Dim::kU, 3, rng.below(8));
            EXPECT_FALSE(parent.restricted(eighth.u0, eighth.u1, eighth.v0, eighth.v1, &stats));
            EXPECT_EQ(stats.refused, refused + 1);
        }
    }
    EXPECT_GT(stats.kept, tally.samples);
    std::printf("restricted point-samples: %zu equal to a render of their window, bit for bit\n",
                windows);
    expect_restriction_tally(tally, "restricted point-samples (own frames)");
}

TEST(PointSample, RestrictionRefusesRangesThatAreNotTileBounds) {
    SoftRenderer renderer;
    ItemBuffer scratch;
    PointSampleSpec spec;
    spec.origin = glm::dvec3(0.5);
    spec.root_lo = glm::dvec3(0.0);
    spec.root_hi = glm::dvec3(1.0);
    spec.u0 = -0.5;
    spec.u1 = 1.0;
    const PointSample sample = PointSample::render(renderer, ItemSet(), spec, scratch);
    RestrictionStats stats;
    EXPECT_TRUE(sample.restricted(0.25, 1.0, -1.0, 1.0, &stats));      // a half
    EXPECT_FALSE(sample.restricted(0.25, 0.4375, -1.0, 0.0, &stats));  // u: an eighth
    EXPECT_FALSE(sample.restricted(0.2, 1.0, -1.0, 1.0, &stats));      // not a bound
    EXPECT_FALSE(sample.restricted(0.25, 0.25, -1.0, 1.0, &stats));    // empty
    EXPECT_FALSE(sample.restricted(-1.0, 1.0, -1.0, 1.0, &stats));     // outside
    EXPECT_EQ(stats.kept, 1u);
    EXPECT_EQ(stats.refused, 4u);
    const auto half = sample.restricted(0.25, 1.0, -1.0, 1.0);
    EXPECT_EQ(half->grid().window(), (TileWindow{2, 0, 2, 4, 4, 4}));
    EXPECT_EQ(half->grid().width(), 16);
    EXPECT_EQ(half->grid().height(), 32);
    EXPECT_LT(half->bytes(), sample.bytes() + sizeof(PointSample));
}

TEST(AreaSample, RestrictionToAnAlignedChildSideEqualsAFreshRenderAtTheSamePitch) {
    TestRng rng(42);
    SoftRenderer renderer;
    ItemBuffer parent_buffer, fresh_buffer, window_buffer;
    std::size_t windows = 0;
    RestrictionStats stats;
    RestrictionTally tally;
    constexpr int kSamples = 300;
    for (const NamedScene& s : test_scenes()) {
        const ItemSet items(s.scene);
        const RootBox root = root_box(s.scene);
        for (int k = 0; k < kSamples; ++k) {
            const AreaSampleSpec spec = random_area_spec(root, rng, int(rng.below(8)));
            const AreaSample parent = AreaSample::render(renderer, items, spec, parent_buffer);
            Cell5D cell = Cell5D::root(spec.face, root.lo, root.hi);
            cell.lo = spec.box_lo;
            cell.hi = spec.box_hi;
            const int n = spec.side.axis, p = (n + 1) % 3, q = (n + 2) % 3;
            // Halves and quarters of the side along each of its axes, and both.
            for (const auto& [sp, sq] : {std::pair{1, 0}, {0, 1}, {2, 0}, {0, 2}, {1, 1}, {2, 2}}) {
                const std::uint32_t path_p = rng.below(4), path_q = rng.below(4);
                const Cell5D child = descend(descend(cell, Dim(p), sp, path_p), Dim(q), sq, path_q);
                const auto got = parent.restricted(child.lo, child.hi, &stats);
                ASSERT_TRUE(got.has_value());
                const std::string what = s.name + " area-sample " + std::to_string(k) + " p/" +
                                         std::to_string(1 << sp) + " q/" + std::to_string(1 << sq);
                const TileWindow& gw = got->grid().window();
                AreaSampleSpec window_spec = spec;
                window_spec.window = {gw.x0, gw.y0, gw.columns, gw.rows};
                expect_window_render(
                    *got, AreaSample::render(renderer, items, window_spec, window_buffer),
                    parent_buffer, window_buffer, what);
                ++windows;
                AreaSampleSpec fresh_spec = spec;
                fresh_spec.box_lo = child.lo;
                fresh_spec.box_hi = child.hi;
                fresh_spec.tiles_x = spec.tiles_x >> sp;
                fresh_spec.tiles_y = spec.tiles_y >> sq;
                fresh_spec.width = spec.width >> sp;
                fresh_spec.height = spec.height >> sq;
                const AreaSample fresh =
                    AreaSample::render(renderer, items, fresh_spec, fresh_buffer);
                compare_restricted(
                    got->grid(), fresh.grid(), parent_buffer, fresh_buffer,
                    SampleCheck(s.scene, fresh.view(), fresh_spec.width, fresh_spec.height), tally,
                    what);
                EXPECT_EQ(got->weight_per_pixel(), parent.weight_per_pixel());
                // Window pixels are the render's pixels moved by the window's corner.
                const TileWindow& w = got->grid().window();
                EXPECT_EQ(got->pixel_ray(1, 2).org,
                          parent.pixel_ray(1 + w.x0 * 8, 2 + w.y0 * 8).org);
            }
            // A split across the side: the child on the side's far half keeps
            // the plane (and the whole window), the other one has a new side.
            const auto across = cell.split(Dim(n));
            const Cell5D& keeps = across[spec.side.high ? 1 : 0];
            const Cell5D& other = across[spec.side.high ? 0 : 1];
            const auto same = parent.restricted(keeps.lo, keeps.hi, &stats);
            ASSERT_TRUE(same.has_value());
            EXPECT_EQ(same->grid(), parent.grid());
            EXPECT_FALSE(parent.restricted(other.lo, other.hi, &stats));
            // An eighth does not line up with 4 tiles.
            const Cell5D eighth = descend(cell, Dim(p), 3, rng.below(8));
            EXPECT_FALSE(parent.restricted(eighth.lo, eighth.hi, &stats));
        }
    }
    EXPECT_EQ(stats.refused, 2 * kSamples * test_scenes().size());
    std::printf("restricted area-samples: %zu equal to a render of their window, bit for bit\n",
                windows);
    expect_restriction_tally(tally, "restricted area-samples (own frames)");
}

// Inheritance exactness (DESIGN.md, Determinism) ---------------------------------------------

// Any render set R' with V ⊆ R' ⊆ R gives R's sample bit for bit.
std::vector<std::uint32_t> visible_plus_extras(const scene::Scene& s,
                                               const std::vector<std::uint32_t>& visible,
                                               TestRng& rng) {
    std::vector<std::uint32_t> ids = visible;
    const std::uint32_t one_in = 1 + rng.below(20);
    for (std::uint32_t id = 0; id < s.triangle_count(); ++id) {
        if (rng.below(one_in) == 0) ids.push_back(id);  // duplicates are allowed
    }
    return ids;
}

TEST(PointSample, ARenderWithAnySetBetweenItsVisibleItemsAndItsSetIsTheSame) {
    TestRng rng(51);
    SoftRenderer renderer;
    ItemBuffer scratch;
    for (const NamedScene& s : test_scenes()) {
        const ItemSet items(s.scene);
        const RootBox root = root_box(s.scene);
        for (int k = 0; k < 12; ++k) {
            const PointSampleSpec spec = random_point_spec(root, rng, int(rng.below(10)));
            const PointSample full = PointSample::render(renderer, items, spec, scratch);
            const std::vector<std::uint32_t> visible = ids_of(full.items());
            for (const auto& ids : {visible, visible_plus_extras(s.scene, visible, rng)}) {
                const PointSample again =
                    PointSample::render(renderer, ItemSet(s.scene, ids), spec, scratch);
                EXPECT_EQ(again.grid(), full.grid()) << s.name << " point-sample " << k;
            }
        }
    }
}

TEST(AreaSample, ARenderWithAnySetBetweenItsVisibleItemsAndItsSetIsTheSame) {
    TestRng rng(52);
    SoftRenderer renderer;
    ItemBuffer scratch;
    for (const NamedScene& s : test_scenes()) {
        const ItemSet items(s.scene);
        const RootBox root = root_box(s.scene);
        for (int k = 0; k < 12; ++k) {
            const AreaSampleSpec spec = random_area_spec(root, rng, int(rng.below(10)));
            const AreaSample full = AreaSample::render(renderer, items, spec, scratch);
            const std::vector<std::uint32_t> visible = ids_of(full.items());
            for (const auto& ids : {visible, visible_plus_extras(s.scene, visible, rng)}) {
                const AreaSample again =
                    AreaSample::render(renderer, ItemSet(s.scene, ids), spec, scratch);
                EXPECT_EQ(again.grid(), full.grid()) << s.name << " area-sample " << k;
            }
        }
    }
}

// Determinism across SIMD targets ---------------------------------------------------------------

class PinnedTarget {
public:
    explicit PinnedTarget(std::int64_t bits) { SoftRenderer::force_simd_target(bits); }
    ~PinnedTarget() { SoftRenderer::force_simd_target(0); }
    PinnedTarget(const PinnedTarget&) = delete;
    PinnedTarget& operator=(const PinnedTarget&) = delete;
};

TEST(Samples, EverySimdTargetGivesTheScalarReferencesLists) {
    TestRng rng(61);
    const scene::Scene& s = test_scenes().front().scene;
    const ItemSet items(s);
    const RootBox root = root_box(s);
    std::vector<PointSampleSpec> points;
    std::vector<AreaSampleSpec> areas;
    for (int k = 0; k < 6; ++k) {
        points.push_back(random_point_spec(root, rng, int(rng.below(10))));
        areas.push_back(random_area_spec(root, rng, int(rng.below(10))));
    }
    SoftRenderer reference(SoftConfig{.simd = false});
    ItemBuffer scratch;
    std::vector<TileGrid> want;
    for (const auto& spec : points) {
        want.push_back(PointSample::render(reference, items, spec, scratch).grid());
    }
    for (const auto& spec : areas) {
        want.push_back(AreaSample::render(reference, items, spec, scratch).grid());
    }
    const auto targets = SoftRenderer::simd_targets();
    ASSERT_FALSE(targets.empty());
    for (const auto& target : targets) {
        const PinnedTarget pin(target.bits);
        SoftRenderer simd;
        std::size_t k = 0;
        for (const auto& spec : points) {
            EXPECT_EQ(PointSample::render(simd, items, spec, scratch).grid(), want[k++])
                << "point-sample on " << target.name;
        }
        for (const auto& spec : areas) {
            EXPECT_EQ(AreaSample::render(simd, items, spec, scratch).grid(), want[k++])
                << "area-sample on " << target.name;
        }
    }
    std::printf("compared %zu samples on each of %zu targets\n", want.size(), targets.size());
}

// Any backend: the samples take a Renderer&.
TEST(Samples, RenderThroughTheRendererInterface) {
    const std::unique_ptr<raster::Renderer> renderer = raster::make_renderer("soft");
    TestRng rng(71);
    const scene::Scene& s = test_scenes().front().scene;
    const ItemSet items(s);
    const RootBox root = root_box(s);
    ItemBuffer scratch;
    SoftRenderer soft;
    const PointSampleSpec spec = random_point_spec(root, rng, 3);
    EXPECT_EQ(PointSample::render(*renderer, items, spec, scratch).grid(),
              PointSample::render(soft, items, spec, scratch).grid());
}

}  // namespace
}  // namespace rc5d::visibility
