#include "eval/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "common/check.h"
#include "common/error.h"
#include "common/random.h"
#include "tracer/ray_sets.h"

namespace rc5d::eval {

std::string_view ray_kind_name(RayKind kind) {
    switch (kind) {
        case RayKind::kPrimary: return "primary";
        case RayKind::kDiffuse: return "diffuse";
        case RayKind::kRandom: return "random";
    }
    return "?";
}

RayKind parse_ray_kind(std::string_view text, std::string_view option) {
    for (RayKind kind : {RayKind::kPrimary, RayKind::kDiffuse, RayKind::kRandom}) {
        if (text == ray_kind_name(kind)) return kind;
    }
    throw_bad_input(option, "is \"" + std::string(text) + "\"; give primary, diffuse or random");
}

Summary summarise(std::span<const double> values) {
    Summary s;
    if (values.empty()) return s;
    s.min = *std::min_element(values.begin(), values.end());
    s.max = *std::max_element(values.begin(), values.end());
    double sum = 0.0;
    for (double v : values) sum += v;
    s.avg = sum / double(values.size());
    double squares = 0.0;
    for (double v : values) squares += (v - s.avg) * (v - s.avg);
    s.std = std::sqrt(squares / double(values.size()));
    return s;
}

std::optional<Ray> diffuse_bounce(const scene::Scene& scene, const Ray& primary,
                                  const tracer::Hit& hit, std::uint64_t seed,
                                  std::uint64_t which) {
    if (!hit.hit()) return std::nullopt;
    const auto v = scene.vertices(hit.id);
    const glm::dvec3 a(v[0]), b(v[1]), c(v[2]);
    glm::dvec3 n = glm::cross(b - a, c - a);
    const double length = glm::length(n);
    if (!(length > 0.0) || !std::isfinite(length)) return std::nullopt;
    n /= length;
    if (glm::dot(n, glm::dvec3(primary.dir)) > 0.0) n = -n;
    // The hit point by its barycentrics: on the triangle, whatever t's rounding.
    const glm::dvec3 p = (1.0 - double(hit.u) - double(hit.v)) * a + double(hit.u) * b +
                         double(hit.v) * c;
    // An orthonormal frame (t1, t2, n) and a cosine-weighted direction in it.
    const glm::dvec3 helper = std::abs(n.x) < 0.5 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 t1 = glm::normalize(glm::cross(helper, n));
    const glm::dvec3 t2 = glm::cross(n, t1);
    Rng rng = Rng::stream(seed, which);
    const double phi = 2.0 * std::numbers::pi * rng.uniform();
    const double r2 = rng.uniform();
    const double r = std::sqrt(r2);
    const glm::dvec3 d = r * std::cos(phi) * t1 + r * std::sin(phi) * t2 + std::sqrt(1.0 - r2) * n;
    Ray ray;
    ray.org = glm::vec3(p);
    ray.dir = glm::vec3(d);
    ray.tmin = 1e-4f * glm::length(scene.bounds().extent());
    return ray;
}

namespace {

using Clock = std::chrono::steady_clock;

// The rays of group g, with the pixel each came from (primary and diffuse).
struct Group {
    std::vector<Ray> rays;
    std::vector<std::uint32_t> pixel;
    std::vector<std::uint32_t> primary_reference;
};

std::vector<tracer::Hit> reference_hits(const tracer::Bvh& bvh, std::span<const Ray> rays,
                                        std::uint64_t* tests) {
    std::vector<tracer::Hit> hits(rays.size());
    tbb::combinable<std::uint64_t> counted([] { return std::uint64_t{0}; });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          tracer::RayStats stats;
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              hits[i] = bvh.closest_hit(rays[i], &stats);
                          }
                          counted.local() += stats.triangle_tests;
                      });
    if (tests != nullptr) *tests += counted.combine(std::plus<>());
    return hits;
}

Group make_group(const scene::Scene& scene, const tracer::Bvh& bvh,
                 std::span<const scene::Viewpoint> views, const EvalConfig& config,
                 std::size_t g) {
    Group group;
    if (config.rays == RayKind::kRandom) {
        const std::size_t count = std::size_t(config.width) * std::size_t(config.height);
        group.rays = tracer::random_rays(scene, count, Rng::stream(config.seed, g).next());
        return group;
    }
    const scene::Viewpoint view[] = {views[g]};
    std::vector<Ray> primary = tracer::primary_rays(view, config.width, config.height);
    if (config.rays == RayKind::kPrimary) {
        group.rays = std::move(primary);
        group.pixel.resize(group.rays.size());
        for (std::size_t i = 0; i < group.pixel.size(); ++i) group.pixel[i] = std::uint32_t(i);
        return group;
    }
    const std::vector<tracer::Hit> hits = reference_hits(bvh, primary, nullptr);
    group.primary_reference.resize(hits.size());
    for (std::size_t i = 0; i < primary.size(); ++i) {
        group.primary_reference[i] = hits[i].id;
        const std::uint64_t which = (std::uint64_t(g) << 32) | i;
        if (auto bounce = diffuse_bounce(scene, primary[i], hits[i], config.seed, which)) {
            group.rays.push_back(*bounce);
            group.pixel.push_back(std::uint32_t(i));
        }
    }
    return group;
}

// Rays per second of `shoot` over `rays` on `threads` threads, the fastest
// of `passes`. `shoot(run)` shoots a run of consecutive rays (in order, one
// thread) and returns something of the answers, so that the work stays.
template <typename Shoot>
double rays_per_second(std::span<const Ray> rays, int threads, int passes, const Shoot& shoot) {
    if (rays.empty()) return 0.0;
    double best = std::numeric_limits<double>::infinity();
    tbb::task_arena arena(threads);
    for (int pass = 0; pass < std::max(1, passes); ++pass) {
        const auto start = Clock::now();
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 1024),
                              [&](const tbb::blocked_range<std::size_t>& range) {
                                  // Keep the work from being optimised away.
                                  volatile std::uint32_t keep =
                                      shoot(rays.subspan(range.begin(), range.size()));
                                  (void)keep;
                              });
        });
        best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count());
    }
    return double(rays.size()) / best;
}

}  // namespace

EvalResult evaluate(const scene::Scene& scene, const tracer::Bvh& bvh,
                    const kdtree5d::VisibilityTree& tree, std::span<const scene::Viewpoint> views,
                    const EvalConfig& config, const EvalProgress& progress,
                    std::vector<GroupAnswers>* answers) {
    RC5D_CHECK(!views.empty());
    RC5D_CHECK(config.width >= 1 && config.height >= 1);
    EvalResult result;
    result.rays = config.rays;
    result.views = views.size();
    const std::size_t group_count = views.size();
    std::uint64_t bvh_tests = 0;
    kdtree5d::ShootStats stats;
    std::vector<Ray> all_rays;
    std::vector<double> shares;
    if (answers != nullptr) answers->clear();
    for (std::size_t g = 0; g < group_count; ++g) {
        Group group = make_group(scene, bvh, views, config, g);
        const std::vector<tracer::Hit> reference = reference_hits(bvh, group.rays, &bvh_tests);
        std::vector<tracer::Hit> five_d(group.rays.size());
        tree.intersect(group.rays, five_d, &stats);
        GroupError error;
        error.rays = group.rays.size();
        for (std::size_t i = 0; i < group.rays.size(); ++i) {
            error.wrong += reference[i].id != five_d[i].id ? 1 : 0;
        }
        result.groups.push_back(error);
        shares.push_back(error.share());
        if (answers != nullptr) {
            GroupAnswers& a = answers->emplace_back();
            a.reference.reserve(reference.size());
            a.five_d.reserve(five_d.size());
            for (const tracer::Hit& h : reference) a.reference.push_back(h.id);
            for (const tracer::Hit& h : five_d) a.five_d.push_back(h.id);
            a.pixel = std::move(group.pixel);
            a.primary_reference = std::move(group.primary_reference);
        }
        if (config.measure_speed) {
            all_rays.insert(all_rays.end(), group.rays.begin(), group.rays.end());
        }
        result.rays_total += group.rays.size();
        if (progress) progress(g + 1, group_count);
    }
    result.error = summarise(shares);

    const double rays = double(std::max<std::size_t>(result.rays_total, 1));
    result.tests_naive = double(scene.triangle_count() - scene.degenerate_count());
    result.tests_bvh = double(bvh_tests) / rays;
    result.tests_5d = double(stats.triangle_tests) / rays;
    result.classification_steps = double(stats.classification_steps) / rays;
    result.speedup_bvh = result.tests_bvh > 0.0 ? result.tests_naive / result.tests_bvh : 0.0;
    result.speedup_5d = result.tests_5d > 0.0 ? result.tests_naive / result.tests_5d : 0.0;

    // All threads: what the arena has, within a global_control limit
    // (rc5d-cpu eval --threads).
    result.threads = int(std::min<std::size_t>(
        std::size_t(tbb::this_task_arena::max_concurrency()),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    if (config.measure_speed) {
        // One ray after another; 5D through a cursor, as its batch form
        // shoots (kdtree5d/shoot.h: a ray in the last ray's leaf skips the
        // walk, with the same answer).
        const auto by_bvh = [&](std::span<const Ray> run) {
            std::uint32_t sink = 0;
            for (const Ray& r : run) sink ^= bvh.closest_hit(r).id;
            return sink;
        };
        const auto by_5d = [&](std::span<const Ray> run) {
            kdtree5d::VisibilityTree::Cursor cursor;
            std::uint32_t sink = 0;
            for (const Ray& r : run) sink ^= tree.intersect(r, cursor).id;
            return sink;
        };
        const int passes = config.timing_passes;
        result.one_thread.bvh = rays_per_second(all_rays, 1, passes, by_bvh);
        result.one_thread.five_d = rays_per_second(all_rays, 1, passes, by_5d);
        result.all_threads.bvh = rays_per_second(all_rays, result.threads, passes, by_bvh);
        result.all_threads.five_d = rays_per_second(all_rays, result.threads, passes, by_5d);
        if (config.embree) {
            const auto by_embree = [&](std::span<const Ray> run) {
                std::uint32_t sink = 0;
                for (const Ray& r : run) sink ^= config.embree(r);
                return sink;
            };
            result.one_thread.embree = rays_per_second(all_rays, 1, passes, by_embree);
            result.all_threads.embree =
                rays_per_second(all_rays, result.threads, passes, by_embree);
        }
    }
    return result;
}

}  // namespace rc5d::eval
