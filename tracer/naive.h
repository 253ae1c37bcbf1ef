// Naive ray shooting: every triangle, in id order. The brute-force truth the
// BVH is tested against, and the paper's baseline ("speed-up vs naive").
#pragma once

#include "common/ray.h"
#include "scene/scene.h"
#include "tracer/hit.h"

namespace rc5d::tracer {

// Degenerate triangles are skipped (never hit, not counted as tests).
[[nodiscard]] Hit naive_closest_hit(const scene::Scene& scene, const Ray& ray,
                                    RayStats* stats = nullptr);
[[nodiscard]] bool naive_any_hit(const scene::Scene& scene, const Ray& ray,
                                 RayStats* stats = nullptr);

}  // namespace rc5d::tracer
