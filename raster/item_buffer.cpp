#include "raster/item_buffer.h"

#include <algorithm>

#include "common/check.h"

namespace rc5d::raster {

namespace {

// Appends the (id, count) runs of `ids` (sorted in place) to `out`.
void count_sorted(std::vector<std::uint32_t>& ids, std::vector<ItemCount>& out) {
    std::sort(ids.begin(), ids.end());
    for (std::size_t k = 0; k < ids.size();) {
        std::size_t end = k + 1;
        while (end < ids.size() && ids[end] == ids[k]) ++end;
        out.push_back({ids[k], static_cast<std::uint32_t>(end - k)});
        k = end;
    }
}

}  // namespace

void ItemBuffer::reset(int w, int h) {
    width = w;
    height = h;
    const std::size_t pixels = std::size_t(w) * std::size_t(h);
    ids.assign(pixels, kNoItem);
    depth.assign(with_depth ? pixels : 0, 1.0f);
}

std::vector<ItemCount> ItemBuffer::visible() const {
    std::vector<std::uint32_t> seen;
    seen.reserve(ids.size());
    for (std::uint32_t id : ids) {
        if (id != kNoItem) seen.push_back(id);
    }
    std::vector<ItemCount> out;
    count_sorted(seen, out);
    return out;
}

TileLists ItemBuffer::tile_lists(int tiles) const {
    RC5D_CHECK(tiles >= 1 && tiles <= std::min(width, height));
    TileLists lists;
    lists.tiles = tiles;
    lists.offsets.reserve(std::size_t(tiles) * std::size_t(tiles) + 1);
    lists.offsets.push_back(0);
    std::vector<std::uint32_t> seen;
    for (int ty = 0; ty < tiles; ++ty) {
        const int y0 = ty * height / tiles, y1 = (ty + 1) * height / tiles;
        for (int tx = 0; tx < tiles; ++tx) {
            const int x0 = tx * width / tiles, x1 = (tx + 1) * width / tiles;
            seen.clear();
            for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < x1; ++x) {
                    const std::uint32_t id = id_at(x, y);
                    if (id != kNoItem) seen.push_back(id);
                }
            }
            count_sorted(seen, lists.items);
            lists.offsets.push_back(static_cast<std::uint32_t>(lists.items.size()));
        }
    }
    return lists;
}

}  // namespace rc5d::raster
