// The ray sets that tests, benchmarks and the evaluation shoot: primary rays
// from viewpoints, uniformly random rays, and rays leaving the surfaces.
// Each is a function of its arguments and seed alone.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "common/random.h"
#include "common/ray.h"
#include "scene/scene.h"
#include "scene/views.h"

namespace rc5d::tracer {

// A direction uniform on the unit sphere.
[[nodiscard]] glm::dvec3 random_direction(Rng& rng);

// Every pixel centre of a width x height picture from each view, view by
// view, rows top to bottom.
[[nodiscard]] std::vector<Ray> primary_rays(std::span<const scene::Viewpoint> views, int width,
                                            int height);
// `count` primary rays at random pixels of a width x height picture, the
// views taken in turn.
[[nodiscard]] std::vector<Ray> sampled_primary_rays(std::span<const scene::Viewpoint> views,
                                                    int width, int height, std::size_t count,
                                                    std::uint64_t seed);
// Origins uniform in the scene's box grown by 10% each way, directions
// uniform on the sphere.
[[nodiscard]] std::vector<Ray> random_rays(const scene::Scene& scene, std::size_t count,
                                           std::uint64_t seed);
// Origins uniform on random non-degenerate triangles, directions uniform on
// the sphere; every other ray has tmin = 0 (it may hit its own triangle at
// t about 0), the rest a tmin of 1e-4 of the scene's diagonal, as secondary
// rays use.
[[nodiscard]] std::vector<Ray> surface_rays(const scene::Scene& scene, std::size_t count,
                                            std::uint64_t seed);

}  // namespace rc5d::tracer
