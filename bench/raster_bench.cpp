// Item buffers per second: SoftRenderer against OsmesaRenderer (llvmpipe in
// the calling thread), Embree ray casting (rtcIntersect16 packets of 4x4
// pixels, scene built once) and our BVH, all on one thread, on the same
// views: real viewpoints, and point-sample frusta and area-sample views of
// random 5D cells, at 32^2 to 512^2, drawing the first 1,000 or 10,000
// triangles or the whole scene.
// Soft is checked against its scalar reference and against OSMesa before it
// is timed; the ratios to soft are printed at the end. Also the cost of
// building the ItemSet a render takes (itemset/...).
//
//   build/release/bench/raster_bench [--benchmark_filter=soft/bunny/camera/1000]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "bench_support.h"
#include "common/random.h"
#include "raster/soft_renderer.h"
#include "raster/view.h"
#include "scene/camera.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "scene/views.h"
#include "tracer/bvh.h"

#if defined(RC5D_HAVE_OSMESA)
#include "raster/osmesa_renderer.h"
#endif
#if defined(RC5D_HAVE_EMBREE)
#include "eval/embree_scene.h"
#endif

namespace rc5d::bench {
namespace {

#if defined(RC5D_HAVE_EMBREE)
using eval::EmbreeScene;
#endif

using raster::ItemBuffer;
using raster::ItemSet;
using raster::View;

constexpr int kViewsPerKind = 4;

// A view that can be rasterised at any size and ray cast pixel by pixel.
struct BenchView {
    std::function<View(int, int)> view;
    std::function<Ray(int, int, int, int)> ray;  // (i, j, width, height)
};

struct BenchScene {
    std::string name;
    scene::Scene scene;
    std::vector<BenchView> camera;
    std::vector<BenchView> point;
    std::vector<BenchView> area;
};

std::vector<BenchView> camera_views(const scene::Scene& s,
                                    const std::vector<scene::Viewpoint>& viewpoints) {
    const double diagonal = glm::length(glm::dvec3(s.bounds().extent()));
    std::vector<BenchView> out;
    for (int k = 0; k < kViewsPerKind; ++k) {
        const scene::Viewpoint vp = viewpoints[std::size_t(k) % viewpoints.size()];
        const double far = glm::length(vp.position - glm::dvec3(s.bounds().centre())) + diagonal;
        out.push_back({[vp, far](int w, int h) {
                           return raster::camera_view(scene::PinholeCamera(vp, w, h), far * 1e-4,
                                                      far);
                       },
                       [vp](int i, int j, int w, int h) {
                           return scene::PinholeCamera(vp, w, h).ray(i, j);
                       }});
    }
    return out;
}

// A random 5D cell 2 to 6 splits deep: its origin box and direction range
// on a random direction face.
struct BenchCell {
    glm::dvec3 lo, hi;
    DirectionFace face{0};
    double u0 = -1, u1 = 1, v0 = -1, v1 = 1;
};

BenchCell random_cell(const scene::Scene& s, Rng& rng) {
    BenchCell c;
    c.lo = glm::dvec3(s.bounds().lo);
    c.hi = glm::dvec3(s.bounds().hi);
    const int splits = 2 + int(rng.below(5));
    for (int k = 0; k < splits; ++k) {
        const std::uint32_t dim = rng.below(5);
        const bool upper = rng.below(2) == 1;
        auto halve = [&](double& a, double& b) { (upper ? a : b) = 0.5 * (a + b); };
        if (dim < 3) halve(c.lo[int(dim)], c.hi[int(dim)]);
        if (dim == 3) halve(c.u0, c.u1);
        if (dim == 4) halve(c.v0, c.v1);
    }
    c.face = DirectionFace{int(rng.below(6))};
    return c;
}

// A sample (anything with view(w, h) and pixel_ray(i, j, w, h)) as a view.
template <typename Sample>
BenchView bench_view(const Sample& sample) {
    return {[sample](int w, int h) { return sample.view(w, h); },
            [sample](int i, int j, int w, int h) { return sample.pixel_ray(i, j, w, h); }};
}

// kViewsPerKind views, each the sample make(cell, rng, scene diagonal)
// gives for a random cell.
template <typename Make>
std::vector<BenchView> cell_views(const scene::Scene& s, std::uint64_t seed, Make&& make) {
    Rng rng(seed);
    const double diagonal = glm::length(glm::dvec3(s.bounds().extent()));
    std::vector<BenchView> out;
    while (out.size() < kViewsPerKind) {
        const BenchCell c = random_cell(s, rng);
        out.push_back(bench_view(make(c, rng, diagonal)));
    }
    return out;
}

// Point-samples from the exit face of random cells.
std::vector<BenchView> point_views(const scene::Scene& s, std::uint64_t seed) {
    return cell_views(s, seed, [](const BenchCell& c, Rng& rng, double diagonal) {
        raster::PointSampleView p;
        p.face = c.face;
        for (int k = 0; k < 3; ++k) p.origin[k] = rng.uniform(c.lo[k], c.hi[k]);
        p.origin[p.face.axis()] = p.face.sign() > 0 ? c.hi[p.face.axis()] : c.lo[p.face.axis()];
        p.u0 = c.u0;
        p.u1 = c.u1;
        p.v0 = c.v0;
        p.v1 = c.v1;
        p.near = 1e-4 * diagonal;
        p.far = 2.0 * diagonal;
        return p;
    });
}

// Area-samples (sheared orthographic views) from the exit face of random
// cells, the face the cell's directions leave through, in a direction of
// the cell.
std::vector<BenchView> area_views(const scene::Scene& s, std::uint64_t seed) {
    return cell_views(s, seed, [](const BenchCell& c, Rng& rng, double diagonal) {
        raster::AreaSampleView a;
        a.box_lo = c.lo;
        a.box_hi = c.hi;
        a.face = c.face;
        a.normal_axis = c.face.axis();
        a.high_side = c.face.sign() > 0;
        a.u = rng.uniform(c.u0, c.u1);
        a.v = rng.uniform(c.v0, c.v1);
        a.far = 2.0 * diagonal;
        return a;
    });
}

std::vector<std::unique_ptr<BenchScene>> load_scenes() {
    std::vector<std::unique_ptr<BenchScene>> scenes;
    auto add = [&](std::string name, scene::Scene s, const std::vector<scene::Viewpoint>& views) {
        auto b = std::make_unique<BenchScene>();
        b->name = std::move(name);
        b->scene = std::move(s);
        b->camera = camera_views(b->scene, views);
        b->point = point_views(b->scene, 7);
        b->area = area_views(b->scene, 11);
        scenes.push_back(std::move(b));
    };
    // The shared scenes with their authors' viewpoints: a scanned mesh, and
    // two game levels (interiors where occlusion dominates, the preprocess's
    // case), a small one and a larger, curved one.
    for (const auto& [name, file] : {std::pair{"bunny", "stanford-bunny"},
                                     std::pair{"dm1", "oa_dm1"}, std::pair{"dm5", "oa_dm5"}}) {
        if (const auto obj = shared_scene(std::string(file) + ".obj")) {
            add(name, scene::load_obj(*obj),
                scene::load_views(obj->parent_path() / (std::string(file) + ".views")));
        }
    }
    scene::RoomsScene rooms = scene::generate_rooms({});
    add("rooms", std::move(rooms.scene), rooms.views);
    return scenes;
}

std::vector<std::uint32_t> first_ids(const scene::Scene& s, std::uint32_t count) {
    std::vector<std::uint32_t> ids(std::min(count, s.triangle_count()));
    for (std::uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
    return ids;
}

// The subset as a scene of its own (triangle k is ids[k]), for ray casters.
scene::Scene subset_scene(const scene::Scene& s, const std::vector<std::uint32_t>& ids) {
    std::vector<scene::Triangle> triangles;
    for (std::uint32_t id : ids) triangles.push_back(s.triangles()[id]);
    return scene::Scene(std::vector<glm::vec3>(s.positions().begin(), s.positions().end()),
                        std::move(triangles), "subset");
}

struct Case {
    const BenchScene* scene;
    const std::vector<BenchView>* views;
    std::uint32_t triangles;  // first this many, or all
    int size;
};

void report(benchmark::State& state, const Case& c, std::size_t drawn) {
    state.counters["renders/s"] =
        benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["Mtris/s"] =
        benchmark::Counter(double(drawn) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["Mpixels/s"] = benchmark::Counter(double(c.size) * c.size * 1e-6,
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

void soft(benchmark::State& state, Case c) {
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const ItemSet items(c.scene->scene, ids);
    std::vector<View> views;
    for (const BenchView& v : *c.views) views.push_back(v.view(c.size, c.size));
    raster::SoftRenderer renderer;
    ItemBuffer out, reference_out;
    // The kernel must be right before it is timed: its scalar reference.
    raster::SoftRenderer reference(raster::SoftConfig{.simd = false});
    renderer.render(items, views[0], out);
    reference.render(items, views[0], reference_out);
    if (out.ids != reference_out.ids) {
        state.SkipWithError("SIMD kernels disagree with the scalar reference");
        return;
    }
#if defined(RC5D_HAVE_OSMESA)
    raster::OsmesaRenderer gl;
    std::size_t same = 0, covered = 0;
    for (const View& v : views) {
        ItemBuffer a, b;
        renderer.render(items, v, a);
        gl.render(items, v, b);
        for (std::size_t p = 0; p < a.ids.size(); ++p) {
            if (a.ids[p] == kNoItem && b.ids[p] == kNoItem) continue;
            ++covered;
            same += a.ids[p] == b.ids[p] ? 1 : 0;
        }
    }
    state.counters["agree"] = covered ? double(same) / double(covered) : 1.0;
#endif
    std::size_t k = 0;
    for (auto _ : state) {
        renderer.render(items, views[k++ % views.size()], out);
        benchmark::DoNotOptimize(out.ids.data());
    }
    report(state, c, items.size());
}

// Building the ItemSet a render takes (once per candidate set): gathering
// the corners, choosing the storage order, boxing the batches.
void item_set(benchmark::State& state, const BenchScene* scene, std::uint32_t triangles) {
    const auto ids = first_ids(scene->scene, triangles);
    for (auto _ : state) {
        const ItemSet items(scene->scene, ids);
        benchmark::DoNotOptimize(items.corner(0, 0));
    }
    state.counters["builds/s"] =
        benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["Mtris/s"] = benchmark::Counter(double(ids.size()) * 1e-6,
                                                   benchmark::Counter::kIsIterationInvariantRate);
}

#if defined(RC5D_HAVE_OSMESA)
void osmesa(benchmark::State& state, Case c) {
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const ItemSet items(c.scene->scene, ids);
    std::vector<View> views;
    for (const BenchView& v : *c.views) views.push_back(v.view(c.size, c.size));
    raster::OsmesaRenderer renderer;
    ItemBuffer out;
    // llvmpipe compiles its shaders on the first frames.
    for (int warm = 0; warm < 8; ++warm)
        renderer.render(items, views[std::size_t(warm) % views.size()], out);
    std::size_t k = 0;
    for (auto _ : state) {
        renderer.render(items, views[k++ % views.size()], out);
        benchmark::DoNotOptimize(out.ids.data());
    }
    report(state, c, items.size());
}
#endif

#if defined(RC5D_HAVE_OSMESA)
// Soft and OSMesa on the same views in alternating spells of about 2 ms
// each, each spell timed on its own: this machine's slow phases, which last
// seconds to minutes, then fall on both, and the ratio ("x", soft's renders
// per second over OSMesa's) is steadier than that of the separate soft/ and
// osmesa/ cases. (Not steady: the phases slow the two by different amounts,
// and single cases still move by 10% to 50% between whole runs here.)
void paired(benchmark::State& state, Case c) {
    using Clock = std::chrono::steady_clock;
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const ItemSet items(c.scene->scene, ids);
    std::vector<View> views;
    for (const BenchView& v : *c.views) views.push_back(v.view(c.size, c.size));
    raster::SoftRenderer soft;
    raster::OsmesaRenderer gl;
    ItemBuffer out;
    std::size_t k = 0;
    // Renders `count` views with `renderer`, and the seconds it took.
    const auto spell = [&](raster::Renderer& renderer, std::size_t count) {
        const auto start = Clock::now();
        for (std::size_t n = 0; n < count; ++n) {
            renderer.render(items, views[k++ % views.size()], out);
            benchmark::DoNotOptimize(out.ids.data());
        }
        return std::chrono::duration<double>(Clock::now() - start).count();
    };
    // Warm both (llvmpipe compiles its shaders on the first frames), then
    // size the spells.
    spell(gl, 8);
    spell(soft, 8);
    const auto renders_in = [&](raster::Renderer& renderer, double seconds) {
        const double each = spell(renderer, 8) / 8.0;
        return std::max<std::size_t>(1, static_cast<std::size_t>(seconds / each));
    };
    const std::size_t soft_count = renders_in(soft, 2e-3), gl_count = renders_in(gl, 2e-3);
    double soft_seconds = 0.0, gl_seconds = 0.0;
    std::size_t soft_renders = 0, gl_renders = 0;
    for (auto _ : state) {
        soft_seconds += spell(soft, soft_count);
        soft_renders += soft_count;
        gl_seconds += spell(gl, gl_count);
        gl_renders += gl_count;
    }
    const double soft_rate = double(soft_renders) / soft_seconds;
    const double gl_rate = double(gl_renders) / gl_seconds;
    state.counters["soft/s"] = soft_rate;
    state.counters["osmesa/s"] = gl_rate;
    state.counters["x"] = soft_rate / gl_rate;
}
#endif

// The rays of every view at this size, generated before timing.
std::vector<std::vector<Ray>> view_rays(const Case& c) {
    std::vector<std::vector<Ray>> rays;
    for (const BenchView& v : *c.views) {
        std::vector<Ray> r;
        r.reserve(std::size_t(c.size) * std::size_t(c.size));
        for (int j = 0; j < c.size; ++j) {
            for (int i = 0; i < c.size; ++i) r.push_back(v.ray(i, j, c.size, c.size));
        }
        rays.push_back(std::move(r));
    }
    return rays;
}

void bvh(benchmark::State& state, Case c) {
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const scene::Scene sub = subset_scene(c.scene->scene, ids);
    const tracer::Bvh accel(sub);
    const auto rays = view_rays(c);
    std::vector<std::uint32_t> out(std::size_t(c.size) * std::size_t(c.size));
    std::size_t k = 0;
    for (auto _ : state) {
        const std::vector<Ray>& r = rays[k++ % rays.size()];
        for (std::size_t p = 0; p < r.size(); ++p) out[p] = accel.closest_hit(r[p]).id;
        benchmark::DoNotOptimize(out.data());
    }
    report(state, c, ids.size());
}

#if defined(RC5D_HAVE_EMBREE)
void embree(benchmark::State& state, Case c) {
    const auto ids = first_ids(c.scene->scene, c.triangles);
    const EmbreeScene accel(c.scene->scene, ids);
    const int n = c.size;
    // Rays in 4 x 4 pixel tiles, so that each packet is coherent.
    std::vector<std::vector<Ray>> rays;
    for (const std::vector<Ray>& view : view_rays(c)) {
        std::vector<Ray> tiled;
        for (int ty = 0; ty < n; ty += 4) {
            for (int tx = 0; tx < n; tx += 4) {
                for (int j = ty; j < std::min(n, ty + 4); ++j) {
                    for (int i = tx; i < std::min(n, tx + 4); ++i) {
                        tiled.push_back(view[std::size_t(j) * std::size_t(n) + std::size_t(i)]);
                    }
                }
            }
        }
        rays.push_back(std::move(tiled));
    }
    std::vector<std::uint32_t> out(std::size_t(n) * std::size_t(n) + 16);
    std::size_t k = 0;
    for (auto _ : state) {
        const std::vector<Ray>& r = rays[k++ % rays.size()];
        for (std::size_t p = 0; p < r.size(); p += 16) {
            accel.closest16(&r[p], int(std::min<std::size_t>(16, r.size() - p)), &out[p]);
        }
        benchmark::DoNotOptimize(out.data());
    }
    report(state, c, ids.size());
}
#endif

}  // namespace
}  // namespace rc5d::bench

int main(int argc, char** argv) {
    using namespace rc5d::bench;
    benchmark::Initialize(&argc, argv);
    const auto scenes = load_scenes();
    // RC5D_BENCH_ITERATIONS (bench_support.h) fixes the iteration counts.
    const benchmark::IterationCount fixed_iterations = fixed_iterations_from_env();
    for (const auto& s : scenes) {
        for (std::uint32_t triangles : {1000u, 10000u, 0xFFFFFFFFu}) {
            const std::string subset = triangles == 0xFFFFFFFFu ? "all" : std::to_string(triangles);
            benchmark::RegisterBenchmark(("itemset/" + s->name + "/" + subset).c_str(), item_set,
                                         s.get(), triangles);
        }
    }
    for (const auto& s : scenes) {
        for (const auto& [kind, views] :
             {std::pair{"camera", &s->camera}, std::pair{"point", &s->point},
              std::pair{"area", &s->area}}) {
            for (std::uint32_t triangles : {1000u, 10000u, 0xFFFFFFFFu}) {
                // (A subset as large as the scene is the "all" case.)
                if (triangles != 0xFFFFFFFFu && triangles >= s->scene.triangle_count()) continue;
                const std::string subset =
                    triangles == 0xFFFFFFFFu ? "all" : std::to_string(triangles);
                for (int size : {32, 64, 128, 256, 512}) {
                    const Case c{s.get(), views, triangles, size};
                    const std::string name =
                        s->name + "/" + kind + "/" + subset + "/" + std::to_string(size);
                    auto* b = benchmark::RegisterBenchmark(("soft/" + name).c_str(), soft, c);
                    if (fixed_iterations > 0) b->Iterations(fixed_iterations);
#if defined(RC5D_HAVE_OSMESA)
                    benchmark::RegisterBenchmark(("osmesa/" + name).c_str(), osmesa, c);
                    benchmark::RegisterBenchmark(("paired/" + name).c_str(), paired, c);
#endif
#if defined(RC5D_HAVE_EMBREE)
                    benchmark::RegisterBenchmark(("embree16/" + name).c_str(), embree, c);
#endif
                    benchmark::RegisterBenchmark(("bvh/" + name).c_str(), bvh, c);
                }
            }
        }
    }
    RatioReporter reporter("renders/s", "soft");
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
