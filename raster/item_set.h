// The triangles one render draws, laid out for the renderers: ids in
// ascending order (so that "on equal depth the smaller id wins" is also "the
// earlier one wins"), and their corners as structure-of-arrays floats, padded
// for the widest vector. Degenerate triangles are left out: nothing reports
// them. Build once per candidate set, render it from many views.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "scene/scene.h"

namespace rc5d::raster {

class ItemSet {
public:
    // Lanes the corner arrays are padded to (AVX-512 floats).
    static constexpr std::size_t kPadding = 16;

    ItemSet() = default;
    // `ids` in any order, duplicates allowed; every id must be a triangle of
    // `scene` (checked).
    ItemSet(const scene::Scene& scene, std::span<const std::uint32_t> ids);
    // Every triangle of the scene.
    explicit ItemSet(const scene::Scene& scene);

    [[nodiscard]] std::size_t size() const { return ids_.size(); }
    [[nodiscard]] bool empty() const { return ids_.empty(); }
    [[nodiscard]] std::span<const std::uint32_t> ids() const { return ids_; }
    // Coordinate `axis` (0..2) of corner `corner` (0..2) for every triangle,
    // size() valid entries then zeros up to a multiple of kPadding.
    [[nodiscard]] const float* corner(int corner, int axis) const {
        return coords_[std::size_t(corner * 3 + axis)].data();
    }

private:
    void build(const scene::Scene& scene);

    std::vector<std::uint32_t> ids_;
    std::array<std::vector<float>, 9> coords_;
};

}  // namespace rc5d::raster
