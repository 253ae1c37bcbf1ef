#include "raster/item_set.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/common.hpp>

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

namespace {

// Spreads the low 21 bits of v to every third bit.
std::uint64_t spread_bits(std::uint64_t v) {
    v &= 0x1FFFFF;
    v = (v | v << 32) & 0x001F00000000FFFFull;
    v = (v | v << 16) & 0x001F0000FF0000FFull;
    v = (v | v << 8) & 0x100F00F00F00F00Full;
    v = (v | v << 4) & 0x10C30C30C30C30C3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
}

// Morton codes of the triangles' centroids on a 2^21 grid over their
// bounds, in double (the same on every machine). NaN centroids sort last.
std::vector<std::uint64_t> morton_codes(const scene::Scene& scene,
                                        std::span<const std::uint32_t> ids) {
    std::vector<glm::dvec3> centroids(ids.size());
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (std::size_t k = 0; k < ids.size(); ++k) {
        const auto v = scene.vertices(ids[k]);
        centroids[k] = (glm::dvec3(v[0]) + glm::dvec3(v[1]) + glm::dvec3(v[2])) / 3.0;
        lo = glm::min(lo, centroids[k]);
        hi = glm::max(hi, centroids[k]);
    }
    constexpr double kCells = double(1 << 21);
    std::vector<std::uint64_t> codes(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
        std::uint64_t code = 0;
        for (int axis = 0; axis < 3; ++axis) {
            const double extent = hi[axis] - lo[axis];
            const double t = extent > 0.0 ? (centroids[k][axis] - lo[axis]) / extent : 0.0;
            // !(t >= 0) also catches NaN.
            const double cell = !(t >= 0.0) ? kCells - 1.0 : std::min(kCells - 1.0, t * kCells);
            code |= spread_bits(static_cast<std::uint64_t>(cell)) << (2 - axis);
        }
        codes[k] = code;
    }
    return codes;
}

// Sum over the batches of kBatch consecutive triangles (in `order`) of their
// box's half surface area: what the batch tests cull by.
double batch_area(const scene::Scene& scene, std::span<const std::uint32_t> ids,
                  std::span<const std::uint32_t> order, std::size_t batch) {
    double total = 0.0;
    for (std::size_t first = 0; first < order.size(); first += batch) {
        glm::dvec3 lo(INFINITY), hi(-INFINITY);
        for (std::size_t k = first; k < std::min(order.size(), first + batch); ++k) {
            for (const auto& corner : scene.vertices(ids[order[k]])) {
                lo = glm::min(lo, glm::dvec3(corner));
                hi = glm::max(hi, glm::dvec3(corner));
            }
        }
        const glm::dvec3 e = hi - lo;
        total += e.x * e.y + e.y * e.z + e.z * e.x;
    }
    return total;
}

}  // namespace

void ItemSet::build(const scene::Scene& scene) {
    // The renderers keep ids in int32 lanes.
    RC5D_CHECK_LT(scene.triangle_count(), std::uint32_t{1} << 31);
    std::erase_if(ids_, [&](std::uint32_t id) { return scene.is_degenerate(id); });
    // Storage order: the triangles' Morton order when that makes the batch
    // boxes smaller in all (a mesh whose file order wanders), else id order
    // (a scene already written out part by part, whose large triangles
    // Morton order would scatter). Ties keep id order.
    std::vector<std::uint32_t> order(ids_.size());
    std::iota(order.begin(), order.end(), 0u);
    if (ids_.size() > kBatch) {
        const std::vector<std::uint64_t> codes = morton_codes(scene, ids_);
        std::vector<std::uint32_t> morton = order;
        std::sort(morton.begin(), morton.end(), [&](std::uint32_t a, std::uint32_t b) {
            return codes[a] < codes[b] || (codes[a] == codes[b] && a < b);
        });
        if (batch_area(scene, ids_, morton, kBatch) < batch_area(scene, ids_, order, kBatch)) {
            order = std::move(morton);
        }
    }
    std::vector<std::uint32_t> ascending = std::move(ids_);
    ids_.resize(ascending.size());
    by_id_.resize(ascending.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        ids_[k] = ascending[order[k]];
        by_id_[order[k]] = static_cast<std::uint32_t>(k);
    }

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
