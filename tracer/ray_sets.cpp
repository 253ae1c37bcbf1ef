#include "tracer/ray_sets.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "scene/camera.h"
#include "common/check.h"

namespace rc5d::tracer {

glm::dvec3 random_direction(Rng& rng) {
    const double z = rng.uniform(-1.0, 1.0);
    const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
}

std::vector<Ray> primary_rays(std::span<const scene::Viewpoint> views, int width, int height) {
    std::vector<Ray> rays;
    rays.reserve(views.size() * std::size_t(width) * std::size_t(height));
    for (const scene::Viewpoint& view : views) {
        const scene::PinholeCamera camera(view, width, height);
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) rays.push_back(camera.ray(x, y));
        }
    }
    return rays;
}

std::vector<Ray> sampled_primary_rays(std::span<const scene::Viewpoint> views, int width,
                                      int height, std::size_t count, std::uint64_t seed) {
    RC5D_CHECK(!views.empty());
    Rng rng(seed);
    std::vector<scene::PinholeCamera> cameras;
    for (const scene::Viewpoint& view : views) cameras.emplace_back(view, width, height);
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t k = 0; k < count; ++k) {
        const scene::PinholeCamera& camera = cameras[k % cameras.size()];
        const int x = static_cast<int>(rng.below(static_cast<std::uint32_t>(width)));
        const int y = static_cast<int>(rng.below(static_cast<std::uint32_t>(height)));
        rays.push_back(camera.ray(x, y));
    }
    return rays;
}

std::vector<Ray> random_rays(const scene::Scene& scene, std::size_t count, std::uint64_t seed) {
    Rng rng(seed);
    const glm::dvec3 lo(scene.bounds().lo), hi(scene.bounds().hi);
    const glm::dvec3 margin = 0.1 * (hi - lo);
    std::vector<Ray> rays(count);
    for (Ray& ray : rays) {
        // One draw per statement: the order of a call's arguments is
        // unspecified, and the rays must not depend on the compiler. (This
        // is the order GCC used, so its ray sets stay as they were.)
        const double z = rng.uniform(lo.z - margin.z, hi.z + margin.z);
        const double y = rng.uniform(lo.y - margin.y, hi.y + margin.y);
        const double x = rng.uniform(lo.x - margin.x, hi.x + margin.x);
        ray.org = glm::vec3(x, y, z);
        ray.dir = glm::vec3(random_direction(rng));
    }
    return rays;
}

std::vector<Ray> surface_rays(const scene::Scene& scene, std::size_t count, std::uint64_t seed) {
    RC5D_CHECK_LT(scene.degenerate_count(), scene.triangle_count());
    Rng rng(seed);
    const float eps = 1e-4f * glm::length(scene.bounds().extent());
    std::vector<Ray> rays;
    rays.reserve(count);
    while (rays.size() < count) {
        const std::uint32_t id = rng.below(scene.triangle_count());
        if (scene.is_degenerate(id)) continue;
        const auto v = scene.vertices(id);
        double u = rng.uniform(), w = rng.uniform();
        if (u + w > 1.0) {
            u = 1.0 - u;
            w = 1.0 - w;
        }
        Ray ray;
        ray.org = glm::vec3((1.0 - u - w) * glm::dvec3(v[0]) + u * glm::dvec3(v[1]) +
                            w * glm::dvec3(v[2]));
        ray.dir = glm::vec3(random_direction(rng));
        ray.tmin = rays.size() % 2 == 0 ? 0.0f : eps;
        rays.push_back(ray);
    }
    return rays;
}

}  // namespace rc5d::tracer
