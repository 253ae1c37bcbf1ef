// Ray classification (paper section 3, the query: "the ray is classified
// to a leaf of the 5D tree and tested against its candidates only").
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "common/ray.h"
#include "common/ray_space.h"
#include "kdtree5d/tree.h"

namespace rc5d::kdtree5d {

// The leaf a ray falls in and that leaf's cell.
struct Leaf {
    std::uint32_t node = 0;  // index into Tree5D::nodes
    Cell5D cell;
};

// The leaf whose Cell5D contains the ray, its origin moved to where it
// enters the root box when outside (enter_box). Nothing for a ray that
// misses the box within [tmin, tmax], whose direction is zero, or whose
// origin or direction has a non-finite component. The walk takes the child Cell5D::contains would
// (half open: a coordinate on a split's midpoint goes to the upper child).
[[nodiscard]] std::optional<Leaf> classify(const Tree5D& tree, const Ray& ray);

// The ray as a point of ray space, as classify sees it: the origin moved to
// where it enters the root box and clamped into the (double) box, and the
// direction's face and (u, v). Nothing when classify gives nothing.
struct RayPoint {
    glm::dvec3 origin{0.0};
    DirectionCoordinates direction;
};
[[nodiscard]] std::optional<RayPoint> ray_point(const Tree5D& tree, const Ray& ray);

// The leaf's candidate list (ids ascending).
[[nodiscard]] std::span<const std::uint32_t> candidates(const Tree5D& tree, const Leaf& leaf);

}  // namespace rc5d::kdtree5d
