// BVH: build time and single-ray throughput (Mrays/s, one thread) on primary
// rays from the scenes' real views and on uniformly random rays, against
// Embree 3's rtcIntersect1 on the same rays where Embree is installed.
// Every kernel is checked against the brute-force loop before it is timed,
// and Embree's answers are compared with ours (agreement is reported). The
// edge-on cases time the same BVH with a triangle test that does not refuse
// edge-on hits, so that bvh / edge-on is what exactness costs.
//
//   build/release/bench/bvh_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <memory>
#include <string>
#include <vector>

#include "bench_support.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "scene/views.h"
#include "tracer/bvh.h"
#include "tracer/naive.h"
#include "tracer/ray_sets.h"

#if defined(RC5D_HAVE_EMBREE)
#include "eval/embree_scene.h"
#endif

namespace rc5d::bench {
namespace {

#if defined(RC5D_HAVE_EMBREE)
using eval::EmbreeScene;
#endif

struct BenchScene {
    std::string name;
    scene::Scene scene;
    std::vector<Ray> primary;
    std::vector<Ray> random;
};

constexpr std::size_t kRaysPerSet = 200000;

std::vector<std::unique_ptr<BenchScene>> load_scenes() {
    std::vector<std::unique_ptr<BenchScene>> scenes;
    auto add = [&](std::string name, scene::Scene s, const std::vector<scene::Viewpoint>& views) {
        auto b = std::make_unique<BenchScene>();
        b->name = std::move(name);
        b->scene = std::move(s);
        b->primary = tracer::sampled_primary_rays(views, 640, 480, kRaysPerSet, 1);
        b->random = tracer::random_rays(b->scene, kRaysPerSet, 2);
        scenes.push_back(std::move(b));
    };
    // The project's own scene, so the benchmark runs without ../shared too.
    scene::RoomsScene rooms = scene::generate_rooms({});
    add("rooms", std::move(rooms.scene), rooms.views);
    for (const char* name : {"oa_dm1", "oa_dm2", "oa_dm5", "islandctf", "stanford-bunny", "teapot",
                             "oa_composite_dev"}) {
        const auto obj = shared_scene(std::string(name) + ".obj");
        if (!obj) continue;
        add(name, scene::load_obj(*obj),
            scene::load_views(obj->parent_path() / (std::string(name) + ".views")));
    }
    return scenes;
}

// tinybvh's rule: a fast wrong kernel must not hide. Every 97th ray of the
// set against the brute-force loop.
bool bvh_is_exact(const BenchScene& b, const tracer::Bvh& bvh, const std::vector<Ray>& rays) {
    for (std::size_t i = 0; i < rays.size(); i += 97) {
        const tracer::Hit truth = tracer::naive_closest_hit(b.scene, rays[i]);
        const tracer::Hit got = bvh.closest_hit(rays[i]);
        if (got.id != truth.id || (truth.hit() && got.t != truth.t)) return false;
    }
    return true;
}

void bvh_build(benchmark::State& state, const BenchScene* b, int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    std::size_t nodes = 0;
    for (auto _ : state) {
        tracer::Bvh bvh(b->scene);
        nodes = bvh.node_count();
        benchmark::DoNotOptimize(nodes);
    }
    state.counters["Mtris/s"] = benchmark::Counter(double(b->scene.triangle_count()) * 1e-6,
                                                   benchmark::Counter::kIsIterationInvariantRate);
    state.counters["nodes"] = double(nodes);
}

// `exact` false times the triangle test without its refusal of edge-on hits
// (tracer/watertight.h), the "edge-on" cases: the refusal's cost is the
// ratio of bvh to edge-on in one run.
void bvh_trace(benchmark::State& state, const BenchScene* b, const std::vector<Ray>* rays,
               bool exact) {
    const tracer::Bvh bvh(b->scene);
    if (!bvh_is_exact(*b, bvh, *rays)) {
        state.SkipWithError("BVH disagrees with the brute-force loop");
        return;
    }
    std::size_t hits = 0;
    tracer::RayStats stats;
    for (auto _ : state) {
        if (exact) {
            for (const Ray& ray : *rays) hits += bvh.closest_hit(ray, &stats).hit() ? 1 : 0;
        } else {
            for (const Ray& ray : *rays) {
                hits += bvh.closest_hit_accepting_edge_on(ray, &stats).hit() ? 1 : 0;
            }
        }
    }
    benchmark::DoNotOptimize(hits);
    const double n = double(rays->size());
    state.counters["Mrays/s"] =
        benchmark::Counter(n * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["tests/ray"] = double(stats.triangle_tests) / (n * double(state.iterations()));
    state.counters["nodes/ray"] = double(stats.node_visits) / (n * double(state.iterations()));
}

#if defined(RC5D_HAVE_EMBREE)

void embree_build(benchmark::State& state, const BenchScene* b) {
    for (auto _ : state) {
        EmbreeScene e(b->scene);
        benchmark::DoNotOptimize(e.handle());
    }
    state.counters["Mtris/s"] = benchmark::Counter(double(b->scene.triangle_count()) * 1e-6,
                                                   benchmark::Counter::kIsIterationInvariantRate);
}

void embree_trace(benchmark::State& state, const BenchScene* b, const std::vector<Ray>* rays) {
    const EmbreeScene e(b->scene);
    // Embree is not watertight and breaks ties its own way: report how
    // often it names the same triangle as our exact BVH.
    const tracer::Bvh bvh(b->scene);
    std::size_t same = 0;
    for (const Ray& ray : *rays) same += e.closest(ray) == bvh.closest_hit(ray).id ? 1 : 0;
    std::size_t hits = 0;
    for (auto _ : state) {
        for (const Ray& ray : *rays) hits += e.closest(ray) != kNoItem ? 1 : 0;
    }
    benchmark::DoNotOptimize(hits);
    state.counters["Mrays/s"] = benchmark::Counter(double(rays->size()) * 1e-6,
                                                   benchmark::Counter::kIsIterationInvariantRate);
    state.counters["agree"] = double(same) / double(rays->size());
}

#endif

}  // namespace
}  // namespace rc5d::bench

int main(int argc, char** argv) {
    using namespace rc5d::bench;
    benchmark::Initialize(&argc, argv);
    const auto scenes = load_scenes();
    for (const auto& s : scenes) {
        const BenchScene* b = s.get();
        benchmark::RegisterBenchmark(("bvh/build-1-thread/" + b->name).c_str(), bvh_build, b, 1)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        benchmark::RegisterBenchmark(("bvh/build-all-threads/" + b->name).c_str(), bvh_build, b,
                                     int(tbb::this_task_arena::max_concurrency()))
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        for (const bool exact : {true, false}) {
            const std::string kind = exact ? "bvh/" : "edge-on/";
            benchmark::RegisterBenchmark((kind + "primary/" + b->name).c_str(), bvh_trace, b,
                                         &b->primary, exact)
                ->Unit(benchmark::kMillisecond);
            benchmark::RegisterBenchmark((kind + "random/" + b->name).c_str(), bvh_trace, b,
                                         &b->random, exact)
                ->Unit(benchmark::kMillisecond);
        }
#if defined(RC5D_HAVE_EMBREE)
        benchmark::RegisterBenchmark(("embree/build-1-thread/" + b->name).c_str(), embree_build, b)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        benchmark::RegisterBenchmark(("embree/primary/" + b->name).c_str(), embree_trace, b,
                                     &b->primary)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("embree/random/" + b->name).c_str(), embree_trace, b,
                                     &b->random)
            ->Unit(benchmark::kMillisecond);
#endif
    }
    RatioReporter reporter("Mrays/s", "bvh");
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
