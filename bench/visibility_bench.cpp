// Point-samples and area-samples per second (paper 3.3.1 and 3.3.2), one
// thread, SoftRenderer, on the exit sides of random 5D cells inside the
// scene's box, at 32^2, 64^2 and 128^2, drawing the first 1,000 or 10,000
// triangles or the whole scene. Each case comes three ways:
//   render/    the bare Renderer::render of the sample's view into an
//              ItemBuffer: the baseline;
//   sample/    PointSample::render / AreaSample::render: the same render and
//              the tile lists and witnesses kept from it;
//   restrict/  PointSample::restricted / AreaSample::restricted to a child
//              half of the cell (paper 3.2.3: what a child keeps instead of
//              rendering again).
// The ratio sample/render printed at the end is the share of a sample's rate
// that the bookkeeping leaves (above 0.5: it costs less than the render).
// Every case checks its samples against plain renders of the same views
// before it times them. Beside them:
//   candidate/ whole candidate sets (paper 3.3: visibility::candidate_set)
//              of fresh cells at depths 0, 5 and 10 (random splits of the
//              roots, a fixed seed, kCellsPerDepth cells cycled), the
//              default SamplingConfig, the whole scene as render set; each
//              case first checks its sets (non-empty, ascending, the same
//              when computed again, and holding the first hit of nearly
//              every one of a few exact BVH rays per cell). sets/s and
//              s/set come from CPU time (one thread); renders: samples
//              rendered per set; candidates: per set; rays_found: the
//              share of the check's rays whose first hit is in the set.
//
//   build/release/bench/visibility_bench [--benchmark_filter=/rooms/point/1000/32]
//   build/release/bench/visibility_bench --benchmark_filter='candidate/'
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench_support.h"
#include "common/random.h"
#include "common/ray_space.h"
#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/soft_renderer.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "tracer/bvh.h"
#include "visibility/sample.h"
#include "visibility/sampling.h"

namespace rc5d::bench {
namespace {

using raster::ItemBuffer;
using raster::ItemCount;
using raster::ItemSet;
using visibility::AreaSample;
using visibility::AreaSampleSpec;
using visibility::PointSample;
using visibility::PointSampleSpec;

// Samples per case, cycled through while timing.
constexpr int kSamplesPerKind = 8;
// Tiles per side of a sample (the specs' default).
constexpr int kTiles = 4;

struct RootBox {
    glm::dvec3 lo, hi;
};

// Where a sample comes from: a cell and one of its exit sides.
struct CellSide {
    Cell5D cell;
    BoxSide side;
};

struct PointCase {
    PointSampleSpec spec;
    Cell5D child;  // a u or v half of the cell
};

struct AreaCase {
    AreaSampleSpec spec;
    Cell5D child;  // a half of the box along an axis of the side
};

struct BenchScene {
    std::string name;
    scene::Scene scene;
    RootBox root;
    std::vector<PointCase> points;
    std::vector<AreaCase> areas;
};

// The scene's bounds grown as the 5D tree's roots are (as the tests' root
// box), so that no root is flat.
RootBox root_box(const scene::Scene& s) {
    const glm::dvec3 margin = 1e-3 * glm::dvec3(s.bounds().extent()) + 1e-6;
    return {glm::dvec3(s.bounds().lo) - margin, glm::dvec3(s.bounds().hi) + margin};
}

// A root cell halved 2 to 6 times along random dimensions (Cell5D::split),
// and a random exit side of it.
CellSide random_cell_side(const RootBox& root, Rng& rng) {
    Cell5D c = Cell5D::root(DirectionFace{int(rng.below(6))}, root.lo, root.hi);
    const int splits = 2 + int(rng.below(5));
    for (int k = 0; k < splits; ++k) {
        const Dim dim = Dim(rng.below(5));
        if (c.can_split(dim)) c = c.split(dim)[rng.below(2)];
    }
    const Cell5D::ExitSides sides = c.exit_sides();
    return {c, sides.sides[rng.below(std::uint32_t(sides.count))]};
}

// A coordinate in [lo, hi] of the sign `positive`, never 0 (the range has
// one: the side is an exit side).
double signed_in(double lo, double hi, bool positive, Rng& rng) {
    const double a = positive ? std::max(lo, 0.0) : lo, b = positive ? hi : std::min(hi, 0.0);
    while (true) {
        const double x = rng.uniform(a, b);
        if (x != 0.0) return x;
    }
}

std::vector<PointCase> point_cases(const RootBox& root, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<PointCase> out;
    while (out.size() < kSamplesPerKind) {
        const auto [c, side] = random_cell_side(root, rng);
        PointCase p;
        for (int k = 0; k < 3; ++k) p.spec.origin[k] = rng.uniform(c.lo[k], c.hi[k]);
        p.spec.origin[side.axis] = side.high ? c.hi[side.axis] : c.lo[side.axis];
        p.spec.face = c.face;
        p.spec.u0 = c.u0;
        p.spec.u1 = c.u1;
        p.spec.v0 = c.v0;
        p.spec.v1 = c.v1;
        p.spec.root_lo = root.lo;
        p.spec.root_hi = root.hi;
        p.spec.tiles_u = p.spec.tiles_v = kTiles;
        const Dim dim = rng.below(2) == 0 ? Dim::kU : Dim::kV;
        if (!c.can_split(dim)) continue;
        p.child = c.split(dim)[rng.below(2)];
        out.push_back(p);
    }
    return out;
}

std::vector<AreaCase> area_cases(const RootBox& root, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<AreaCase> out;
    while (out.size() < kSamplesPerKind) {
        const auto [c, side] = random_cell_side(root, rng);
        AreaCase a;
        a.spec.box_lo = c.lo;
        a.spec.box_hi = c.hi;
        a.spec.side = side;
        a.spec.face = c.face;
        a.spec.u = rng.uniform(c.u0, c.u1);
        a.spec.v = rng.uniform(c.v0, c.v1);
        // The direction must leave through the side.
        if (side.axis == c.face.u_axis()) a.spec.u = signed_in(c.u0, c.u1, side.high, rng);
        if (side.axis == c.face.v_axis()) a.spec.v = signed_in(c.v0, c.v1, side.high, rng);
        a.spec.root_lo = root.lo;
        a.spec.root_hi = root.hi;
        a.spec.tiles_x = a.spec.tiles_y = kTiles;
        // A child whose side lies in the same plane: split along the side.
        const Dim dim = Dim((side.axis + 1 + int(rng.below(2))) % 3);
        if (!c.can_split(dim)) continue;
        a.child = c.split(dim)[rng.below(2)];
        out.push_back(a);
    }
    return out;
}

std::vector<std::unique_ptr<BenchScene>> load_scenes() {
    std::vector<std::unique_ptr<BenchScene>> scenes;
    auto add = [&](std::string name, scene::Scene s) {
        auto b = std::make_unique<BenchScene>();
        b->name = std::move(name);
        b->scene = std::move(s);
        b->root = root_box(b->scene);
        b->points = point_cases(b->root, 7);
        b->areas = area_cases(b->root, 11);
        scenes.push_back(std::move(b));
    };
    // The shared scenes (as raster_bench): a scanned mesh and two game
    // levels, interiors where occlusion dominates, the preprocess's case.
    for (const auto& [name, file] : {std::pair{"bunny", "stanford-bunny"},
                                     std::pair{"dm1", "oa_dm1"}, std::pair{"dm5", "oa_dm5"}}) {
        if (const auto obj = shared_scene(std::string(file) + ".obj")) {
            add(name, scene::load_obj(*obj));
        }
    }
    add("rooms", std::move(scene::generate_rooms({}).scene));
    return scenes;
}

std::vector<std::uint32_t> first_ids(const scene::Scene& s, std::uint32_t count) {
    std::vector<std::uint32_t> ids(std::min(count, s.triangle_count()));
    for (std::uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
    return ids;
}

// The two sample kinds behind one face, so that each benchmark is written
// once.
struct PointKind {
    using Sample = PointSample;
    static const std::vector<PointCase>& cases(const BenchScene& s) { return s.points; }
    static PointSample render(raster::Renderer& r, const ItemSet& items, const PointCase& c,
                              int size, ItemBuffer& scratch) {
        PointSampleSpec spec = c.spec;
        spec.width = spec.height = size;
        return PointSample::render(r, items, spec, scratch);
    }
    static std::optional<PointSample> restrict_to(const PointSample& s, const PointCase& c) {
        return s.restricted(c.child.u0, c.child.u1, c.child.v0, c.child.v1);
    }
};

struct AreaKind {
    using Sample = AreaSample;
    static const std::vector<AreaCase>& cases(const BenchScene& s) { return s.areas; }
    static AreaSample render(raster::Renderer& r, const ItemSet& items, const AreaCase& c, int size,
                             ItemBuffer& scratch) {
        AreaSampleSpec spec = c.spec;
        spec.width = spec.height = size;
        return AreaSample::render(r, items, spec, scratch);
    }
    static std::optional<AreaSample> restrict_to(const AreaSample& s, const AreaCase& c) {
        return s.restricted(c.child.lo, c.child.hi);
    }
};

struct Case {
    const BenchScene* scene;
    std::uint32_t triangles;  // first this many, or all
    int size;
};

// The ids of the window of `buffer` that `grid` holds, with their pixels: a
// recount from the picture, to hold a sample's lists against.
std::vector<ItemCount> window_visible(const ItemBuffer& buffer, const visibility::TileGrid& grid) {
    const visibility::TileWindow& w = grid.window();
    ItemBuffer window;
    window.reset(grid.width(), grid.height());
    for (int j = 0; j < grid.height(); ++j) {
        for (int i = 0; i < grid.width(); ++i) {
            window.ids[std::size_t(j) * std::size_t(window.width) + std::size_t(i)] =
                buffer.id_at(i + w.x0 * grid.tile_width(), j + w.y0 * grid.tile_height());
        }
    }
    return window.visible();
}

// Whether the sample's lists are what the picture of a plain render shows:
// the same ids and pixel counts in its window, and every witness a pixel of
// its id (in the window's coordinates).
bool agrees(const ItemBuffer& plain, const visibility::TileGrid& grid) {
    if (grid.items() != window_visible(plain, grid)) return false;
    const visibility::TileWindow& w = grid.window();
    for (int ty = 0; ty < w.rows; ++ty) {
        for (int tx = 0; tx < w.columns; ++tx) {
            for (const visibility::SampleEntry& e : grid.tile(tx, ty)) {
                if (plain.id_at(e.i + w.x0 * grid.tile_width(), e.j + w.y0 * grid.tile_height()) !=
                    e.id)
                    return false;
            }
        }
    }
    return true;
}

// The samples of a case, each checked against a plain render of its view;
// nothing (and the state told why) when one disagrees.
template <typename Kind>
std::optional<std::vector<typename Kind::Sample>> checked_samples(benchmark::State& state,
                                                                  raster::Renderer& renderer,
                                                                  const ItemSet& items,
                                                                  const Case& c) {
    std::vector<typename Kind::Sample> samples;
    ItemBuffer scratch, plain;
    for (const auto& cell_case : Kind::cases(*c.scene)) {
        samples.push_back(Kind::render(renderer, items, cell_case, c.size, scratch));
        const auto& s = samples.back();
        renderer.render(items, s.view().view(c.size, c.size), plain);
        if (s.items() != plain.visible() || !agrees(plain, s.grid())) {
            state.SkipWithError("a sample's lists disagree with a plain render of its view");
            return std::nullopt;
        }
        const auto child = Kind::restrict_to(s, cell_case);
        if (!child || !agrees(plain, child->grid())) {
            state.SkipWithError("a restricted sample disagrees with its parent's render");
            return std::nullopt;
        }
    }
    return samples;
}

void report(benchmark::State& state) {
    state.counters["samples/s"] =
        benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}

template <typename Kind>
void render_case(benchmark::State& state, Case c) {
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const ItemSet items(c.scene->scene, ids);
    raster::SoftRenderer renderer;
    const auto samples = checked_samples<Kind>(state, renderer, items, c);
    if (!samples) return;
    std::vector<raster::View> views;
    for (const auto& s : *samples) views.push_back(s.view().view(c.size, c.size));
    ItemBuffer out;
    std::size_t k = 0;
    for (auto _ : state) {
        renderer.render(items, views[k++ % views.size()], out);
        benchmark::DoNotOptimize(out.ids.data());
    }
    report(state);
}

template <typename Kind>
void sample_case(benchmark::State& state, Case c) {
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const ItemSet items(c.scene->scene, ids);
    raster::SoftRenderer renderer;
    if (!checked_samples<Kind>(state, renderer, items, c)) return;
    const auto& cases = Kind::cases(*c.scene);
    ItemBuffer scratch;
    std::size_t k = 0;
    for (auto _ : state) {
        const auto s = Kind::render(renderer, items, cases[k++ % cases.size()], c.size, scratch);
        benchmark::DoNotOptimize(s.grid().tile(0, 0).data());
    }
    report(state);
}

template <typename Kind>
void restrict_case(benchmark::State& state, Case c) {
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const ItemSet items(c.scene->scene, ids);
    raster::SoftRenderer renderer;
    const auto samples = checked_samples<Kind>(state, renderer, items, c);
    if (!samples) return;
    const auto& cases = Kind::cases(*c.scene);
    std::size_t k = 0;
    for (auto _ : state) {
        const std::size_t n = k++ % samples->size();
        const auto child = Kind::restrict_to((*samples)[n], cases[n]);
        benchmark::DoNotOptimize(child->grid().tile(0, 0).data());
    }
    report(state);
}

// Candidate sets ---------------------------------------------------------------------------

// Cells per depth, cycled while timing.
constexpr int kCellsPerDepth = 4;
// Exact BVH rays per cell for the check.
constexpr int kCheckRays = 16;

struct CandidateCase {
    const BenchScene* scene;
    int depth;
};

// A root cell split exactly `depth` times along random dimensions.
Cell5D random_cell_at(const RootBox& root, int depth, Rng& rng) {
    Cell5D c = Cell5D::root(DirectionFace{int(rng.below(6))}, root.lo, root.hi);
    for (int k = 0; k < depth;) {
        const Dim dim = Dim(rng.below(5));
        if (!c.can_split(dim)) continue;
        c = c.split(dim)[rng.below(2)];
        ++k;
    }
    return c;
}

// A ray of the cell: origin uniform in the box, direction uniform over the
// rectangle (as the tests' false exclusion).
Ray random_ray(const Cell5D& c, Rng& rng) {
    glm::dvec3 o;
    for (int k = 0; k < 3; ++k) o[k] = rng.uniform(c.lo[k], c.hi[k]);
    const glm::dvec3 d = c.face.direction(rng.uniform(c.u0, c.u1), rng.uniform(c.v0, c.v1));
    return Ray{glm::vec3(o), glm::vec3(d)};
}

void candidate_case(benchmark::State& state, CandidateCase c) {
    const scene::Scene& scene = c.scene->scene;
    const RootBox& root = c.scene->root;
    const visibility::SamplingConfig config;
    std::vector<std::uint32_t> all(scene.triangle_count());
    for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
    Rng rng(std::uint64_t(1000 + c.depth));
    std::vector<Cell5D> cells;
    for (int k = 0; k < kCellsPerDepth; ++k) cells.push_back(random_cell_at(root, c.depth, rng));
    raster::SoftRenderer renderer;
    const auto set_of = [&](const Cell5D& cell) {
        return visibility::candidate_set(scene, cell, all, {}, config, renderer, root.lo, root.hi);
    };
    // The check: sampling may miss what falls between pixels (false
    // exclusion, well below 1% of rays at the defaults), so one ray in
    // kCheckRays per cell may miss; more fails the case.
    const tracer::Bvh bvh(scene);
    std::size_t rays_hit = 0, rays_found = 0, candidates = 0, renders = 0;
    for (const Cell5D& cell : cells) {
        const visibility::CandidateSet set = set_of(cell);
        if (set.ids.empty() || std::adjacent_find(set.ids.begin(), set.ids.end(),
                                                  std::greater_equal<>()) != set.ids.end()) {
            state.SkipWithError("a candidate set is empty or not strictly ascending");
            return;
        }
        if (set_of(cell).ids != set.ids) {
            state.SkipWithError("a candidate set changed when computed again");
            return;
        }
        candidates += set.ids.size();
        renders += set.stats.point_samples_taken + set.stats.area_samples_taken;
        std::size_t hit = 0, found = 0;
        for (int r = 0; r < kCheckRays; ++r) {
            const tracer::Hit h = bvh.closest_hit(random_ray(cell, rng));
            if (!h.hit()) continue;
            ++hit;
            found += std::binary_search(set.ids.begin(), set.ids.end(), h.id) ? 1 : 0;
        }
        if (found + 1 < hit) {
            state.SkipWithError("a candidate set misses the first hits of several exact rays");
            return;
        }
        rays_hit += hit;
        rays_found += found;
    }
    std::size_t k = 0;
    for (auto _ : state) {
        const visibility::CandidateSet set = set_of(cells[k++ % cells.size()]);
        benchmark::DoNotOptimize(set.ids.data());
    }
    state.counters["sets/s"] =
        benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["s/set"] = benchmark::Counter(
        1.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["candidates"] = double(candidates) / double(cells.size());
    state.counters["renders"] = double(renders) / double(cells.size());
    state.counters["rays_found"] = rays_hit ? double(rays_found) / double(rays_hit) : 1.0;
}

}  // namespace
}  // namespace rc5d::bench

int main(int argc, char** argv) {
    using namespace rc5d::bench;
    benchmark::Initialize(&argc, argv);
    const auto scenes = load_scenes();
    // RC5D_BENCH_ITERATIONS (bench_support.h) fixes the iteration counts.
    const benchmark::IterationCount fixed_iterations = fixed_iterations_from_env();
    const auto add = [&](const std::string& name, auto function, const Case& c) {
        auto* b = benchmark::RegisterBenchmark(name.c_str(), function, c);
        if (fixed_iterations > 0) b->Iterations(fixed_iterations);
    };
    for (const auto& s : scenes) {
        for (std::uint32_t triangles : {1000u, 10000u, 0xFFFFFFFFu}) {
            // (A subset as large as the scene is the "all" case.)
            if (triangles != 0xFFFFFFFFu && triangles >= s->scene.triangle_count()) continue;
            const std::string subset = triangles == 0xFFFFFFFFu ? "all" : std::to_string(triangles);
            for (int size : {32, 64, 128}) {
                const Case c{s.get(), triangles, size};
                const std::string tail = "/" + subset + "/" + std::to_string(size);
                const std::string point = "/" + s->name + "/point" + tail;
                const std::string area = "/" + s->name + "/area" + tail;
                add("render" + point, render_case<PointKind>, c);
                add("sample" + point, sample_case<PointKind>, c);
                add("restrict" + point, restrict_case<PointKind>, c);
                add("render" + area, render_case<AreaKind>, c);
                add("sample" + area, sample_case<AreaKind>, c);
                add("restrict" + area, restrict_case<AreaKind>, c);
            }
        }
    }
    for (const auto& s : scenes) {
        for (const int depth : {0, 5, 10}) {
            auto* b = benchmark::RegisterBenchmark(
                ("candidate/" + s->name + "/depth" + std::to_string(depth)).c_str(), candidate_case,
                CandidateCase{s.get(), depth});
            b->Unit(benchmark::kMillisecond);
            if (fixed_iterations > 0) b->Iterations(fixed_iterations);
        }
    }
    RatioReporter reporter("samples/s", "render");
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
