#include "raster/item_set.h"

#include <algorithm>
#include <cmath>

#include "scene/check.h"

namespace rc5d::raster {

ItemSet::ItemSet(const scene::Scene& scene, std::span<const std::uint32_t> ids)
    : ids_(ids.begin(), ids.end()) {
    std::sort(ids_.begin(), ids_.end());
    ids_.erase(std::unique(ids_.begin(), ids_.end()), ids_.end());
    if (!ids_.empty()) RC5D_CHECK_LT(ids_.back(), scene.triangle_count());
    build(scene);
}

ItemSet::ItemSet(const scene::Scene& scene) : ids_(scene.triangle_count()) {
    for (std::uint32_t id = 0; id < scene.triangle_count(); ++id) ids_[id] = id;
    build(scene);
}

void ItemSet::build(const scene::Scene& scene) {
    // The renderers keep ids in int32 lanes.
    RC5D_CHECK_LT(scene.triangle_count(), std::uint32_t{1} << 31);
    std::erase_if(ids_, [&](std::uint32_t id) { return scene.is_degenerate(id); });
    const std::size_t padded = (ids_.size() + kPadding - 1) / kPadding * kPadding;
    for (auto& c : coords_) c.assign(padded, 0.0f);
    for (std::size_t k = 0; k < ids_.size(); ++k) {
        const auto v = scene.vertices(ids_[k]);
        for (int corner = 0; corner < 3; ++corner) {
            for (int axis = 0; axis < 3; ++axis) {
                coords_[std::size_t(corner * 3 + axis)][k] = v[std::size_t(corner)][axis];
            }
        }
    }
    bool finite = true;
    const std::size_t batches = batch_count();
    const std::size_t padded_batches = (batches + kPadding - 1) / kPadding * kPadding;
    for (int axis = 0; axis < 3; ++axis) {
        std::vector<float>& lo = box_lo_[std::size_t(axis)];
        std::vector<float>& hi = box_hi_[std::size_t(axis)];
        lo.assign(padded_batches, 0.0f);
        hi.assign(padded_batches, 0.0f);
        for (std::size_t b = 0; b < batches; ++b) {
            float low = INFINITY, high = -INFINITY;
            for (std::size_t k = b * kBatch; k < std::min(ids_.size(), b * kBatch + kBatch); ++k) {
                for (int corner = 0; corner < 3; ++corner) {
                    const float c = coords_[std::size_t(corner * 3 + axis)][k];
                    finite = finite && std::isfinite(c);
                    low = std::min(low, c);
                    high = std::max(high, c);
                }
            }
            lo[b] = low;
            hi[b] = high;
            max_magnitude_ = std::max({max_magnitude_, std::abs(low), std::abs(high)});
        }
    }
    if (!finite) max_magnitude_ = INFINITY;
}

}  // namespace rc5d::raster
