// The exact reference in one place: "the nearest hit among these triangles".
// The naive loop, the BVH's leaves and the 5D tree's leaves all take their
// hits from nearest_hit_step, so that every shooter answers a ray with the
// same (t, id) whenever it tests the triangle that answer names.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "common/ray.h"
#include "scene/scene.h"
#include "tracer/hit.h"
#include "tracer/watertight.h"

namespace rc5d::tracer {

// Tests triangle `id` (corners a, b, c) and keeps it in `best` when it is
// nearer, or as near with a smaller id. `tmax` is the interval's end, lowered
// to each hit kept: a later triangle can only win at t <= tmax.
template <bool kRefuseEdgeOn = true>
inline void nearest_hit_step(const WatertightRay& ray, const glm::vec3& a, const glm::vec3& b,
                             const glm::vec3& c, std::uint32_t id, Hit& best, float& tmax) {
    float t, u, v;
    if (intersect_watertight<kRefuseEdgeOn>(ray, a, b, c, tmax, t, u, v) && best.loses_to(t, id)) {
        best = Hit{id, t, u, v};
        tmax = t;
    }
}

// The nearest hit of `ray` among the scene's triangles `ids` (any order;
// degenerate ones are skipped, neither hit nor counted as tests).
[[nodiscard]] Hit nearest_hit(const scene::Scene& scene, std::span<const std::uint32_t> ids,
                              const Ray& ray, RayStats* stats = nullptr);

}  // namespace rc5d::tracer
