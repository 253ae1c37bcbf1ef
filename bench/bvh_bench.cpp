// BVH: build time and single-ray throughput (Mrays/s, one thread) on primary
// rays from the scenes' real views and on uniformly random rays, against
// Embree 3's rtcIntersect1 on the same rays where Embree is installed.
// Every kernel is checked against the brute-force loop before it is timed,
// and Embree's answers are compared with ours (agreement is reported).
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
#include <embree3/rtcore.h>
#endif

namespace rc5d::bench {
namespace {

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

void bvh_trace(benchmark::State& state, const BenchScene* b, const std::vector<Ray>* rays) {
    const tracer::Bvh bvh(b->scene);
    if (!bvh_is_exact(*b, bvh, *rays)) {
        state.SkipWithError("BVH disagrees with the brute-force loop");
        return;
    }
    std::size_t hits = 0;
    tracer::RayStats stats;
    for (auto _ : state) {
        for (const Ray& ray : *rays) hits += bvh.closest_hit(ray, &stats).hit() ? 1 : 0;
    }
    benchmark::DoNotOptimize(hits);
    const double n = double(rays->size());
    state.counters["Mrays/s"] =
        benchmark::Counter(n * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["tests/ray"] = double(stats.triangle_tests) / (n * double(state.iterations()));
    state.counters["nodes/ray"] = double(stats.node_visits) / (n * double(state.iterations()));
}

#if defined(RC5D_HAVE_EMBREE)

struct EmbreeScene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;

    explicit EmbreeScene(const scene::Scene& s) {
        device = rtcNewDevice("threads=1");
        scene = rtcNewScene(device);
        RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vertices = static_cast<float*>(
            rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                    3 * sizeof(float), s.positions().size()));
        for (std::size_t i = 0; i < s.positions().size(); ++i) {
            vertices[3 * i] = s.positions()[i].x;
            vertices[3 * i + 1] = s.positions()[i].y;
            vertices[3 * i + 2] = s.positions()[i].z;
        }
        auto* indices = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), s.triangle_count()));
        for (std::uint32_t i = 0; i < s.triangle_count(); ++i) {
            for (int k = 0; k < 3; ++k) indices[3 * i + k] = s.triangles()[i][k];
        }
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(scene, geometry);
        rtcReleaseGeometry(geometry);
        rtcCommitScene(scene);
    }
    ~EmbreeScene() {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    std::uint32_t closest(const Ray& ray) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh;
        rh.ray.org_x = ray.org.x;
        rh.ray.org_y = ray.org.y;
        rh.ray.org_z = ray.org.z;
        rh.ray.dir_x = ray.dir.x;
        rh.ray.dir_y = ray.dir.y;
        rh.ray.dir_z = ray.dir.z;
        rh.ray.tnear = ray.tmin;
        rh.ray.tfar = ray.tmax;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &context, &rh);
        return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? kNoItem : rh.hit.primID;
    }
};

void embree_build(benchmark::State& state, const BenchScene* b) {
    for (auto _ : state) {
        EmbreeScene e(b->scene);
        benchmark::DoNotOptimize(e.scene);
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
        benchmark::RegisterBenchmark(("bvh/primary/" + b->name).c_str(), bvh_trace, b, &b->primary)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("bvh/random/" + b->name).c_str(), bvh_trace, b, &b->random)
            ->Unit(benchmark::kMillisecond);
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
