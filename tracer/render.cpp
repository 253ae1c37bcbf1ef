#include "tracer/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>

#include <glm/geometric.hpp>

#include "common/check.h"
#include "tracer/naive.h"

namespace rc5d::tracer {

Hit NaiveAccelerator::closest_hit(const Ray& ray, RayStats* stats) const {
    return naive_closest_hit(scene_, ray, stats);
}

PrimaryImage trace_primary(const Accelerator& accelerator, const scene::PinholeCamera& camera,
                           const ProgressFn& progress) {
    PrimaryImage image;
    image.width = camera.width();
    image.height = camera.height();
    const std::size_t pixels = std::size_t(image.width) * std::size_t(image.height);
    image.ids.resize(pixels);
    image.t.resize(pixels);
    image.tests.resize(pixels);
    std::atomic<std::size_t> rows_done{0};
    tbb::parallel_for(tbb::blocked_range<int>(0, image.height),
                      [&](const tbb::blocked_range<int>& rows) {
                          for (int y = rows.begin(); y < rows.end(); ++y) {
                              for (int x = 0; x < image.width; ++x) {
                                  RayStats stats;
                                  const Hit hit = accelerator.closest_hit(camera.ray(x, y), &stats);
                                  const std::size_t p =
                                      std::size_t(y) * std::size_t(image.width) + std::size_t(x);
                                  image.ids[p] = hit.id;
                                  image.t[p] = hit.t;
                                  image.tests[p] = static_cast<std::uint32_t>(stats.triangle_tests);
                              }
                              const std::size_t done = ++rows_done;
                              if (progress) progress(done, std::size_t(image.height));
                          }
                      });
    return image;
}

Image shade_image(const scene::Scene& scene, const scene::PinholeCamera& camera,
                  std::span<const std::uint32_t> ids) {
    RC5D_CHECK_EQ(ids.size(), std::size_t(camera.width()) * std::size_t(camera.height()));
    Image image(camera.width(), camera.height());
    const Rgb background{28, 32, 40};
    tbb::parallel_for(0, camera.height(), [&](int y) {
        for (int x = 0; x < camera.width(); ++x) {
            const std::uint32_t id = ids[std::size_t(y) * std::size_t(camera.width()) + x];
            if (id == kNoItem) {
                image.at(x, y) = background;
                continue;
            }
            const auto v = scene.vertices(id);
            const glm::dvec3 n = glm::cross(glm::dvec3(v[1] - v[0]), glm::dvec3(v[2] - v[0]));
            const glm::dvec3 d = camera.direction(x + 0.5, y + 0.5);
            const double length = glm::length(n) * glm::length(d);
            const double lambert = length > 0.0 ? std::abs(glm::dot(n, d)) / length : 0.0;
            // A little ambient light keeps grazing surfaces visible.
            image.at(x, y) = grey(0.08 + 0.92 * lambert);
        }
    });
    return image;
}

Image ids_image(int width, int height, std::span<const std::uint32_t> ids) {
    RC5D_CHECK_EQ(ids.size(), std::size_t(width) * std::size_t(height));
    Image image(width, height);
    for (std::size_t p = 0; p < ids.size(); ++p) image.pixels[p] = id_colour(ids[p]);
    return image;
}

Image cost_image(int width, int height, std::span<const std::uint32_t> costs, std::uint32_t scale) {
    RC5D_CHECK_EQ(costs.size(), std::size_t(width) * std::size_t(height));
    Image image(width, height);
    const double inverse = scale > 0 ? 1.0 / double(scale) : 0.0;
    for (std::size_t p = 0; p < costs.size(); ++p) {
        image.pixels[p] = heat_colour(double(costs[p]) * inverse);
    }
    return image;
}

}  // namespace rc5d::tracer
