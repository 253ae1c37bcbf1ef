// The origin box the six roots of the 5D tree share (DESIGN.md,
// Conventions): the scene's bounding box enlarged by a relative epsilon.
// One definition for the tree, the `cell` command and the tests, since the
// samples' planes (point_sample_near, point_sample_far, area_sample_far)
// and every dyadic bound below a root follow from it.
#pragma once

#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace rc5d::visibility {

struct RootBox {
    glm::dvec3 lo{0.0}, hi{0.0};

    // Whether the closed box [lo, hi] lies inside the closed root box.
    [[nodiscard]] bool contains(const glm::dvec3& box_lo, const glm::dvec3& box_hi) const {
        for (int k = 0; k < 3; ++k) {
            if (!(box_lo[k] >= lo[k] && box_hi[k] <= hi[k])) return false;
        }
        return true;
    }
};

// The scene's bounds grown on every side by 1e-3 of their extent along that
// axis plus 1e-6 (in the scene's units): triangles that lie on the bounds (a
// floor, an outer wall) then lie strictly inside the roots rather than on
// their sides, and the absolute part gives a flat scene's thin axis some
// depth.
[[nodiscard]] RootBox root_box(const scene::Scene& scene);

}  // namespace rc5d::visibility
