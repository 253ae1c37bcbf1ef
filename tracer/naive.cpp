#include "tracer/naive.h"

#include "tracer/nearest_hit.h"
#include "tracer/watertight.h"

namespace rc5d::tracer {

namespace {

// The nearest hit among `ids` (any range of triangle ids).
template <typename Ids>
Hit nearest_among(const scene::Scene& scene, const Ids& ids, const Ray& ray, RayStats* stats) {
    const WatertightRay wray(ray);
    Hit best;
    float tmax = ray.tmax;
    std::uint64_t tests = 0;
    for (const std::uint32_t id : ids) {
        if (scene.is_degenerate(id)) continue;
        ++tests;
        const auto v = scene.vertices(id);
        nearest_hit_step(wray, v[0], v[1], v[2], id, best, tmax);
    }
    if (stats != nullptr) stats->triangle_tests += tests;
    return best;
}

// The ids 0 .. n-1 as a range. (Not std::views::iota: clang 14 with
// libstdc++ 12, the fuzz preset's pair, rejects it.)
struct AllIds {
    std::uint32_t n;
    struct Iterator {
        std::uint32_t id;
        std::uint32_t operator*() const { return id; }
        Iterator& operator++() {
            ++id;
            return *this;
        }
        bool operator!=(const Iterator& other) const { return id != other.id; }
    };
    [[nodiscard]] Iterator begin() const { return {0}; }
    [[nodiscard]] Iterator end() const { return {n}; }
};

}  // namespace

Hit nearest_hit(const scene::Scene& scene, std::span<const std::uint32_t> ids, const Ray& ray,
                RayStats* stats) {
    return nearest_among(scene, ids, ray, stats);
}

Hit naive_closest_hit(const scene::Scene& scene, const Ray& ray, RayStats* stats) {
    return nearest_among(scene, AllIds{scene.triangle_count()}, ray, stats);
}

bool naive_any_hit(const scene::Scene& scene, const Ray& ray, RayStats* stats) {
    const WatertightRay wray(ray);
    std::uint64_t tests = 0;
    bool hit = false;
    for (std::uint32_t id = 0; id < scene.triangle_count() && !hit; ++id) {
        if (scene.is_degenerate(id)) continue;
        ++tests;
        const auto v = scene.vertices(id);
        float t, u, w;
        hit = intersect_watertight(wray, v[0], v[1], v[2], ray.tmax, t, u, w);
    }
    if (stats != nullptr) stats->triangle_tests += tests;
    return hit;
}

}  // namespace rc5d::tracer
