// The rounding margins that let a float bound cull without changing an
// exact answer, shared by the BVH's slab tests (bvh.cpp) and the 5D leaves'
// lower bounds of t (kdtree5d/shoot.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/aabb.h"
#include "common/ray.h"

namespace rc5d::tracer {

// Padding of every box for the rounding of the triangle test and the slab
// test: the hit point the watertight test reports may lie outside the
// triangle's exact box by a few ulps of the coordinates' magnitude, and the
// slab test's own error is relative to the ray's distance, which for rays
// that start in the scene is within twice that magnitude.
inline constexpr float kPaddingScale = 0x1p-18f;

// Ize 2013: scaling the far distance by 1 + 2 gamma(3) makes the float slab
// test conservative for t >= 0.
inline constexpr float kRobustFar = 1.0f + 2.0f * (3.0f * 0x1p-24f) / (1.0f - 3.0f * 0x1p-24f);

// The largest |coordinate| of the box.
inline float magnitude_of(const Aabb& bounds) {
    float magnitude = 0.0f;
    for (int k = 0; k < 3; ++k) {
        magnitude = std::max({magnitude, std::abs(bounds.lo[k]), std::abs(bounds.hi[k])});
    }
    return magnitude;
}

// The padding of boxes in a scene of that magnitude.
inline float box_padding(float magnitude) {
    return std::max(magnitude * kPaddingScale, std::numeric_limits<float>::min());
}

// A ray from farther out than the scene's magnitude makes errors in
// proportion to its own coordinates: the extra padding it needs.
inline float extra_padding(const Ray& ray, float magnitude) {
    const float reach = std::max({std::abs(ray.org.x), std::abs(ray.org.y), std::abs(ray.org.z)});
    return std::max(0.0f, reach - magnitude) * kPaddingScale;
}

}  // namespace rc5d::tracer
