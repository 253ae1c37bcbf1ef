// The paper's 5D ray space (Sharpe et al. 2003, section 3.1, after Arvo and
// Kirk 1987): a ray is a point of R^3 x S^2, and S^2 is the surface of the
// direction cube, six faces of two coordinates each. One home for these
// conventions (DESIGN.md, Conventions), used by raster's sample views, the
// tracer and the visibility and 5D-tree modules.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>

#include <glm/vec3.hpp>

#include "common/aabb.h"
#include "common/axis.h"
#include "common/ray.h"

namespace rc5d {

// Direction faces -----------------------------------------------------------

// A face of the direction cube: f = 2 * axis + (d[axis] < 0), so 0:+X 1:-X
// 2:+Y 3:-Y 4:+Z 5:-Z. Its direction coordinates are u = d[b] / |d[a]|,
// v = d[c] / |d[a]| with a the axis, b = (a + 1) % 3, c = (a + 2) % 3.
struct DirectionFace {
    int face = 0;  // 0..5
    [[nodiscard]] constexpr int axis() const { return face / 2; }
    [[nodiscard]] constexpr bool negative() const { return face % 2 != 0; }
    [[nodiscard]] constexpr double sign() const { return negative() ? -1.0 : 1.0; }
    [[nodiscard]] constexpr int u_axis() const { return (axis() + 1) % 3; }
    [[nodiscard]] constexpr int v_axis() const { return (axis() + 2) % 3; }
    // The direction (not unit) with d[axis] = sign, d[b] = u, d[c] = v.
    [[nodiscard]] glm::dvec3 direction(double u, double v) const;
    friend constexpr bool operator==(DirectionFace, DirectionFace) = default;
};

// A direction as a point of the direction cube.
struct DirectionCoordinates {
    DirectionFace face;
    double u = 0.0, v = 0.0;  // in [-1, 1]
};

// The face and (u, v) of `d`. u and v are computed in double from the float
// components, so they are correctly rounded and never leave [-1, 1]. A
// component of -0 counts as 0: -0 on the dominant axis goes to the positive
// face (it can be dominant only when d is all zeros, which has no direction:
// face +X, u = v = 0). Non-finite components are the caller's to refuse.
[[nodiscard]] DirectionCoordinates direction_coordinates(const glm::vec3& d);

// Dyadic addresses -------------------------------------------------------------

// The five dimensions of a 5D cell, in the order splits name them.
enum class Dim : int { kX = 0, kY = 1, kZ = 2, kU = 3, kV = 4 };
inline constexpr int kDims = 5;

// Where an interval sits within its root's interval after `level` midpoint
// splits: [root_lo + index * w, root_lo + (index + 1) * w], w = root width / 2^level.
// Integer keys for cells and samples (DESIGN.md: dyadic bounds let samples
// be found again).
struct DyadicInterval {
    std::uint32_t level = 0;  // 0 .. kMaxDyadicLevel
    std::uint64_t index = 0;  // 0 .. 2^level - 1
    [[nodiscard]] bool is_last() const { return index + 1 == (std::uint64_t{1} << level); }
    friend constexpr bool operator==(DyadicInterval, DyadicInterval) = default;
};
inline constexpr std::uint32_t kMaxDyadicLevel = 48;

// A side of a box: the faces of the origin box that rays leave through.
struct BoxSide {
    int axis = 0;       // 0..2
    bool high = false;  // the side at hi[axis] (true) or lo[axis]
    friend constexpr bool operator==(BoxSide, BoxSide) = default;
};

// 5D cells ---------------------------------------------------------------------

// A cell of ray space: the rays whose direction lies on `face` with (u, v) in
// [u0, u1] x [v0, v1] and whose origin lies in the box [lo, hi]. Intervals are
// half open, [lo, hi), except where they reach their root's upper bound,
// which is closed, so that every ray of a cell lies in exactly one child of
// any split and in exactly one cell of a root's tree.
struct Cell5D {
    DirectionFace face;
    glm::dvec3 lo{0.0}, hi{0.0};
    double u0 = -1.0, u1 = 1.0, v0 = -1.0, v1 = 1.0;
    std::array<DyadicInterval, kDims> address{};

    // A root: the whole rectangle [-1, 1]^2 of `face` over `box`.
    [[nodiscard]] static Cell5D root(DirectionFace face, const glm::dvec3& lo,
                                     const glm::dvec3& hi);

    [[nodiscard]] double lower(Dim dim) const;
    [[nodiscard]] double upper(Dim dim) const;

    // Whether the ray (its origin and direction, not its interval) is in the
    // cell. The origin must already be inside the root box (see enter_box).
    [[nodiscard]] bool contains(const Ray& ray) const;
    [[nodiscard]] bool contains(const glm::dvec3& origin, const DirectionCoordinates& d) const;

    // The sides of the box that a ray of the cell can leave through
    // (DESIGN.md, Candidate sets): for face +X the +X side always, +Y when
    // u1 > 0, -Y when u0 < 0, +Z when v1 > 0, -Z when v0 < 0, never -X; the
    // other faces by symmetry. 1 to 5 sides, the face's own side first.
    struct ExitSides {
        std::array<BoxSide, 5> sides{};
        int count = 0;
        [[nodiscard]] const BoxSide* begin() const { return sides.data(); }
        [[nodiscard]] const BoxSide* end() const { return sides.data() + count; }
    };
    [[nodiscard]] ExitSides exit_sides() const;

    // The two halves of a midpoint split in `dim`, lower first. The midpoint
    // is exact (a dyadic fraction of the root's bounds) while the level stays
    // below kMaxDyadicLevel, which the caller checks with can_split.
    [[nodiscard]] std::array<Cell5D, 2> split(Dim dim) const;
    [[nodiscard]] bool can_split(Dim dim) const;
};

// Entry into a box ---------------------------------------------------------------

// A ray moved to where it enters a box (DESIGN.md: a ray whose origin lies
// outside the root box is moved to its entry point, its interval shifted).
// `ray.org` lies in the closed box; t on the original ray is t' + t_offset.
struct BoxEntry {
    Ray ray;
    float t_offset = 0.0f;
};

// The ray itself (t_offset 0) when its origin is in the closed box; else
// the ray from its first point in the box within [tmin, tmax], with the
// interval shifted so that it covers the same points. Nothing when the ray
// misses the box in [tmin, tmax]. The entry point is computed in double
// and clamped into the box, so classification never sees an origin a
// rounding error outside it.
[[nodiscard]] std::optional<BoxEntry> enter_box(const Ray& ray, const Aabb& box);

}  // namespace rc5d
