// The result of a render: per pixel the nearest triangle's id (kNoItem where
// nothing was drawn) and its window depth, rows top to bottom; and the two
// summaries visibility sampling keeps: the visible ids with their pixel
// counts, and the same per tile of a T x T grid.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "scene/scene.h"

namespace rc5d::raster {

struct ItemCount {
    std::uint32_t id;
    std::uint32_t pixels;
    bool operator==(const ItemCount&) const = default;
};

// Per-tile item lists of a T x T grid, tiles in row-major order. Tile (tx,
// ty) covers columns [tx W / T, (tx + 1) W / T) and the rows likewise.
struct TileLists {
    int tiles = 0;                       // T
    std::vector<std::uint32_t> offsets;  // T*T + 1 entries into items
    std::vector<ItemCount> items;        // each tile's list sorted by id

    [[nodiscard]] std::span<const ItemCount> tile(int tx, int ty) const {
        const std::size_t t = std::size_t(ty) * std::size_t(tiles) + std::size_t(tx);
        return std::span(items).subspan(offsets[t], offsets[t + 1] - offsets[t]);
    }
};

struct ItemBuffer {
    int width = 0;
    int height = 0;
    std::vector<std::uint32_t> ids;  // kNoItem where empty
    // Set before rendering to receive depth too (sampling needs only ids).
    bool with_depth = false;
    // Window depth in [0, 1]; 1 where empty. SoftRenderer decides with a
    // finer (reversed) depth and rounds it to this for output.
    std::vector<float> depth;

    // Resizes to width x height (keeping the allocation) and clears.
    void reset(int w, int h);
    [[nodiscard]] std::uint32_t id_at(int i, int j) const {
        return ids[std::size_t(j) * std::size_t(width) + std::size_t(i)];
    }
    [[nodiscard]] float depth_at(int i, int j) const {
        return depth[std::size_t(j) * std::size_t(width) + std::size_t(i)];
    }

    // The ids seen, ascending, with the number of pixels each covers.
    [[nodiscard]] std::vector<ItemCount> visible() const;
    // The same for each tile of a T x T grid, 1 <= T <= min(width, height).
    [[nodiscard]] TileLists tile_lists(int tiles) const;
};

}  // namespace rc5d::raster
