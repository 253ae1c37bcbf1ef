// The one tie rule for picking an axis (DESIGN.md, Conventions).
#pragma once

namespace rc5d {

// The axis of the largest of three magnitudes; ties go to the lowest axis.
// Every place that picks a dominant or largest axis uses this, so that a
// ray's direction face, the watertight test's shear axis and the BVH's split
// axis never disagree on a tie.
template <typename T>
[[nodiscard]] constexpr int largest_axis(T x, T y, T z) {
    return (x >= y && x >= z) ? 0 : (y >= z ? 1 : 2);
}

}  // namespace rc5d
