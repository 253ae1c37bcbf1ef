// Axis-aligned bounding box over glm vectors.
#pragma once

#include <algorithm>
#include <limits>

#include <glm/vec3.hpp>

#include "common/axis.h"

namespace rc5d {

struct Aabb {
    glm::vec3 lo{std::numeric_limits<float>::infinity()};
    glm::vec3 hi{-std::numeric_limits<float>::infinity()};

    void extend(const glm::vec3& p) {
        lo = glm::vec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
        hi = glm::vec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
    }
    // Componentwise, so that an empty box (lo = +inf, hi = -inf) changes nothing.
    void extend(const Aabb& b) {
        lo = glm::vec3(std::min(lo.x, b.lo.x), std::min(lo.y, b.lo.y), std::min(lo.z, b.lo.z));
        hi = glm::vec3(std::max(hi.x, b.hi.x), std::max(hi.y, b.hi.y), std::max(hi.z, b.hi.z));
    }
    [[nodiscard]] bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    [[nodiscard]] glm::vec3 extent() const { return hi - lo; }
    // (Halves first, as lo + hi overflows beyond 1.7e38. Halving is exact
    // but for subnormals, so wherever the sum does not overflow these are
    // the bits of (lo + hi) / 2.)
    [[nodiscard]] glm::vec3 centre() const { return lo * 0.5f + hi * 0.5f; }
    // Half the surface area: all SAH needs is ratios.
    [[nodiscard]] float half_area() const {
        if (empty()) return 0.0f;
        const glm::vec3 e = extent();
        return e.x * e.y + e.y * e.z + e.z * e.x;
    }
    [[nodiscard]] int largest_axis() const {
        const glm::vec3 e = extent();
        return rc5d::largest_axis(e.x, e.y, e.z);
    }
    [[nodiscard]] bool contains(const glm::vec3& p) const {
        return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z &&
               p.z <= hi.z;
    }
};

}  // namespace rc5d
