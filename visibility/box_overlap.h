// Which triangles intersect a cell's origin box: the first half of a
// candidate set (DESIGN.md, Candidate sets). A ray that starts inside the
// box can hit such a triangle before it leaves the box, where no sample on
// the box's surface sees it, so every one of them is a candidate.
#pragma once

#include <glm/vec3.hpp>

namespace rc5d::visibility {

// Whether the triangle (a, b, c) and the closed box [lo, hi] share a point
// (touching counts). The separating axis test of Akenine-Möller 2001 ("Fast
// 3D triangle-box overlap testing"): the box's three axes, the triangle's
// normal and the nine cross products of box axes and triangle edges, in
// double. A degenerate triangle (a segment or a point) is tested as what it
// is: the normal axis then says nothing and the others decide.
[[nodiscard]] bool triangle_overlaps_box(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                                         const glm::dvec3& lo, const glm::dvec3& hi);

}  // namespace rc5d::visibility
