// Point-samples and area-samples of a cell's exit sides (paper 3.3.1 and
// 3.3.2; DESIGN.md, Samples): one item-buffer render each, kept as a grid of
// item lists over tiles (angular tiles for point-samples, spatial tiles of
// the side for area-samples), so that a child cell can keep the tiles that
// fall inside it (paper 3.2.3) instead of rendering again.
//
// Tile bounds. Tile k of `tiles` tiles over [lo, hi] starts at
// tile_bound(lo, hi, k, tiles): `tiles` is a power of two and the bound is
// found by repeated midpoints lo * 0.5 + hi * 0.5, the midpoint of
// Cell5D::split. So the halves, quarters, ... of a range that midpoint
// splits give have bounds that are tile bounds bit for bit, and the tile
// bounds of a fresh sample over such a half are the parent's tile bounds
// over that half. A restriction is accepted only when the new range's bounds
// are exactly (==) tile bounds of the sample; anything else is refused and
// the caller renders again.
//
// Restriction and fresh renders. A restricted sample holds the lists of its
// render's window. A fresh render of the window alone (the spec's `window`:
// the same frame, raster::View::window) gives the same sample bit for bit
// on SoftRenderer, which snaps and places depth planes in the frame's pixel
// grid. A fresh render of the same range at the same pixel pitch in a frame
// of its own sees the same pixel rays, but through another matrix whose
// float transform rounds differently, so a pixel on an edge or a tie
// (coplanar overlapping triangles) can differ; elsewhere the two agree
// (sample_test.cpp checks the first and counts the second). Whether a child
// restricts a sample or renders anew must therefore follow from the tree
// alone, never from what a cache happens to hold, to keep the build a pure
// function of its inputs (DESIGN.md, Determinism).
//
// Witnesses. Each (id, pixels) entry of a tile carries the first pixel, in
// row-major order within the tile, that saw the id, in the pixel coordinates
// of the sample's window (so that a restricted sample and a fresh render of
// the same range carry the same witnesses); pixel_ray() gives the exact ray
// of such a pixel, through the view that was rendered.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "common/ray.h"
#include "common/ray_space.h"
#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/renderer.h"
#include "raster/view.h"

namespace rc5d::visibility {

// Tiles ---------------------------------------------------------------------------

// Bound k (0 <= k <= tiles) of `tiles` equal tiles over [lo, hi], tiles a
// power of two, by repeated midpoints (the rule above). k = 0 gives lo and
// k = tiles gives hi exactly.
[[nodiscard]] double tile_bound(double lo, double hi, int k, int tiles);

// One entry of a tile's list: an item, the pixels of the tile that saw it,
// and its witness pixel (window coordinates, column i, row j).
struct SampleEntry {
    std::uint32_t id = kNoItem;
    std::uint32_t pixels = 0;
    std::int32_t i = 0, j = 0;
    friend bool operator==(const SampleEntry&, const SampleEntry&) = default;
};

// Which tiles of the render a sample still holds: columns [x0, x0 + columns)
// and rows [y0, y0 + rows) of the render's tiles_x x tiles_y grid.
struct TileWindow {
    int x0 = 0, y0 = 0;
    int columns = 0, rows = 0;
    int tiles_x = 0, tiles_y = 0;  // the render's grid
    friend bool operator==(const TileWindow&, const TileWindow&) = default;
};

// Which tiles of a sample's grid to render: columns [x0, x0 + columns) and
// rows [y0, y0 + rows); columns == 0 for the whole grid.
struct TileRange {
    int x0 = 0, y0 = 0;
    int columns = 0, rows = 0;
};

// A window of a render's tile lists. Tiles are tile_width x tile_height
// pixels, in row-major order; a tile's list is sorted by id.
class TileGrid {
public:
    TileGrid() = default;
    // The lists of `buffer`'s tiles_x x tiles_y tiles (each dimension a
    // power of two dividing the buffer's), with `u_bounds` (tiles_x + 1
    // values) and `v_bounds` (tiles_y + 1) the tiles' bounds in whatever the
    // columns and rows measure (direction or side coordinates).
    TileGrid(const raster::ItemBuffer& buffer, int tiles_x, int tiles_y,
             std::vector<double> u_bounds, std::vector<double> v_bounds);
    // The same for `buffer` holding only the tiles `window` of a grid
    // (window.columns x window.rows of them, bounds to match): what
    // restricting the whole grid's lists to that window gives.
    TileGrid(const raster::ItemBuffer& buffer, const TileWindow& window,
             std::vector<double> u_bounds, std::vector<double> v_bounds);

    [[nodiscard]] const TileWindow& window() const { return window_; }
    [[nodiscard]] int tile_width() const { return tile_width_; }
    [[nodiscard]] int tile_height() const { return tile_height_; }
    // The window's size in pixels.
    [[nodiscard]] int width() const { return window_.columns * tile_width_; }
    [[nodiscard]] int height() const { return window_.rows * tile_height_; }
    // The window's tile (tx, ty), 0 <= tx < columns, 0 <= ty < rows.
    [[nodiscard]] std::span<const SampleEntry> tile(int tx, int ty) const;
    // Bounds of the window's tiles: columns + 1 and rows + 1 values.
    [[nodiscard]] std::span<const double> u_bounds() const { return u_bounds_; }
    [[nodiscard]] std::span<const double> v_bounds() const { return v_bounds_; }
    // The union of the window's tiles: ids ascending, pixel counts summed
    // (kept: every cell that takes the sample as a quad-tree corner and the
    // cache's entry read it).
    [[nodiscard]] const std::vector<raster::ItemCount>& items() const { return items_; }
    // The window [u0, u1] x [v0, v1] when those are exactly (==) bounds of
    // this window's tiles with u0 < u1 and v0 < v1; nothing otherwise.
    [[nodiscard]] std::optional<TileGrid> restricted(double u0, double u1, double v0,
                                                     double v1) const;
    // Memory held, for a cache's accounting.
    [[nodiscard]] std::size_t bytes() const;

    friend bool operator==(const TileGrid&, const TileGrid&) = default;

private:
    TileWindow window_;
    int tile_width_ = 0, tile_height_ = 0;
    std::vector<std::uint32_t> offsets_;  // columns * rows + 1 entries into entries_
    std::vector<SampleEntry> entries_;
    std::vector<double> u_bounds_, v_bounds_;
    std::vector<raster::ItemCount> items_;  // of entries_

    void gather_items();
};

// What restriction did, for the build's statistics: a refused restriction
// means a render.
struct RestrictionStats {
    std::size_t kept = 0;     // restricted to a child's range
    std::size_t refused = 0;  // the child's range did not line up with tiles
};

// Planes ----------------------------------------------------------------------------

// The near plane of every point-sample in a scene whose root box is
// [root_lo, root_hi]: 2^-20 of the box's largest extent in front of the
// origin, along the face's axis. It depends on the root box only, never on
// a cell, so that a sample a child inherits was clipped where a fresh render
// at the same point, range and pixel pitch would clip.
//
// Why it is safe. Clipping at `near` removes what lies between the origin's
// plane and the near plane inside the frustum: a pyramid of height near whose
// points all lie within sqrt(3) near of the origin (|u|, |v| <= 1). A
// triangle drops out of this sample only when every pixel ray that reaches
// it first reaches it inside that pyramid, so the triangle passes within
// sqrt(3) 2^-20 of the scene's size of the origin, a point of the box's
// surface. Either it reaches into the origin box, and then the box-overlap
// test makes it a candidate anyway, or it lies just outside the side, where
// the area-samples of that side (whose front plane is the side itself: no
// gap) and point-samples from other origins still see it. What a clipped
// piece would have hidden is seen through instead: that adds candidates,
// never loses one. At 2^-20 the reversed float depth still resolves the
// whole root box, as its precision is relative to the distance, not tied
// to far / near.
[[nodiscard]] double point_sample_near(const glm::dvec3& root_lo, const glm::dvec3& root_hi);
// The far plane of every point-sample (t along the face's axis, |d[axis]| =
// 1): the root box's extent along the axis plus near, grown by 2^-20, so
// that from any origin in the root box the far side lies in front of it.
[[nodiscard]] double point_sample_far(const glm::dvec3& root_lo, const glm::dvec3& root_hi,
                                      DirectionFace face);
// The far plane of an area-sample in direction d (t along d): the least
// over the axes k with d[k] != 0 of the root box's extent along k divided by
// |d[k]|, grown by 2^-20. Every ray starting in the root box leaves it by
// then, and it depends on the direction and the root box only, not on the
// side, for the same reason as point_sample_near.
[[nodiscard]] double area_sample_far(const glm::dvec3& root_lo, const glm::dvec3& root_hi,
                                     const glm::dvec3& d);

// Point-samples -----------------------------------------------------------------------

struct PointSampleSpec {
    glm::dvec3 origin{0.0};  // on an exit side of the cell's box
    DirectionFace face{0};
    double u0 = -1.0, u1 = 1.0, v0 = -1.0, v1 = 1.0;  // the image rectangle
    glm::dvec3 root_lo{0.0}, root_hi{1.0};            // the scene's root box
    // Pixels and tiles: usually W x W and T x T; other shapes render a
    // restricted sample's range at its pixel pitch. Tiles are powers of two
    // dividing the pixels.
    int width = 32, height = 32;
    int tiles_u = 4, tiles_v = 4;
    // Only these tiles of that grid are rendered, in its frame: the sample
    // restricted() to them, bit for bit on SoftRenderer (see the top).
    TileRange window;
};

// Paper 3.3.1: what is visible from one point over a cell's direction
// rectangle, in tiles over (u, v).
class PointSample {
public:
    // Renders `items` as the spec asks through `renderer`; `scratch` is left
    // holding the picture (reused across renders to keep its allocation).
    [[nodiscard]] static PointSample render(raster::Renderer& renderer,
                                            const raster::ItemSet& items,
                                            const PointSampleSpec& spec,
                                            raster::ItemBuffer& scratch);

    // The view that was rendered (its range is the render's, not the window's).
    [[nodiscard]] const raster::PointSampleView& view() const { return view_; }
    [[nodiscard]] const TileGrid& grid() const { return grid_; }
    // The window's direction rectangle.
    [[nodiscard]] double u0() const { return grid_.u_bounds().front(); }
    [[nodiscard]] double u1() const { return grid_.u_bounds().back(); }
    [[nodiscard]] double v0() const { return grid_.v_bounds().front(); }
    [[nodiscard]] double v1() const { return grid_.v_bounds().back(); }
    [[nodiscard]] const std::vector<raster::ItemCount>& items() const { return grid_.items(); }
    // The exact ray of window pixel (i, j), e.g. a witness.
    [[nodiscard]] Ray pixel_ray(int i, int j) const;
    // Paper footnote 2: each pixel counts once.
    [[nodiscard]] double weight_per_pixel() const { return 1.0; }
    [[nodiscard]] std::size_t bytes() const { return sizeof(*this) + grid_.bytes(); }

    // The sample over a child's direction rectangle (after a u or v split),
    // same pixel pitch and tiles; nothing when the rectangle's bounds are not
    // tile bounds (the caller renders then).
    [[nodiscard]] std::optional<PointSample> restricted(double u0, double u1, double v0, double v1,
                                                        RestrictionStats* stats = nullptr) const;

private:
    raster::PointSampleView view_;
    int render_width_ = 0, render_height_ = 0;
    TileGrid grid_;
};

// Area-samples ------------------------------------------------------------------------

struct AreaSampleSpec {
    glm::dvec3 box_lo{0.0}, box_hi{1.0};  // the cell's origin box
    BoxSide side;                         // the front clipping plane: a side of the box
    DirectionFace face{0};
    double u = 0.0, v = 0.0;                // the direction, which must leave through
                                            // the side (never parallel to it)
    glm::dvec3 root_lo{0.0}, root_hi{1.0};  // the scene's root box
    // Pixels and tiles over the side's axes (side.axis + 1) % 3 (columns)
    // and (side.axis + 2) % 3 (rows), as for PointSampleSpec.
    int width = 32, height = 32;
    int tiles_x = 4, tiles_y = 4;
    TileRange window;  // as PointSampleSpec's
};

// Paper 3.3.2: what parallel rays in one direction see from a side of the
// box, in tiles over the side.
class AreaSample {
public:
    // As PointSample::render. Checks (RC5D_CHECK) that the direction leaves
    // the box through the side: d[side.axis] != 0 with the side's sign.
    [[nodiscard]] static AreaSample render(raster::Renderer& renderer, const raster::ItemSet& items,
                                           const AreaSampleSpec& spec, raster::ItemBuffer& scratch);

    [[nodiscard]] const raster::AreaSampleView& view() const { return view_; }
    [[nodiscard]] BoxSide side() const { return {view_.normal_axis, view_.high_side}; }
    [[nodiscard]] const TileGrid& grid() const { return grid_; }
    [[nodiscard]] const std::vector<raster::ItemCount>& items() const { return grid_.items(); }
    [[nodiscard]] Ray pixel_ray(int i, int j) const;

    // Paper 3.3.2: the shear factor. A pixel's footprint on the side has
    // area A; the parallel rays through it form a beam whose cross-section
    // perpendicular to d is A |d[n]| / |d| (n = side.axis), so a surface
    // facing the rays covers |d| / |d[n]| times more pixels, per unit of its
    // own area, on a side than its cross-section warrants: the shear
    // stretches it. Weighting each pixel by its cross-section, relative to a
    // pixel of the same footprint on a side across the face's axis a
    // (cross-section A |d[a]| / |d|), gives
    //     weight = |d[n]| / |d[a]| = |d[n]|    (|d[a]| = 1 for face.direction)
    // which is 1 on sides across the face's axis (n = a: no extra shear,
    // the same weight as a point-sample's pixel) and |u| or |v| (< 1: the
    // stretched polygons count less) on the sides parallel to it. It is the
    // same for every pixel of a sample, so it cancels in ratios within one
    // sample and matters where counts of several samples are combined.
    [[nodiscard]] double weight_per_pixel() const;
    [[nodiscard]] std::size_t bytes() const { return sizeof(*this) + grid_.bytes(); }

    // The sample over a child box's side (after a spatial split): the
    // child's side must lie in the same plane, and its rectangle's bounds
    // must be tile bounds; nothing otherwise.
    [[nodiscard]] std::optional<AreaSample> restricted(const glm::dvec3& box_lo,
                                                       const glm::dvec3& box_hi,
                                                       RestrictionStats* stats = nullptr) const;

private:
    raster::AreaSampleView view_;
    int render_width_ = 0, render_height_ = 0;
    TileGrid grid_;
};

}  // namespace rc5d::visibility
