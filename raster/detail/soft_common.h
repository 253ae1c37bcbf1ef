// Internal to SoftRenderer: the pieces shared by its SIMD kernels
// (soft_kernels.cpp, one copy per instruction set) and its scalar reference
// path (render_reference, soft_common.cpp). Every float operation that
// decides visibility is
// written out in one fixed order, as a separate multiply and add, so that
// scalar and SIMD code compute the same bits.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/view.h"

namespace rc5d::raster::detail {

// Subpixel bits of snapped vertex positions (llvmpipe's FIXED_ORDER).
inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixelScale = 1 << kSubpixelBits;
// Frame x and y stay within [-kGuardBand, size + kGuardBand] without
// clipping: snapped positions are then below 2^22 in magnitude, where
// rounding by the 1.5 * 2^23 trick is exact round-to-nearest-even, both in
// the frame and relative to a window of it.
inline constexpr float kGuardBand = 8192.0f;
inline constexpr float kRoundMagic = 12582912.0f;  // 1.5 * 2^23
static_assert((kMaxViewportSize + kGuardBand) * kSubpixelScale < float(1 << 22),
              "snapped positions must stay below 2^22");

// The float constants of a view, the same for every path.
//
// Depth is kept reversed: e = (w - z) / 2 as its own row of the matrix, and
// the depth value e / w = 1 - window depth, 1 at the near plane and 0 at the
// far one. With a perspective view most of the scene has window depth near
// 1, where a float resolves only 2^-24; 1 minus it is near 0, where floats
// are dense. The row is formed in double, so w - z does not cancel per
// vertex (the float dot product with the point still rounds, relative to
// the terms: far from the world origin, less precision).
//
// Windows (View's x0, y0): everything up to snapping happens in the frame,
// whose viewport the matrix maps to (the guard band is the frame's too),
// and snapped positions are then moved by the window's corner, a whole
// number of pixels, exactly. With depth planes placed at a pixel fixed to
// the triangle (TriangleSetup::di0), every pixel of a window is decided by
// the same numbers as in the whole frame's render.
struct ViewConstants {
    float m[4][4];                    // rows x, y, e, w of the clip transform, m[row][column]
    float half_width, half_height;    // of the frame
    float guard_x, guard_y;           // |x| <= guard_x * w keeps x inside the guard band
    int width, height;                // of the picture (the window)
    int x0, y0;                       // the window's corner in the frame, in pixels
    std::int32_t offset_x, offset_y;  // the same in 1/256 pixel

    explicit ViewConstants(const View& view);
};

// Clip coordinates of a point (with e in place of z): each row as
// ((m0 x + m1 y) + m2 z) + m3.
struct ClipVertex {
    float x, y, e, w;
};

inline ClipVertex to_clip(const ViewConstants& vc, float x, float y, float z) {
    ClipVertex c;
    float* out[4] = {&c.x, &c.y, &c.e, &c.w};
    for (int r = 0; r < 4; ++r) {
        const float p = vc.m[r][0] * x;
        const float q = vc.m[r][1] * y;
        const float s = vc.m[r][2] * z;
        *out[r] = ((p + q) + s) + vc.m[r][3];
    }
    return c;
}

// Round to nearest, ties to even, for |v| < 2^22: the addition rounds.
inline float round_even(float v) {
    const float big = v + kRoundMagic;
    return big - kRoundMagic;
}

// A vertex in window space: x, y in 1/256 pixel with pixel (i, j)'s centre at
// (256 i, 256 j), rows down; d the reversed depth e / w (1 near, 0 far).
struct SnappedVertex {
    std::int32_t x, y;
    float d;
};

// Perspective divide, viewport, snapping: x_w = ndc * half + half, then
// (x_w - 0.5) * 256 rounded, in the frame, then moved to the window; rows
// run down, so y uses -ndc.
inline SnappedVertex project(const ViewConstants& vc, const ClipVertex& c) {
    const float nx = c.x / c.w;
    const float ny = c.y / c.w;
    const float wx = nx * vc.half_width + vc.half_width;
    const float wy = (-ny) * vc.half_height + vc.half_height;
    SnappedVertex s;
    s.x = static_cast<std::int32_t>(round_even((wx - 0.5f) * float(kSubpixelScale))) - vc.offset_x;
    s.y = static_cast<std::int32_t>(round_even((wy - 0.5f) * float(kSubpixelScale))) - vc.offset_y;
    s.d = c.e / c.w;
    return s;
}

// The pixel whose centre is nearest a snapped position (ties up), the same
// pixel of the frame in every window of it.
inline std::int32_t nearest_centre(std::int32_t snapped) {
    return (snapped + kSubpixelScale / 2) >> kSubpixelBits;  // arithmetic
}

// Whether the box [min_x, max_x] x [min_y, max_y] of snapped positions holds
// a pixel centre of a width x height viewport.
inline bool box_holds_pixel_centre(std::int32_t min_x, std::int32_t max_x, std::int32_t min_y,
                                   std::int32_t max_y, int width, int height) {
    constexpr std::int32_t kUp = kSubpixelScale - 1;
    const std::int32_t i0 = std::max(0, (min_x + kUp) >> kSubpixelBits);
    const std::int32_t i1 = std::min(width - 1, max_x >> kSubpixelBits);
    const std::int32_t j0 = std::max(0, (min_y + kUp) >> kSubpixelBits);
    const std::int32_t j1 = std::min(height - 1, max_y >> kSubpixelBits);
    return i0 <= i1 && j0 <= j1;
}

// Outcode bits: which side of which clip plane a vertex lies on.
enum Outcode : unsigned {
    kLeft = 1,
    kRight = 2,
    kBottom = 4,
    kTop = 8,
    kNear = 16,
    kFar = 32,
    kGuard = 64,       // outside the guard band in x or y
    kNotFinite = 128,  // a clip coordinate overflowed float
    kTooNear = 256,    // reversed depth above 2, or at or behind the eye's plane
};

inline unsigned outcode(const ViewConstants& vc, const ClipVertex& c) {
    unsigned code = 0;
    if (c.x < -c.w) code |= kLeft;
    if (c.x > c.w) code |= kRight;
    if (c.y < -c.w) code |= kBottom;
    if (c.y > c.w) code |= kTop;
    // z < -w; and w <= 0 (or NaN), which no point inside a view's volume
    // has and a well-formed view puts beyond its near plane anyway: such a
    // corner is clipped, never projected.
    if (c.e > c.w || !(c.w > 0.0f)) code |= kNear;
    if (c.e * 0.5f > c.w || !(c.w > 0.0f)) code |= kTooNear;
    if (c.e < 0.0f) code |= kFar;  // z > w
    const float gx = vc.guard_x * c.w, gy = vc.guard_y * c.w;
    if (c.x > gx || c.x < -gx || c.y > gy || c.y < -gy) code |= kGuard;
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.e) || !std::isfinite(c.w)) {
        code |= kNotFinite;
    }
    return code;
}

// What the per-triangle front end decides: drop it, draw it, or clip it first.
enum class Route : std::uint8_t { kCulled, kFast, kClip };

// Triangles whose coordinates overflow float under the view (beyond 1e30 or
// so) are not drawn: no clipping or snapping could place them.
//
// A triangle across the near plane is clipped only when a corner is too
// near (kTooNear) or outside the guard band. Otherwise it is drawn whole and
// cut pixel by pixel, like one across the far plane: a pixel whose depth is
// nearer than the near plane is not drawn (pixel_depth). Projection is sound
// there (w > 0, inside the guard band), reversed depth is affine in window
// space and keeps its precision below 2, and triangles sharing an edge stay
// watertight, where clipping would give each its own new corners. Area
// samples, whose front plane is a cell's face through the scene, cut many
// triangles this way.
inline Route route(unsigned c0, unsigned c1, unsigned c2) {
    if ((c0 & c1 & c2 & (kLeft | kRight | kBottom | kTop | kNear | kFar)) != 0 ||
        ((c0 | c1 | c2) & kNotFinite) != 0) {
        return Route::kCulled;
    }
    if (((c0 | c1 | c2) & (kTooNear | kGuard)) != 0) return Route::kClip;
    return Route::kFast;
}

// A triangle ready to rasterise: its pixel bounding box, edge functions and
// depth plane, all exact integers or fixed-order floats.
//
// Edge k runs from a to b (after ordering the corners so the area is
// positive); a pixel centre P = 256 (i, j) is inside when
//   E(P) = dX (P.y - a.y) - dY (P.x - a.x) >= 0 on top-left edges, > 0 on
// the others (the fill rule). With D(i, j) = dX j - dY i and
// C = dX a.y - dY a.x, E = 256 D - C, so the test is D >= T with
// T = ceil(C / 256) or floor(C / 256) + 1: F = D - T >= 0, stepping by -dY
// per column and dX per row.
struct TriangleSetup {
    int i0, i1, j0, j1;      // inclusive pixel bounds, inside the viewport
    std::int64_t f[3];       // F at (i0, j0)
    std::int64_t step_x[3];  // F(i + 1, j) - F(i, j)
    std::int64_t step_y[3];  // F(i, j + 1) - F(i, j)
    bool fits_int32;         // F fits in int32 everywhere in the box
    // The depth plane is placed at pixel (di0, dj0), the one nearest its
    // origin corner: not at the box origin, which a window can move.
    int di0, dj0;
    float d_origin;      // reversed depth at (di0, dj0)
    float d_dx, d_dy;    // its steps per pixel
    float d_min, d_max;  // the corners' depth range, which pixels keep to
    std::int32_t id;     // the triangle's id (ids are below 2^31)
};

// The depth plane through three snapped corners (of nonzero area), in
// double and subpixel units: d(x, y) = origin.d + a (x - origin.x) +
// b (y - origin.y).
struct DepthPlane {
    double a, b;
    SnappedVertex origin;
};
DepthPlane depth_plane(const SnappedVertex (&p)[3]);

// Where a clipped triangle's pieces take their depth from: the plane of its
// best-conditioned piece (a sliver's corners, snapped, can tilt its plane
// far off) and the range of the whole polygon's corners.
struct SharedDepth {
    DepthPlane plane;
    float d_min, d_max;
};

// Sets up a snapped triangle; false when it covers no pixel centre of the
// viewport (outside, between centres, or zero area after snapping). Depth
// comes from `v`, or from `shared` when given.
bool setup_triangle(const SnappedVertex (&v)[3], int width, int height, std::int32_t id,
                    TriangleSetup& out, const SharedDepth* shared = nullptr);

// Twice the signed area of a snapped triangle, in (1/256 pixel)^2.
inline std::int64_t area2(const SnappedVertex (&v)[3]) {
    return (std::int64_t{v[1].x} - v[0].x) * (std::int64_t{v[2].y} - v[0].y) -
           (std::int64_t{v[2].x} - v[0].x) * (std::int64_t{v[1].y} - v[0].y);
}

// The plane's reversed depth at pixel (i0 + di, j0 + dj): with
// (x, y) = that pixel - (di0, dj0), (d_origin + d_dx x) + d_dy y.
inline float plane_depth(const TriangleSetup& t, int di, int dj) {
    const float dx = t.d_dx * float(t.i0 + di - t.di0);
    const float dy = t.d_dy * float(t.j0 + dj - t.dj0);
    return (t.d_origin + dx) + dy;
}

// What a covered pixel's depth becomes: the plane's value kept to the
// corners' range (inside the snapped triangle this only undoes rounding,
// which for a steep sliver's extrapolated plane can be large; a clipped
// piece takes the plane of its polygon's largest piece and the range of the
// whole polygon, which that plane need not meet exactly),
// false beyond the far plane (d < 0) or nearer than the near one (d > 1;
// see route), and -0 as +0.
inline bool pixel_depth(const TriangleSetup& t, float plane, float& d) {
    d = plane > t.d_min ? plane : t.d_min;
    d = d < t.d_max ? d : t.d_max;
    if (!(d >= 0.0f && d <= 1.0f)) return false;
    d = d + 0.0f;
    return true;
}

struct Framebuffer;

// The parts of setup_triangle and rasterize_scalar that the kernels' path
// for one-pixel triangles shares: the depth plane through the corners p,
// placed at the pixel nearest p[0], and their range, and the depth test and
// write of the covered pixel (i0 + di, j0 + dj).
void setup_depth(const SnappedVertex (&p)[3], TriangleSetup& out);
void write_pixel(const TriangleSetup& t, int di, int dj, Framebuffer& fb);

// The framebuffer during a render: reversed depth as float bits (all are
// >= +0, so their bits order like the floats; larger is nearer) and the id,
// per pixel. Ids compare as int32: real ones are below 2^31, and the empty
// one (kNoItem, -1) never meets a drawn depth in a tie.
struct Framebuffer {
    int width = 0, height = 0;
    std::vector<std::int32_t> depth_bits;
    // ids as uint32 so that they can move to an ItemBuffer without a copy;
    // compared as int32.
    std::vector<std::uint32_t> ids;
    // Coarse depth of kBlock x kBlock pixel blocks: every pixel of the block
    // holds at least this reversed depth (the SIMD path's occlusion test;
    // -1 until a triangle covers the whole block).
    static constexpr int kBlock = 16;
    int blocks_x = 0;
    std::vector<float> coarse;
    float coarse_max = -1.0f;  // the largest of them, for a quick "none"

    // Vector loads and stores of a row's last pixels may reach this far past
    // the last pixel.
    static constexpr std::size_t kPadding = 64;
    // Below every depth drawn (drawn ones are >= +0, whose bits are >= 0),
    // and a byte pattern, so that clearing is a memset.
    static constexpr std::int32_t kEmptyDepth = std::int32_t(0x80808080u);
    static constexpr std::int32_t kEmptyId = -1;  // kNoItem

    // Takes the ItemBuffer's id storage (to reuse its allocation), and gives
    // it back holding the picture, trimmed to width * height.
    void take_ids_from(ItemBuffer& out);
    void hand_ids_to(ItemBuffer& out);
    [[nodiscard]] std::int32_t* id_data() { return reinterpret_cast<std::int32_t*>(ids.data()); }
    void reset(int w, int h);
};

// Draws one set-up triangle, one pixel at a time, with int64 edge
// functions: the reference for the SIMD kernels.
void rasterize_scalar(const TriangleSetup& t, Framebuffer& fb);

// Clips a triangle against the near plane and the guard band in clip space
// (Sutherland-Hodgman, in float, in a fixed order) and sets up each
// triangle of the resulting fan; `draw` is called with each TriangleSetup.
template <typename Draw>
void clip_and_draw(const ViewConstants& vc, const ClipVertex (&corners)[3], std::int32_t id,
                   Draw&& draw);

// Renders `items` into `fb` with the scalar reference path, the triangles
// in `order` (indices into items) or, when it is empty, in items' order.
void render_reference(const ItemSet& items, const ViewConstants& vc, Framebuffer& fb,
                      std::span<const std::uint32_t> order = {});

// Fills an ItemBuffer from the framebuffer: its ids are handed over without a
// copy; depth (window depth = 1 - reversed) only when out.with_depth.
void resolve(Framebuffer& fb, ItemBuffer& out);

}  // namespace rc5d::raster::detail

#include "raster/detail/soft_clip-inl.h"
