#include "visibility/box_overlap.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace rc5d::visibility {

namespace {

// Whether the projections of the triangle (corners v0, v1, v2, relative to
// the box's centre) and of the box (half extents h) onto `axis` overlap.
bool overlap_on(const glm::dvec3& axis, const glm::dvec3& v0, const glm::dvec3& v1,
                const glm::dvec3& v2, const glm::dvec3& h) {
    const double p0 = glm::dot(axis, v0), p1 = glm::dot(axis, v1), p2 = glm::dot(axis, v2);
    const double r = h.x * std::abs(axis.x) + h.y * std::abs(axis.y) + h.z * std::abs(axis.z);
    return std::min({p0, p1, p2}) <= r && std::max({p0, p1, p2}) >= -r;
}

}  // namespace

bool triangle_overlaps_box(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                           const glm::dvec3& lo, const glm::dvec3& hi) {
    // The box's axes first: the triangle's bounds against the box, which
    // needs no centre and so no rounding at all.
    for (int k = 0; k < 3; ++k) {
        const double tmin = std::min({double(a[k]), double(b[k]), double(c[k])});
        const double tmax = std::max({double(a[k]), double(b[k]), double(c[k])});
        if (tmin > hi[k] || tmax < lo[k]) return false;
    }
    const glm::dvec3 centre = lo * 0.5 + hi * 0.5;
    const glm::dvec3 h = hi * 0.5 - lo * 0.5;
    const glm::dvec3 v0 = glm::dvec3(a) - centre, v1 = glm::dvec3(b) - centre,
                     v2 = glm::dvec3(c) - centre;
    const glm::dvec3 edges[3] = {v1 - v0, v2 - v1, v0 - v2};
    // The triangle's plane (a zero normal, for a degenerate triangle,
    // projects everything to 0 and separates nothing).
    if (!overlap_on(glm::cross(edges[0], edges[1]), v0, v1, v2, h)) return false;
    // The nine edge-by-axis directions.
    for (const glm::dvec3& e : edges) {
        const glm::dvec3 axes[3] = {{0.0, -e.z, e.y}, {e.z, 0.0, -e.x}, {-e.y, e.x, 0.0}};
        for (const glm::dvec3& axis : axes) {
            if (!overlap_on(axis, v0, v1, v2, h)) return false;
        }
    }
    return true;
}

}  // namespace rc5d::visibility
