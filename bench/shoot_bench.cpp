// 5D ray shooting against the BVH (and Embree 3 where installed) on the
// same rays, one thread: Mrays/s and triangle tests per ray, for each way
// of searching a leaf's candidates (kdtree5d/shoot.h):
//   5d         the default: leaves with many candidates through a BVH of
//              their own, the others by the lower bound of t, stopping early
//   5d-cursor  the same through a VisibilityTree::Cursor (a ray in the last
//              ray's leaf skips the walk), as eval and the batch form shoot
//   5d-batch   the batch form on one thread: every ray classified, then
//              the rays shot leaf by leaf (ShootConfig::group_batches)
//   5d-batch-in-order  the batch form shooting each run of rays in order
//   walk       classification alone (leaf_of)
//   5d-ordered every leaf by the lower bound of t, four triangles at once
//   5d-ordered-scalar  the same, one triangle at a time
//   5d-bvh-from-N  leaf BVHs from N candidates (the default's threshold
//              measured against others)
//   5d-list    every candidate of the leaf, ids ascending (the paper's way)
// The ratio table after the run gives each against bvh.
//
// Rays: "primary" are pixels of the views drawn at random, "image" every
// pixel of each view in order (256x256, as rc5d-cpu eval shoots them),
// "random" random origins and directions in and around the scene's box.
//
// Trees: the project's rooms scene (gen rooms --rooms 2x2), built at the
// start with the default sampling at depth 12, so that the benchmark runs
// without ../shared; and any .rc5d files named in RC5D_SHOOT_BENCH_FILES as
// "scene=FILE.rc5d,..." with `scene` a shared scene (scripts/table1.sh and
// scripts/reproduce-paper.sh pass the trial-1 file of oa_dm5 so).
// RC5D_SHOOT_BENCH_ROOMS=0 leaves the rooms tree out; RC5D_BENCH_ITERATIONS
// fixes the iterations (for callgrind).
//
//   RC5D_SHOOT_BENCH_FILES=oa_dm5=t1.rc5d build/release/bench/shoot_bench
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.h"
#include "kdtree5d/build.h"
#include "kdtree5d/file.h"
#include "kdtree5d/shoot.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "scene/views.h"
#include "tracer/bvh.h"
#include "tracer/ray_sets.h"

#if defined(RC5D_HAVE_EMBREE)
#include "eval/embree_scene.h"
#endif

namespace rc5d::bench {
namespace {

#if defined(RC5D_HAVE_EMBREE)
using eval::EmbreeScene;
#endif

struct BenchTree {
    std::string name;
    scene::Scene scene;
    kdtree5d::Tree5D tree;
    std::vector<Ray> primary, random, image;
};

constexpr std::size_t kRaysPerSet = 200000;

void add_rays(BenchTree& b, const std::vector<scene::Viewpoint>& views) {
    b.primary = tracer::sampled_primary_rays(views, 640, 480, kRaysPerSet, 1);
    b.random = tracer::random_rays(b.scene, kRaysPerSet, 2);
    // As rc5d-cpu eval shoots them: every pixel of each view in order.
    b.image = tracer::primary_rays(views, 256, 256);
}

std::vector<std::unique_ptr<BenchTree>> load_trees() {
    std::vector<std::unique_ptr<BenchTree>> trees;
    // RC5D_SHOOT_BENCH_ROOMS=0 leaves the rooms tree out (for profiling a
    // named file alone).
    const char* rooms_env = std::getenv("RC5D_SHOOT_BENCH_ROOMS");
    if (rooms_env == nullptr || std::string(rooms_env) != "0") {
        auto b = std::make_unique<BenchTree>();
        scene::RoomsScene rooms = scene::generate_rooms({.rooms_x = 2, .rooms_y = 2});
        b->name = "rooms2x2-d12";
        b->scene = std::move(rooms.scene);
        kdtree5d::BuildConfig config;
        config.max_depth = 12;
        std::fprintf(stderr, "building the rooms tree (depth 12)...\n");
        b->tree = kdtree5d::build_tree(b->scene, config);
        add_rays(*b, rooms.views);
        trees.push_back(std::move(b));
    }
    const char* files = std::getenv("RC5D_SHOOT_BENCH_FILES");
    std::stringstream list(files != nullptr ? files : "");
    for (std::string item; std::getline(list, item, ',');) {
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos) continue;
        const std::string name = item.substr(0, eq);
        const auto obj = shared_scene(name + ".obj");
        if (!obj) {
            std::fprintf(stderr, "skipping %s: no shared scene %s.obj\n", item.c_str(), name.c_str());
            continue;
        }
        auto b = std::make_unique<BenchTree>();
        b->name = name + "-" + std::filesystem::path(item.substr(eq + 1)).stem().string();
        b->scene = scene::load_obj(*obj);
        b->tree = kdtree5d::load_rc5d(item.substr(eq + 1), b->scene.hash());
        add_rays(*b, scene::load_views(obj->parent_path() / (name + ".views")));
        trees.push_back(std::move(b));
    }
    return trees;
}

double per_ray(const benchmark::State& state, std::size_t rays, std::uint64_t count) {
    return double(count) / (double(rays) * double(state.iterations()));
}

void report(benchmark::State& state, std::size_t rays, std::uint64_t tests) {
    state.counters["Mrays/s"] =
        benchmark::Counter(double(rays) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["tests/ray"] = per_ray(state, rays, tests);
}

void bvh_trace(benchmark::State& state, const BenchTree* b, const std::vector<Ray>* rays) {
    const tracer::Bvh bvh(b->scene);
    tracer::RayStats stats;
    std::size_t hits = 0;
    for (auto _ : state) {
        for (const Ray& ray : *rays) hits += bvh.closest_hit(ray, &stats).hit() ? 1 : 0;
    }
    benchmark::DoNotOptimize(hits);
    report(state, rays->size(), stats.triangle_tests);
    state.counters["visits/ray"] = per_ray(state, rays->size(), stats.node_visits);
}

// With `cursor`, the rays are shot through one VisibilityTree::Cursor, as
// eval and the batch form do; without, each ray walks the tree from its root.
void five_d_run(benchmark::State& state, const BenchTree* b, const std::vector<Ray>* rays,
                const kdtree5d::ShootConfig& config, bool cursor) {
    const kdtree5d::VisibilityTree vt(b->scene, b->tree, b->name, config);
    // A fast wrong kernel must not hide: every 97th ray against the
    // default search, which the tests hold to brute force.
    const kdtree5d::VisibilityTree reference(b->scene, b->tree, b->name);
    for (std::size_t i = 0; i < rays->size(); i += 97) {
        if (vt.intersect((*rays)[i]).id != reference.intersect((*rays)[i]).id) {
            state.SkipWithError("5D searches disagree");
            return;
        }
    }
    kdtree5d::ShootStats stats;
    std::size_t hits = 0;
    for (auto _ : state) {
        if (cursor) {
            kdtree5d::VisibilityTree::Cursor c;
            for (const Ray& ray : *rays) hits += vt.intersect(ray, c, &stats).hit() ? 1 : 0;
        } else {
            for (const Ray& ray : *rays) hits += vt.intersect(ray, &stats).hit() ? 1 : 0;
        }
    }
    benchmark::DoNotOptimize(hits);
    report(state, rays->size(), stats.triangle_tests);
    state.counters["steps/ray"] = per_ray(state, rays->size(), stats.classification_steps);
    state.counters["MiB"] = double(vt.memory_bytes()) / double(1 << 20);
    state.counters["visits/ray"] = per_ray(state, rays->size(), stats.bvh_node_visits);
}

void five_d_trace(benchmark::State& state, const BenchTree* b, const std::vector<Ray>* rays,
                  kdtree5d::ShootConfig config) {
    five_d_run(state, b, rays, config, false);
}
void five_d_cursor_trace(benchmark::State& state, const BenchTree* b,
                         const std::vector<Ray>* rays, kdtree5d::ShootConfig config) {
    five_d_run(state, b, rays, config, true);
}

// The batch form on one thread (a task arena of one), as a renderer that
// hands over a pass of rays would call it.
void five_d_batch_trace(benchmark::State& state, const BenchTree* b,
                        const std::vector<Ray>* rays, kdtree5d::ShootConfig config) {
    const kdtree5d::VisibilityTree vt(b->scene, b->tree, b->name, config);
    std::vector<tracer::Hit> hits(rays->size());
    kdtree5d::ShootStats stats;
    tbb::task_arena one(1);
    for (auto _ : state) {
        one.execute([&] { vt.intersect(*rays, hits, &stats); });
        benchmark::DoNotOptimize(hits.data());
    }
    // As five_d_run: every 97th answer against the single-ray query.
    for (std::size_t i = 0; i < rays->size(); i += 97) {
        if (hits[i].id != vt.intersect((*rays)[i]).id) {
            state.SkipWithError("the batch form disagrees with the single-ray query");
            return;
        }
    }
    report(state, rays->size(), stats.triangle_tests);
    state.counters["steps/ray"] = per_ray(state, rays->size(), stats.classification_steps);
}

// The walk alone (leaf_of): what classification costs of a ray's time.
void walk_only(benchmark::State& state, const BenchTree* b, const std::vector<Ray>* rays) {
    const kdtree5d::VisibilityTree vt(b->scene, b->tree, b->name);
    std::size_t sum = 0;
    for (auto _ : state) {
        for (const Ray& ray : *rays) sum += vt.leaf_of(ray).value_or(0);
    }
    benchmark::DoNotOptimize(sum);
    report(state, rays->size(), 0);
}

// Load time: laying the leaves out and building their BVHs.
void five_d_load(benchmark::State& state, const BenchTree* b, kdtree5d::ShootConfig config) {
    std::size_t bytes = 0;
    for (auto _ : state) {
        const kdtree5d::VisibilityTree vt(b->scene, b->tree, b->name, config);
        bytes = vt.memory_bytes();
        benchmark::DoNotOptimize(bytes);
    }
    state.counters["MiB"] = double(bytes) / double(1 << 20);
}

#if defined(RC5D_HAVE_EMBREE)
void embree_trace(benchmark::State& state, const BenchTree* b, const std::vector<Ray>* rays) {
    const EmbreeScene e(b->scene);
    std::size_t hits = 0;
    for (auto _ : state) {
        for (const Ray& ray : *rays) hits += e.closest(ray) != kNoItem ? 1 : 0;
    }
    benchmark::DoNotOptimize(hits);
    state.counters["Mrays/s"] = benchmark::Counter(double(rays->size()) * 1e-6,
                                                   benchmark::Counter::kIsIterationInvariantRate);
}
#endif

}  // namespace
}  // namespace rc5d::bench

int main(int argc, char** argv) {
    using namespace rc5d::bench;
    using rc5d::kdtree5d::CandidateOrder;
    using rc5d::kdtree5d::ShootConfig;
    benchmark::Initialize(&argc, argv);
    const auto trees = load_trees();
    const benchmark::IterationCount fixed = fixed_iterations_from_env();
    for (const auto& t : trees) {
        const BenchTree* b = t.get();
        benchmark::RegisterBenchmark(("load/5d/" + b->name).c_str(), five_d_load, b, ShootConfig{})
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        benchmark::RegisterBenchmark(
            ("load/5d-ordered/" + b->name).c_str(), five_d_load, b,
            ShootConfig{.order = CandidateOrder::kNearestFirst,
                        .bvh_min_candidates = ShootConfig::kNever})
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        for (const auto& [set, rays] :
             {std::pair{"primary/", &b->primary}, std::pair{"random/", &b->random},
              std::pair{"image/", &b->image}}) {
            const std::string key = std::string(set) + b->name;
            auto add = [&](benchmark::internal::Benchmark* bm) {
                bm->Unit(benchmark::kMillisecond);
                if (fixed > 0) bm->Iterations(fixed);
            };
            add(benchmark::RegisterBenchmark(("bvh/" + key).c_str(), bvh_trace, b, rays));
            add(benchmark::RegisterBenchmark(("5d/" + key).c_str(), five_d_trace, b, rays,
                                             ShootConfig{}));
            add(benchmark::RegisterBenchmark(("5d-cursor/" + key).c_str(), five_d_cursor_trace, b,
                                             rays, ShootConfig{}));
            add(benchmark::RegisterBenchmark(("5d-batch/" + key).c_str(), five_d_batch_trace, b,
                                             rays, ShootConfig{}));
            add(benchmark::RegisterBenchmark(("5d-batch-in-order/" + key).c_str(),
                                             five_d_batch_trace, b, rays,
                                             ShootConfig{.group_batches = false}));
            add(benchmark::RegisterBenchmark(("walk/" + key).c_str(), walk_only, b, rays));
            // The threshold of leaf BVHs, around the default.
            for (const std::uint32_t from : {16u, 128u, 512u}) {
                add(benchmark::RegisterBenchmark(
                    ("5d-bvh-from-" + std::to_string(from) + "/" + key).c_str(), five_d_trace, b,
                    rays, ShootConfig{.bvh_min_candidates = from}));
            }
            // Leaf BVHs with other leaf sizes and fewer bins.
            for (const int leaf : {4, 15}) {
                add(benchmark::RegisterBenchmark(
                    ("5d-leaf-size-" + std::to_string(leaf) + "/" + key).c_str(), five_d_trace, b,
                    rays, ShootConfig{.leaf_bvh = {.max_leaf_size = leaf}}));
            }
            add(benchmark::RegisterBenchmark(("5d-bins-8/" + key).c_str(), five_d_trace, b, rays,
                                             ShootConfig{.leaf_bvh = {.bins = 8}}));
            add(benchmark::RegisterBenchmark(
                ("5d-ordered/" + key).c_str(), five_d_trace, b, rays,
                ShootConfig{.order = CandidateOrder::kNearestFirst,
                            .bvh_min_candidates = ShootConfig::kNever}));
            add(benchmark::RegisterBenchmark(
                ("5d-ordered-scalar/" + key).c_str(), five_d_trace, b, rays,
                ShootConfig{.order = CandidateOrder::kNearestFirst,
                            .bvh_min_candidates = ShootConfig::kNever,
                            .simd = false}));
            add(benchmark::RegisterBenchmark(
                ("5d-list/" + key).c_str(), five_d_trace, b, rays,
                ShootConfig{.order = CandidateOrder::kListOrder,
                            .bvh_min_candidates = ShootConfig::kNever}));
#if defined(RC5D_HAVE_EMBREE)
            add(benchmark::RegisterBenchmark(("embree/" + key).c_str(), embree_trace, b, rays));
#endif
        }
    }
    RatioReporter reporter("Mrays/s", "bvh");
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
