// What a ray query reports, and what it cost.
#pragma once

#include <cstdint>
#include <limits>

#include "scene/scene.h"

namespace rc5d::tracer {

// The nearest hit: triangle id, ray parameter t and barycentrics, the point
// being (1 - u - v) * a + u * b + v * c for the triangle's corners a, b, c.
// DESIGN.md: on equal t the smaller id wins.
struct Hit {
    std::uint32_t id = kNoItem;
    float t = std::numeric_limits<float>::infinity();
    float u = 0.0f;
    float v = 0.0f;

    [[nodiscard]] bool hit() const { return id != kNoItem; }
    // Whether this hit loses to one at (t, id): nearer first, then the
    // smaller id. The order is total, so the winner does not depend on the
    // order in which triangles are tested.
    [[nodiscard]] bool loses_to(float other_t, std::uint32_t other_id) const {
        return other_t < t || (other_t == t && other_id < id);
    }
};

// Work done for one or more rays (the paper's Table 4 counts tests per ray).
struct RayStats {
    std::uint64_t triangle_tests = 0;
    std::uint64_t node_visits = 0;

    RayStats& operator+=(const RayStats& o) {
        triangle_tests += o.triangle_tests;
        node_visits += o.node_visits;
        return *this;
    }
};

}  // namespace rc5d::tracer
