#include "visibility/sample.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

#include "common/check.h"

namespace rc5d::visibility {

namespace {

// Relative margin of the far planes and the near plane's share of the root
// box: 2^-20, far above double rounding and far below any sampled detail.
constexpr double kPlaneMargin = 0x1p-20;

bool is_power_of_two(int n) { return n > 0 && std::has_single_bit(unsigned(n)); }

std::vector<double> tile_bounds(double lo, double hi, int tiles) {
    std::vector<double> bounds(std::size_t(tiles) + 1);
    for (int k = 0; k <= tiles; ++k) bounds[std::size_t(k)] = tile_bound(lo, hi, k, tiles);
    return bounds;
}

// The index of `x` among `bounds`, compared exactly.
std::optional<int> bound_index(std::span<const double> bounds, double x) {
    const auto it = std::find(bounds.begin(), bounds.end(), x);
    if (it == bounds.end()) return std::nullopt;
    return int(it - bounds.begin());
}

void check_tiling(int pixels, int tiles) {
    RC5D_CHECK(pixels >= 1 && pixels <= raster::kMaxViewportSize);
    RC5D_CHECK(is_power_of_two(tiles));
    RC5D_CHECK_EQ(pixels % tiles, 0);
}

// Building a tile's list: its pixels in row-major order, as runs of one id
// along each row, since a tile is mostly long spans of a few triangles or of
// nothing. Each id's pixels are summed in a list in the order ids are first
// met, so its first run starts at its witness; the list, sorted by id, is
// the tile's. Where an id sits in the list is found in a table indexed by id
// (grown to the largest id seen, stamped per list so that nothing is cleared
// between lists): sorting the runs instead cost more than the render. The
// grid's union of its tiles (TileGrid::items) is summed the same way.
class IdTable {
public:
    // Forgets every id.
    void clear() {
        if (++now_ == 0) {  // the stamps wrapped: forget them all
            std::fill(stamp_.begin(), stamp_.end(), 0u);
            now_ = 1;
        }
    }
    // The slot of `id` since the last clear(), or nothing; remembers
    // `next` for it in that case.
    std::optional<std::uint32_t> find_or_add(std::uint32_t id, std::uint32_t next) {
        if (id >= stamp_.size()) {
            const std::size_t size = std::max<std::size_t>(std::size_t(id) + 1, stamp_.size() * 2);
            stamp_.resize(size, 0u);
            slot_.resize(size);
        }
        if (stamp_[id] == now_) return slot_[id];
        stamp_[id] = now_;
        slot_[id] = next;
        return std::nullopt;
    }

private:
    std::vector<std::uint32_t> stamp_;  // == now_: the id has slot_[id]
    std::vector<std::uint32_t> slot_;
    std::uint32_t now_ = 1;  // above every stamp of a new table
};

struct TileItem {
    std::uint32_t id;
    std::uint32_t pixels;
    std::uint32_t first;  // index in the tile of the first pixel that saw it
};

// One thread's scratch for building tile lists (a build makes millions).
class TileItems {
public:
    static TileItems& local() {
        thread_local TileItems items;
        return items;
    }
    void clear() {
        items_.clear();
        table_.clear();
    }
    void add(std::uint32_t id, std::uint32_t pixels, std::uint32_t first) {
        if (const auto slot = table_.find_or_add(id, std::uint32_t(items_.size()))) {
            items_[*slot].pixels += pixels;
            return;
        }
        items_.push_back({id, pixels, first});
    }
    // Appends the tile whose first pixel is (x0, y0) to `entries`, ids ascending.
    void append_to(int x0, int y0, int tile_width, std::vector<SampleEntry>& entries) {
        std::sort(items_.begin(), items_.end(),
                  [](const TileItem& a, const TileItem& b) { return a.id < b.id; });
        for (const TileItem& t : items_) {
            entries.push_back({t.id, t.pixels, x0 + int(t.first % std::uint32_t(tile_width)),
                               y0 + int(t.first / std::uint32_t(tile_width))});
        }
    }

private:
    IdTable table_;
    std::vector<TileItem> items_;
};

// Whether `count` ids from `ids` are all kNoItem (all ones, so their AND is
// kNoItem only then). The loop has no early exit, so that the compiler
// vectorises it.
bool nothing_drawn(const std::uint32_t* ids, std::size_t count) {
    static_assert(kNoItem == 0xFFFFFFFFu);
    std::uint32_t all = kNoItem;
    for (std::size_t k = 0; k < count; ++k) all &= ids[k];
    return all == kNoItem;
}

// Adds the runs of `width` pixels from `row`, the first of which has index
// `first` in its tile.
void add_runs(const std::uint32_t* row, int width, std::uint32_t first, TileItems& items) {
    // A row of one id is one run and a row of nothing none, told by a loop
    // without early exits (which vectorises) before the scan.
    std::uint32_t differ = 0;
    for (int x = 0; x < width; ++x) differ |= row[x] ^ row[0];
    if (differ == 0) {
        if (row[0] != kNoItem) items.add(row[0], std::uint32_t(width), first);
        return;
    }
    for (int x = 0; x < width;) {
        const std::uint32_t id = row[x];
        int end = x + 1;
        while (end < width && row[end] == id) ++end;
        if (id != kNoItem) items.add(id, std::uint32_t(end - x), first + std::uint32_t(x));
        x = end;
    }
}

// Renders the tiles `range` of a tiles_x x tiles_y grid over `view`'s
// picture (all of them when range.columns == 0) into `scratch`, in the
// view's frame, and returns their lists; `u_bounds`, `v_bounds` are the
// whole grid's bounds.
TileGrid render_tiles(raster::Renderer& renderer, const raster::ItemSet& items,
                      const raster::View& view, int tiles_x, int tiles_y, TileRange range,
                      std::vector<double> u_bounds, std::vector<double> v_bounds,
                      raster::ItemBuffer& scratch) {
    check_tiling(view.width, tiles_x);
    check_tiling(view.height, tiles_y);
    if (range.columns == 0) range = {0, 0, tiles_x, tiles_y};
    RC5D_CHECK(range.x0 >= 0 && range.y0 >= 0 && range.columns >= 1 && range.rows >= 1 &&
               range.x0 + range.columns <= tiles_x && range.y0 + range.rows <= tiles_y);
    const int tw = view.width / tiles_x, th = view.height / tiles_y;
    const bool whole = range.columns == tiles_x && range.rows == tiles_y;
    renderer.render(
        items,
        whole ? view
              : view.window(range.x0 * tw, range.y0 * th, range.columns * tw, range.rows * th),
        scratch);
    // The window's bounds: count + 1 of them from `first`.
    const auto keep = [](std::vector<double>& bounds, int first, int count) {
        bounds.erase(bounds.begin() + first + count + 1, bounds.end());
        bounds.erase(bounds.begin(), bounds.begin() + first);
    };
    keep(u_bounds, range.x0, range.columns);
    keep(v_bounds, range.y0, range.rows);
    const TileWindow window{range.x0, range.y0, range.columns, range.rows, tiles_x, tiles_y};
    return TileGrid(scratch, window, std::move(u_bounds), std::move(v_bounds));
}

void count(RestrictionStats* stats, bool kept) {
    if (stats == nullptr) return;
    ++(kept ? stats->kept : stats->refused);
}

}  // namespace

// Tiles ---------------------------------------------------------------------------

double tile_bound(double lo, double hi, int k, int tiles) {
    RC5D_CHECK(is_power_of_two(tiles) && k >= 0 && k <= tiles);
    // Descend the midpoint tree to the interval whose lower end is bound k.
    while (k != 0 && k != tiles) {
        const double mid = lo * 0.5 + hi * 0.5;  // Cell5D::split's midpoint
        const int half = tiles / 2;
        if (k < half) {
            hi = mid;
        } else {
            lo = mid;
            k -= half;
        }
        tiles = half;
    }
    return k == 0 ? lo : hi;
}

TileGrid::TileGrid(const raster::ItemBuffer& buffer, int tiles_x, int tiles_y,
                   std::vector<double> u_bounds, std::vector<double> v_bounds)
    : TileGrid(buffer, TileWindow{0, 0, tiles_x, tiles_y, tiles_x, tiles_y}, std::move(u_bounds),
               std::move(v_bounds)) {}

TileGrid::TileGrid(const raster::ItemBuffer& buffer, const TileWindow& window,
                   std::vector<double> u_bounds, std::vector<double> v_bounds)
    : window_(window), u_bounds_(std::move(u_bounds)), v_bounds_(std::move(v_bounds)) {
    const int tiles_x = window.columns, tiles_y = window.rows;
    check_tiling(buffer.width, tiles_x);
    check_tiling(buffer.height, tiles_y);
    RC5D_CHECK(window.x0 >= 0 && window.y0 >= 0 && window.x0 + tiles_x <= window.tiles_x &&
               window.y0 + tiles_y <= window.tiles_y);
    RC5D_CHECK_EQ(u_bounds_.size(), std::size_t(tiles_x) + 1);
    RC5D_CHECK_EQ(v_bounds_.size(), std::size_t(tiles_y) + 1);
    tile_width_ = buffer.width / tiles_x;
    tile_height_ = buffer.height / tiles_y;
    offsets_.reserve(std::size_t(tiles_x) * std::size_t(tiles_y) + 1);
    offsets_.push_back(0);
    // Per tile: the runs of its rows give its list (TileItems). A
    // band of tiles where nothing was drawn, common in sparse views, is
    // told by one pass over its pixels (contiguous, rows of the picture).
    const std::size_t band = std::size_t(buffer.width) * std::size_t(tile_height_);
    TileItems& items = TileItems::local();
    // Built in a scratch list and copied once at its final size: a build
    // makes millions of grids (trial 2: 82 million), and growing each list
    // entry by entry cost a reallocation at every doubling.
    thread_local std::vector<SampleEntry> entries;
    entries.clear();
    for (int ty = 0; ty < tiles_y; ++ty) {
        const std::uint32_t* band_ids = buffer.ids.data() + std::size_t(ty) * band;
        if (nothing_drawn(band_ids, band)) {
            offsets_.insert(offsets_.end(), std::size_t(tiles_x), offsets_.back());
            continue;
        }
        for (int tx = 0; tx < tiles_x; ++tx) {
            items.clear();
            for (int y = 0; y < tile_height_; ++y) {
                add_runs(band_ids + std::size_t(y) * std::size_t(buffer.width) +
                             std::size_t(tx * tile_width_),
                         tile_width_, std::uint32_t(y * tile_width_), items);
            }
            items.append_to(tx * tile_width_, ty * tile_height_, tile_width_, entries);
            offsets_.push_back(std::uint32_t(entries.size()));
        }
    }
    entries_.assign(entries.begin(), entries.end());
    gather_items();
}

std::span<const SampleEntry> TileGrid::tile(int tx, int ty) const {
    RC5D_CHECK(tx >= 0 && tx < window_.columns && ty >= 0 && ty < window_.rows);
    const std::size_t t = std::size_t(ty) * std::size_t(window_.columns) + std::size_t(tx);
    return std::span(entries_).subspan(offsets_[t], offsets_[t + 1] - offsets_[t]);
}

void TileGrid::gather_items() {
    // Summed by id through a table (the ids of a grid repeat over its
    // tiles), then sorted: fewer than the entries.
    thread_local IdTable table;
    thread_local std::vector<raster::ItemCount> all;
    table.clear();
    all.clear();
    for (const SampleEntry& e : entries_) {
        if (const auto slot = table.find_or_add(e.id, std::uint32_t(all.size()))) {
            all[*slot].pixels += e.pixels;
        } else {
            all.push_back({e.id, e.pixels});
        }
    }
    std::sort(all.begin(), all.end(),
              [](const raster::ItemCount& a, const raster::ItemCount& b) { return a.id < b.id; });
    items_.assign(all.begin(), all.end());
}

std::optional<TileGrid> TileGrid::restricted(double u0, double u1, double v0, double v1) const {
    const auto i0 = bound_index(u_bounds_, u0), i1 = bound_index(u_bounds_, u1);
    const auto j0 = bound_index(v_bounds_, v0), j1 = bound_index(v_bounds_, v1);
    if (!i0 || !i1 || !j0 || !j1 || *i0 >= *i1 || *j0 >= *j1) return std::nullopt;
    TileGrid out;
    out.window_ = window_;
    out.window_.x0 += *i0;
    out.window_.y0 += *j0;
    out.window_.columns = *i1 - *i0;
    out.window_.rows = *j1 - *j0;
    out.tile_width_ = tile_width_;
    out.tile_height_ = tile_height_;
    out.u_bounds_.assign(u_bounds_.begin() + *i0, u_bounds_.begin() + *i1 + 1);
    out.v_bounds_.assign(v_bounds_.begin() + *j0, v_bounds_.begin() + *j1 + 1);
    // Witnesses move with the window's corner.
    const int di = *i0 * tile_width_, dj = *j0 * tile_height_;
    out.offsets_.reserve(std::size_t(out.window_.columns) * std::size_t(out.window_.rows) + 1);
    std::size_t kept = 0;
    for (int ty = *j0; ty < *j1; ++ty) {
        for (int tx = *i0; tx < *i1; ++tx) kept += tile(tx, ty).size();
    }
    out.entries_.reserve(kept);
    out.offsets_.push_back(0);
    for (int ty = *j0; ty < *j1; ++ty) {
        for (int tx = *i0; tx < *i1; ++tx) {
            for (SampleEntry e : tile(tx, ty)) {
                e.i -= di;
                e.j -= dj;
                out.entries_.push_back(e);
            }
            out.offsets_.push_back(std::uint32_t(out.entries_.size()));
        }
    }
    out.gather_items();
    return out;
}

std::size_t TileGrid::bytes() const {
    return offsets_.capacity() * sizeof(std::uint32_t) + entries_.capacity() * sizeof(SampleEntry) +
           items_.capacity() * sizeof(raster::ItemCount) +
           (u_bounds_.capacity() + v_bounds_.capacity()) * sizeof(double);
}

// Planes ----------------------------------------------------------------------------

double point_sample_near(const glm::dvec3& root_lo, const glm::dvec3& root_hi) {
    const glm::dvec3 e = root_hi - root_lo;
    const double largest = std::max({e.x, e.y, e.z});
    RC5D_CHECK(largest > 0.0 && std::isfinite(largest));
    return kPlaneMargin * largest;
}

double point_sample_far(const glm::dvec3& root_lo, const glm::dvec3& root_hi, DirectionFace face) {
    const int a = face.axis();
    const double extent = root_hi[a] - root_lo[a];
    return (extent + point_sample_near(root_lo, root_hi)) * (1.0 + kPlaneMargin);
}

double area_sample_far(const glm::dvec3& root_lo, const glm::dvec3& root_hi, const glm::dvec3& d) {
    double far = INFINITY;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) continue;
        far = std::min(far, (root_hi[k] - root_lo[k]) / std::abs(d[k]));
    }
    RC5D_CHECK(std::isfinite(far));
    // (The near plane's share keeps far > 0 for a root box flat along d.)
    return (far + point_sample_near(root_lo, root_hi)) * (1.0 + kPlaneMargin);
}

// Point-samples -----------------------------------------------------------------------

PointSample PointSample::render(raster::Renderer& renderer, const raster::ItemSet& items,
                                const PointSampleSpec& spec, raster::ItemBuffer& scratch) {
    PointSample s;
    s.view_.origin = spec.origin;
    s.view_.face = spec.face;
    s.view_.u0 = spec.u0;
    s.view_.u1 = spec.u1;
    s.view_.v0 = spec.v0;
    s.view_.v1 = spec.v1;
    // 3.3.1: the centre of projection on the surface, the front clipping
    // plane very near to it.
    s.view_.near = point_sample_near(spec.root_lo, spec.root_hi);
    s.view_.far = point_sample_far(spec.root_lo, spec.root_hi, spec.face);
    s.render_width_ = spec.width;
    s.render_height_ = spec.height;
    // Columns run along u, rows along v (row 0 at v0): PointSampleView.
    s.grid_ = render_tiles(renderer, items, s.view_.view(spec.width, spec.height), spec.tiles_u,
                           spec.tiles_v, spec.window, tile_bounds(spec.u0, spec.u1, spec.tiles_u),
                           tile_bounds(spec.v0, spec.v1, spec.tiles_v), scratch);
    return s;
}

Ray PointSample::pixel_ray(int i, int j) const {
    const TileWindow& w = grid_.window();
    return view_.pixel_ray(i + w.x0 * grid_.tile_width(), j + w.y0 * grid_.tile_height(),
                           render_width_, render_height_);
}

std::optional<PointSample> PointSample::restricted(double u0, double u1, double v0, double v1,
                                                   RestrictionStats* stats) const {
    std::optional<TileGrid> grid = grid_.restricted(u0, u1, v0, v1);
    count(stats, grid.has_value());
    if (!grid) return std::nullopt;
    PointSample s;
    s.view_ = view_;
    s.render_width_ = render_width_;
    s.render_height_ = render_height_;
    s.grid_ = std::move(*grid);
    return s;
}

// Area-samples ------------------------------------------------------------------------

AreaSample AreaSample::render(raster::Renderer& renderer, const raster::ItemSet& items,
                              const AreaSampleSpec& spec, raster::ItemBuffer& scratch) {
    const int n = spec.side.axis, p = (n + 1) % 3, q = (n + 2) % 3;
    const glm::dvec3 d = spec.face.direction(spec.u, spec.v);
    // DESIGN.md: directions parallel to a side are never sampled on it.
    RC5D_CHECK(d[n] != 0.0);
    RC5D_CHECK((d[n] > 0.0) == spec.side.high);
    AreaSample s;
    s.view_.box_lo = spec.box_lo;
    s.view_.box_hi = spec.box_hi;
    s.view_.normal_axis = n;
    s.view_.high_side = spec.side.high;
    s.view_.face = spec.face;
    s.view_.u = spec.u;
    s.view_.v = spec.v;
    // 3.3.2: the side itself is the front clipping plane.
    s.view_.far = area_sample_far(spec.root_lo, spec.root_hi, d);
    s.render_width_ = spec.width;
    s.render_height_ = spec.height;
    s.grid_ = render_tiles(renderer, items, s.view_.view(spec.width, spec.height), spec.tiles_x,
                           spec.tiles_y, spec.window,
                           tile_bounds(spec.box_lo[p], spec.box_hi[p], spec.tiles_x),
                           tile_bounds(spec.box_lo[q], spec.box_hi[q], spec.tiles_y), scratch);
    return s;
}

Ray AreaSample::pixel_ray(int i, int j) const {
    const TileWindow& w = grid_.window();
    return view_.pixel_ray(i + w.x0 * grid_.tile_width(), j + w.y0 * grid_.tile_height(),
                           render_width_, render_height_);
}

double AreaSample::weight_per_pixel() const {
    const glm::dvec3 d = view_.face.direction(view_.u, view_.v);
    return std::abs(d[view_.normal_axis]) / std::abs(d[view_.face.axis()]);
}

std::optional<AreaSample> AreaSample::restricted(const glm::dvec3& box_lo, const glm::dvec3& box_hi,
                                                 RestrictionStats* stats) const {
    const int n = view_.normal_axis, p = (n + 1) % 3, q = (n + 2) % 3;
    const double plane = view_.high_side ? view_.box_hi[n] : view_.box_lo[n];
    const double child_plane = view_.high_side ? box_hi[n] : box_lo[n];
    std::optional<TileGrid> grid;
    if (child_plane == plane) grid = grid_.restricted(box_lo[p], box_hi[p], box_lo[q], box_hi[q]);
    count(stats, grid.has_value());
    if (!grid) return std::nullopt;
    AreaSample s;
    s.view_ = view_;
    s.render_width_ = render_width_;
    s.render_height_ = render_height_;
    s.grid_ = std::move(*grid);
    return s;
}

}  // namespace rc5d::visibility
