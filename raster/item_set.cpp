#include "raster/item_set.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include <glm/common.hpp>

#include "common/check.h"

namespace rc5d::raster {

ItemSet::ItemSet(const scene::Scene& scene, std::span<const std::uint32_t> ids)
    : ids_(ids.begin(), ids.end()) {
    // Callers mostly pass ids sorted already.
    if (!std::is_sorted(ids_.begin(), ids_.end())) std::sort(ids_.begin(), ids_.end());
    ids_.erase(std::unique(ids_.begin(), ids_.end()), ids_.end());
    if (!ids_.empty()) RC5D_CHECK_LT(ids_.back(), scene.triangle_count());
    build(scene);
}

ItemSet::ItemSet(const scene::Scene& scene) : ids_(scene.triangle_count()) {
    for (std::uint32_t id = 0; id < scene.triangle_count(); ++id) ids_[id] = id;
    build(scene);
}

namespace {

// Bits of each axis in a Morton code: a 1024^3 grid, far finer than
// batches of 16 need, and 30 bits, which three radix passes sort.
constexpr int kMortonBits = 10;

// Spreads the low kMortonBits bits of v to every third bit.
std::uint32_t spread_bits(std::uint32_t v) {
    v &= 0x3FF;
    v = (v | v << 16) & 0x030000FFu;
    v = (v | v << 8) & 0x0300F00Fu;
    v = (v | v << 4) & 0x030C30C3u;
    v = (v | v << 2) & 0x09249249u;
    return v;
}

// Twice the centre of the triangle's box: min + max, in float.
glm::vec3 box_sum(const std::array<glm::vec3, 3>& v) {
    return glm::min(glm::min(v[0], v[1]), v[2]) + glm::max(glm::max(v[0], v[1]), v[2]);
}

// The sum over every `batch` consecutive triangles (corners(k) gives
// triangle k's corners) of their box's half surface area: what the batch
// tests cull by. With `centres`, also the bounds of the triangles' box_sum.
template <typename Corners>
double batch_area(std::size_t n, std::size_t batch, Corners&& corners,
                  std::pair<glm::vec3, glm::vec3>* centres = nullptr) {
    double total = 0.0;
    glm::vec3 centre_lo(INFINITY), centre_hi(-INFINITY);
    for (std::size_t first = 0; first < n; first += batch) {
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (std::size_t k = first; k < std::min(n, first + batch); ++k) {
            const std::array<glm::vec3, 3> v = corners(k);
            if (centres != nullptr) {
                const glm::vec3 c = box_sum(v);
                centre_lo = glm::min(centre_lo, c);
                centre_hi = glm::max(centre_hi, c);
            }
            for (const glm::vec3& c : v) {
                lo = glm::min(lo, c);
                hi = glm::max(hi, c);
            }
        }
        const glm::dvec3 e = glm::dvec3(hi) - glm::dvec3(lo);
        total += e.x * e.y + e.y * e.z + e.z * e.x;
    }
    if (centres != nullptr) *centres = {centre_lo, centre_hi};
    return total;
}

// The places of `ids` in Morton order of their boxes' centres on a 1024^3
// grid over `bounds` (theirs), ties in id order (float arithmetic in a fixed
// order; a NaN centre goes to the last cell). A stable radix sort of (code,
// place) keys: a comparison sort of such codes mispredicts most of its
// branches.
std::vector<std::uint32_t> morton_order(const scene::Scene& scene,
                                        std::span<const std::uint32_t> ids,
                                        const std::pair<glm::vec3, glm::vec3>& bounds) {
    const auto& [lo, hi] = bounds;
    constexpr float kLastCell = float((1 << kMortonBits) - 1);
    glm::vec3 scale(0.0f);
    for (int axis = 0; axis < 3; ++axis) {
        const double extent = double(hi[axis]) - double(lo[axis]);
        if (extent > 0.0) scale[axis] = static_cast<float>(double(kLastCell) / extent);
    }
    constexpr std::size_t kDigits = 3, kBuckets = std::size_t{1} << kMortonBits;
    std::vector<std::uint32_t> count(kDigits * kBuckets, 0u);
    const auto digit = [&](std::uint64_t key, std::size_t pass) {
        return std::size_t(key >> (32 + pass * kMortonBits)) & (kBuckets - 1);
    };
    std::vector<std::uint64_t> keys(ids.size()), sorted(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
        const glm::vec3 c = box_sum(scene.vertices(ids[k]));
        std::uint32_t code = 0;
        for (int axis = 0; axis < 3; ++axis) {
            const float t = (c[axis] - lo[axis]) * scale[axis];
            // !(t >= 0) also catches NaN.
            const float cell = !(t >= 0.0f) ? kLastCell : std::min(kLastCell, t);
            code |= spread_bits(static_cast<std::uint32_t>(cell)) << (2 - axis);
        }
        keys[k] = std::uint64_t{code} << 32 | k;
        for (std::size_t pass = 0; pass < kDigits; ++pass)
            ++count[pass * kBuckets + digit(keys[k], pass)];
    }
    for (std::size_t pass = 0; pass < kDigits; ++pass) {
        std::uint32_t* start = count.data() + pass * kBuckets;
        std::uint32_t sum = 0;
        for (std::size_t b = 0; b < kBuckets; ++b) sum += std::exchange(start[b], sum);
        for (const std::uint64_t key : keys) sorted[start[digit(key, pass)]++] = key;
        keys.swap(sorted);
    }
    std::vector<std::uint32_t> order(ids.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(keys[k]);
    return order;
}

}  // namespace

void ItemSet::build(const scene::Scene& scene) {
    // The renderers keep ids in int32 lanes.
    RC5D_CHECK_LT(scene.triangle_count(), std::uint32_t{1} << 31);
    std::erase_if(ids_, [&](std::uint32_t id) { return scene.is_degenerate(id); });
    const std::size_t n = ids_.size();
    const std::size_t padded = (n + kPadding - 1) / kPadding * kPadding;
    for (auto& c : coords_) c.assign(padded, 0.0f);
    // Stores the triangles in `order` (places in ids_, ascending; empty:
    // as they are).
    const auto store = [&](std::span<const std::uint32_t> order) {
        for (std::size_t k = 0; k < n; ++k) {
            const auto v = scene.vertices(ids_[order.empty() ? k : order[k]]);
            for (int corner = 0; corner < 3; ++corner) {
                for (int axis = 0; axis < 3; ++axis) {
                    coords_[std::size_t(corner * 3 + axis)][k] = v[std::size_t(corner)][axis];
                }
            }
        }
    };
    const auto stored_corners = [&](std::size_t k) {
        std::array<glm::vec3, 3> v;
        for (int corner = 0; corner < 3; ++corner) {
            for (int axis = 0; axis < 3; ++axis) {
                v[std::size_t(corner)][axis] = coords_[std::size_t(corner * 3 + axis)][k];
            }
        }
        return v;
    };
    // Storage order: the triangles' Morton order when that makes the batch
    // boxes smaller in all (a mesh whose file order wanders), else id order
    // (a scene already written out part by part, whose large triangles
    // Morton order would scatter). Ties keep id order.
    std::vector<std::uint32_t> order;
    if (n > kBatch) {
        std::pair<glm::vec3, glm::vec3> centres;
        const double id_area = batch_area(
            n, kBatch, [&](std::size_t k) { return scene.vertices(ids_[k]); }, &centres);
        order = morton_order(scene, ids_, centres);
        store(order);
        if (!(batch_area(n, kBatch, stored_corners) < id_area)) order.clear();
    }
    if (order.empty()) store({});
    by_id_.resize(n);
    if (order.empty()) {
        std::iota(by_id_.begin(), by_id_.end(), 0u);
    } else {
        std::vector<std::uint32_t> ascending = std::move(ids_);
        ids_.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            ids_[k] = ascending[order[k]];
            by_id_[order[k]] = static_cast<std::uint32_t>(k);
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
