// The triangles one render draws, laid out for the renderers: their corners
// as structure-of-arrays floats, padded for the widest vector, with a
// bounding box per batch of kBatch consecutive triangles (SoftRenderer drops
// a batch whose box a view cannot see). They are stored in a spatially
// coherent order (Morton order of their boxes' centres, unless the ids' own
// order gives smaller batch boxes), so ids() is not sorted; by_id() gives
// them in ascending id order, which a renderer whose depth test lets the
// earlier of equal depths win (OpenGL's LESS and GREATER) must draw in. Degenerate
// triangles are left out: nothing reports them. Build once per candidate
// set, render it from many views.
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
    // Triangles per bounding box: batch b holds triangles kBatch b onwards.
    static constexpr std::size_t kBatch = kPadding;

    ItemSet() = default;
    // `ids` in any order, duplicates allowed; every id must be a triangle of
    // `scene` (checked).
    ItemSet(const scene::Scene& scene, std::span<const std::uint32_t> ids);
    // Every triangle of the scene.
    explicit ItemSet(const scene::Scene& scene);

    [[nodiscard]] std::size_t size() const { return ids_.size(); }
    [[nodiscard]] bool empty() const { return ids_.empty(); }
    // The ids in storage order (distinct).
    [[nodiscard]] std::span<const std::uint32_t> ids() const { return ids_; }
    // Storage indices in ascending id order: ids()[by_id()[0]] is the least.
    [[nodiscard]] std::span<const std::uint32_t> by_id() const { return by_id_; }
    // Coordinate `axis` (0..2) of corner `corner` (0..2) for every triangle,
    // size() valid entries then zeros up to a multiple of kPadding.
    [[nodiscard]] const float* corner(int corner, int axis) const {
        return coords_[std::size_t(corner * 3 + axis)].data();
    }

    [[nodiscard]] std::size_t batch_count() const { return (ids_.size() + kBatch - 1) / kBatch; }
    // The batches' boxes along `axis`: least and greatest corner coordinate,
    // batch_count() valid entries then zeros up to a multiple of kPadding.
    [[nodiscard]] const float* batch_lo(int axis) const {
        return box_lo_[std::size_t(axis)].data();
    }
    [[nodiscard]] const float* batch_hi(int axis) const {
        return box_hi_[std::size_t(axis)].data();
    }
    // The largest magnitude of any corner coordinate (0 for an empty set,
    // infinity when one is not finite): what bounds the set's clip
    // coordinates and their rounding.
    [[nodiscard]] float max_magnitude() const { return max_magnitude_; }

private:
    void build(const scene::Scene& scene);

    std::vector<std::uint32_t> ids_;
    std::vector<std::uint32_t> by_id_;
    std::array<std::vector<float>, 9> coords_;
    std::array<std::vector<float>, 3> box_lo_, box_hi_;
    float max_magnitude_ = 0.0f;
};

}  // namespace rc5d::raster
