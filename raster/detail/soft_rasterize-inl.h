// SoftRenderer's SIMD rasteriser: a set-up triangle's pixels covered many
// at a time, row by row (rasterize_rows) or block by block behind a coarse
// depth (rasterize_blocks), and the depth tests that drop hidden triangles
// before set-up.
//
// Per instruction set: included by soft_kernels.cpp, which Highway's
// foreach_target compiles once for each.
#if defined(RC5D_RASTER_DETAIL_SOFT_RASTERIZE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef RC5D_RASTER_DETAIL_SOFT_RASTERIZE_INL_H_
#undef RC5D_RASTER_DETAIL_SOFT_RASTERIZE_INL_H_
#else
#define RC5D_RASTER_DETAIL_SOFT_RASTERIZE_INL_H_
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <hwy/highway.h>

#include "raster/detail/soft_common.h"
#include "raster/detail/soft_kernels.h"
#include "raster/detail/soft_simd-inl.h"

HWY_BEFORE_NAMESPACE();
namespace rc5d::raster::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// What the span loops of one triangle share.
struct SpanConstants {
    VI iota, zero, id;
    VI step_x[3];
    VF zero_f, one_f, d_origin, d_dx, d_min, d_max;
    // The corners' depth range lies in (0, 1]: a clamped plane value is
    // then never beyond the far plane, above 1 or -0.
    bool in_range;

    explicit SpanConstants(const TriangleSetup& t) {
        const DF df;
        const DI di;
        iota = hn::Iota(di, 0);
        zero = hn::Zero(di);
        id = hn::Set(di, t.id);
        for (int k = 0; k < 3; ++k) step_x[k] = hn::Set(di, static_cast<std::int32_t>(t.step_x[k]));
        zero_f = hn::Zero(df);
        one_f = hn::Set(df, 1.0f);
        d_origin = hn::Set(df, t.d_origin);
        d_dx = hn::Set(df, t.d_dx);
        d_min = hn::Set(df, t.d_min);
        d_max = hn::Set(df, t.d_max);
        in_range = t.d_min > 0.0f && t.d_max <= 1.0f;
    }
};

// The depth test and write of one vector of pixels: lanes `inside` are
// covered, `plane` holds the plane's depth there and `old_d` the depth bits
// the pixels hold, which are returned as they are after. pixel_depth and
// the depth rule, in vectors: Max and Min are its clamps' a > b ? a : b and
// a < b ? a : b on every target while b (a bound, finite) is not NaN; the
// ids are read only on a tie. With kPlain the caller knows that every plane
// value here lies in [d_min, d_max] and in (0, 1]: pixel_depth then keeps it
// as it is.
template <bool kPlain, typename Mask, typename LoadIds>
HWY_INLINE Mask depth_wins(const SpanConstants& c, Mask inside, VF plane, VI old_d, VI& d_bits,
                           LoadIds&& load_ids) {
    const DI di;
    VF d = plane;
    auto ok = inside;
    if constexpr (!kPlain) {
        d = hn::Min(hn::Max(plane, c.d_min), c.d_max);
        if (!c.in_range) {
            ok = hn::And(inside, hn::RebindMask(di, hn::And(d >= c.zero_f, d <= c.one_f)));
            d = d + c.zero_f;
        }
    }
    d_bits = hn::BitCast(di, d);
    auto win = hn::And(ok, d_bits > old_d);
    const auto tie = hn::And(ok, d_bits == old_d);
    if (!hn::AllFalse(di, tie)) win = hn::Or(win, hn::And(tie, c.id < load_ids()));
    return win;
}

template <bool kPlain = false, typename Mask>
HWY_INLINE VI write_pixels(const SpanConstants& c, Mask inside, VF plane, VI old_d,
                           std::int32_t* depth, std::int32_t* owner) {
    const DI di;
    VI d_bits;
    const auto win =
        depth_wins<kPlain>(c, inside, plane, old_d, d_bits, [&] { return hn::LoadU(di, owner); });
    // The depth is stored whole (lanes that lose keep what was loaded; one
    // render owns its buffer), the ids where they change.
    const VI now = hn::IfThenElse(win, d_bits, old_d);
    hn::StoreU(now, di, depth);
    hn::BlendedStore(c.id, win, di, owner);
    return now;
}

// Covers columns x0..x1 of rows y0..y1 (inside the triangle's box), one
// column of Lanes() pixels at a time from column xa <= x0 (the block's
// first, for the block path: then a vector holds the same pixels in every
// row of the block), top to bottom: each pixel is written at most once, so
// the order is free. Only kEdges edges are tested, those numbered in
// `edges`, their functions at (xa, y0) given in `base` (exact in 32 bits
// there; the others hold everywhere). A column's edge values and
// depth-plane part are formed once and the edges stepped a row at a time;
// integer arithmetic wraps, so the lanes outside x0..x1 may overflow: they
// are masked. With kLeast, returns the least depth bits, afterwards, of the
// pixels the vectors held in rows y0..y1 (negative while one is empty).
// kPlain: see write_pixels.
template <bool kLeast, int kEdges, bool kPlain>
HWY_INLINE std::int32_t draw_box(const TriangleSetup& t, const SpanConstants& c, int xa, int x0,
                                 int x1, int y0, int y1, const std::int64_t (&base)[3],
                                 const int (&edges)[3], Framebuffer& fb) {
    const DF df;
    const DI di;
    const VF d_dy = hn::Set(df, t.d_dy), one = hn::Set(df, 1.0f);
    const VI none = hn::Set(di, std::numeric_limits<std::int32_t>::max());
    VI low = none;
    const VI start = hn::Set(di, x0 - xa), end = hn::Set(di, x1 - xa);
    const VI last_in_view = hn::Set(di, fb.width - 1 - xa);
    VI step_x[3], step_y[3];
    for (int k = 0; k < kEdges; ++k) {
        step_x[k] = c.step_x[edges[k]];
        step_y[k] = hn::Set(di, std::int32_t(t.step_y[edges[k]]));
    }
    const std::size_t width = std::size_t(fb.width);
    // (Lanes() is a constant on fixed-width targets: no division.)
    const int lanes = static_cast<int>(hn::Lanes(di));
    for (int column = (x0 - xa) / lanes * lanes; column <= x1 - xa; column += lanes) {
        const VI offset = hn::Set(di, column) + c.iota;
        const auto columns = hn::AndNot(offset < start, hn::Not(offset > end));
        const VI di_v = offset + hn::Set(di, xa - t.di0);
        const VF column_depth = c.d_origin + c.d_dx * hn::ConvertTo(df, di_v);
        VI edge[3];
        for (int k = 0; k < kEdges; ++k) {
            edge[k] = hn::Set(di, static_cast<std::int32_t>(base[edges[k]])) + offset * step_x[k];
        }
        const std::size_t first = std::size_t(y0) * width + std::size_t(xa + column);
        std::int32_t* depth = fb.depth_bits.data() + first;
        std::int32_t* owner = fb.id_data() + first;
        // The row's depth part d_dy * float(j - dj0), the row number kept as
        // an exact float.
        VF row = hn::Set(df, float(y0 - t.dj0));
        VI column_low = none;
        for (int j = y0; j <= y1; ++j, depth += width, owner += width, row = row + one) {
            const VI old_d = hn::LoadU(di, depth);
            auto inside = columns;
            if constexpr (kEdges > 0) {
                // (Highway 1.0 has no integer >= or <=: all >= 0 iff their
                // or is.)
                VI any_negative = edge[0];
                for (int k = 1; k < kEdges; ++k) any_negative = hn::Or(any_negative, edge[k]);
                inside = hn::AndNot(any_negative < c.zero, columns);
                for (int k = 0; k < kEdges; ++k) edge[k] = edge[k] + step_y[k];
            }
            VI now = old_d;
            if (kEdges == 0 || !hn::AllFalse(di, inside)) {
                const VF dy = d_dy * row;
                now = write_pixels<kPlain>(c, inside, column_depth + dy, old_d, depth, owner);
            }
            if constexpr (kLeast) column_low = hn::Min(column_low, now);
        }
        // Lanes past the viewport's last column held other pixels.
        if constexpr (kLeast) {
            low = hn::Min(low, hn::IfThenElse(offset > last_in_view, none, column_low));
        }
    }
    return hn::GetLane(hn::MinOfLanes(di, low));
}

// Vectors of kNarrowRows rows of 4 pixels, where a vector holds 8 or 16
// lanes (AVX2, AVX-512); none elsewhere.
#if !HWY_HAVE_SCALABLE && (HWY_MAX_BYTES == 32 || HWY_MAX_BYTES == 64)
constexpr int kNarrowRows = HWY_MAX_BYTES / 16;

// Rows j0 .. j0 + kNarrowRows - 1 at columns i0 .. i0 + 3, as one vector (a
// row per quarter or half), and back.
using D4 = hn::FixedTag<std::int32_t, 4>;
HWY_INLINE VI load_rows(const std::int32_t* p, std::size_t width) {
    const D4 d4;
#if HWY_MAX_BYTES == 64
    const hn::Half<DI> dh;
    return hn::Combine(DI(),
                       hn::Combine(dh, hn::LoadU(d4, p + 3 * width), hn::LoadU(d4, p + 2 * width)),
                       hn::Combine(dh, hn::LoadU(d4, p + width), hn::LoadU(d4, p)));
#else
    return hn::Combine(DI(), hn::LoadU(d4, p + width), hn::LoadU(d4, p));
#endif
}
HWY_INLINE void store_rows(VI v, std::int32_t* p, std::size_t width) {
    const D4 d4;
#if HWY_MAX_BYTES == 64
    const hn::Half<DI> dh;
    const auto lo = hn::LowerHalf(dh, v), hi = hn::UpperHalf(dh, v);
    hn::StoreU(hn::LowerHalf(d4, lo), d4, p);
    hn::StoreU(hn::UpperHalf(d4, lo), d4, p + width);
    hn::StoreU(hn::LowerHalf(d4, hi), d4, p + 2 * width);
    hn::StoreU(hn::UpperHalf(d4, hi), d4, p + 3 * width);
#else
    hn::StoreU(hn::LowerHalf(d4, v), d4, p);
    hn::StoreU(hn::UpperHalf(d4, v), d4, p + width);
#endif
}

// A box at most 4 pixels wide (tall slivers, common in area samples),
// kNarrowRows rows per vector, lane l holding column l % 4 of row l / 4:
// the same per-pixel operations as draw_box, on a fraction of the vectors.
// Returns the first row left to draw (fewer than kNarrowRows remain).
int draw_narrow(const TriangleSetup& t, Framebuffer& fb) {
    const SpanConstants c(t);
    const DF df;
    const DI di;
    const VI column = hn::And(c.iota, hn::Set(di, 3));
    const VI row = hn::ShiftRight<2>(c.iota);
    const auto columns = hn::Not(column > hn::Set(di, t.i1 - t.i0));
    VI edge[3], step[3];
    for (int k = 0; k < 3; ++k) {
        edge[k] = hn::Set(di, static_cast<std::int32_t>(t.f[k])) +
                  (column * c.step_x[k] + row * hn::Set(di, std::int32_t(t.step_y[k])));
        step[k] = hn::Set(di, std::int32_t(t.step_y[k] * kNarrowRows));
    }
    const VF column_depth =
        c.d_origin + c.d_dx * hn::ConvertTo(df, column + hn::Set(di, t.i0 - t.di0));
    const VF d_dy = hn::Set(df, t.d_dy), rows_step = hn::Set(df, float(kNarrowRows));
    VF row_number = hn::ConvertTo(df, row + hn::Set(di, t.j0 - t.dj0));  // j - dj0, exact
    const std::size_t width = std::size_t(fb.width);
    int j = t.j0;
    for (; j + kNarrowRows - 1 <= t.j1; j += kNarrowRows, row_number = row_number + rows_step) {
        VI any_negative = hn::Or(hn::Or(edge[0], edge[1]), edge[2]);
        const auto inside = hn::AndNot(any_negative < c.zero, columns);
        for (int k = 0; k < 3; ++k) edge[k] = edge[k] + step[k];
        if (hn::AllFalse(di, inside)) continue;
        const std::size_t first = std::size_t(j) * width + std::size_t(t.i0);
        std::int32_t* depth = fb.depth_bits.data() + first;
        std::int32_t* owner = fb.id_data() + first;
        const VI old_d = load_rows(depth, width);
        VI d_bits;
        const auto win = depth_wins<false>(c, inside, column_depth + d_dy * row_number, old_d,
                                           d_bits, [&] { return load_rows(owner, width); });
        if (hn::AllFalse(di, win)) continue;
        // Whole rows of 4 back (lanes that lose keep what was loaded).
        store_rows(hn::IfThenElse(win, d_bits, old_d), depth, width);
        store_rows(hn::IfThenElse(win, c.id, load_rows(owner, width)), owner, width);
    }
    return j;
}
#endif

// A small triangle whose edge functions fit in 32 bits: its whole box.
void rasterize_rows(const TriangleSetup& t, Framebuffer& fb) {
    const std::int64_t f[3] = {t.f[0], t.f[1], t.f[2]};
    constexpr int kAll[3] = {0, 1, 2};
    int j0 = t.j0;
#if !HWY_HAVE_SCALABLE && (HWY_MAX_BYTES == 32 || HWY_MAX_BYTES == 64)
    // (Its 4 columns must not run past the row: then stores of other
    // pixels' own values could land after their rows' own.)
    if (t.i1 - t.i0 < 4 && t.j1 - t.j0 >= kNarrowRows - 1 && t.i0 + 3 < fb.width) {
        j0 = draw_narrow(t, fb);
        if (j0 > t.j1) return;
    }
#endif
    // (Made here, after the narrow part, so that it stays in registers.)
    const SpanConstants c(t);
    std::int64_t at_j0[3];
    for (int k = 0; k < 3; ++k) at_j0[k] = f[k] + t.step_y[k] * (j0 - t.j0);
    draw_box<false, 3, false>(t, c, t.i0, t.i0, t.i1, j0, t.j1, at_j0, kAll, fb);
}

std::int64_t floor_div(std::int64_t a, std::int64_t b) {  // b > 0
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// The columns of the triangle's box where it may cover a pixel centre in
// some row y0..y1: each edge is a half-plane in x on each row, and being
// linear in y it is widest in the row where its function is largest, y0 or
// y1. False when there are none.
bool columns_in_rows(const TriangleSetup& t, int y0, int y1, int& first, int& last) {
    first = t.i0;
    last = t.i1;
    for (int k = 0; k < 3; ++k) {
        const std::int64_t sx = t.step_x[k];
        // F(x, y) = g + sx (x - i0) >= 0 with g = F(i0, y), at its widest.
        const std::int64_t g = t.f[k] + t.step_y[k] * ((t.step_y[k] > 0 ? y1 : y0) - t.j0);
        if (sx > 0) {
            first = static_cast<int>(std::max<std::int64_t>(
                first, t.i0 + floor_div(-g + sx - 1, sx)));  // i0 + ceil(-g / sx)
        } else if (sx < 0) {
            last = static_cast<int>(std::min<std::int64_t>(last, t.i0 + floor_div(g, -sx)));
        } else if (g < 0) {
            return false;
        }
    }
    return first <= last;
}

// The least reversed depth in block (bx, by) (its part inside the viewport)
// as it stands, or -1 while a pixel of it is empty: a lower bound for
// Framebuffer::coarse. Rows skip_y0..skip_y1 (whose least is known; -1 for
// none) are left out. Rows are read as whole vectors (the buffer's padding
// allows it) and the lanes past the right edge are ignored.
float block_min_depth(const Framebuffer& fb, int bx, int by, int skip_y0, int skip_y1) {
    const DI di;
    constexpr int kB = Framebuffer::kBlock;
    const int lanes = static_cast<int>(hn::Lanes(di));
    const VI none = hn::Set(di, std::numeric_limits<std::int32_t>::max());
    VI low = none;
    const int x1 = std::min(fb.width, bx * kB + kB);
    const int y1 = std::min(fb.height, by * kB + kB);
    for (int y = by * kB; y < y1; ++y) {
        if (y == skip_y0) {
            y = skip_y1;
            continue;
        }
        const std::int32_t* row = fb.depth_bits.data() + std::size_t(y) * std::size_t(fb.width);
        for (int x = bx * kB; x < x1; x += lanes) {
            const auto inside = hn::FirstN(di, std::size_t(x1 - x));
            low = hn::Min(low, hn::IfThenElse(inside, hn::LoadU(di, row + x), none));
        }
    }
    const std::int32_t bits = hn::GetLane(hn::MinOfLanes(di, low));
    return bits >= 0 ? std::bit_cast<float>(bits) : -1.0f;
}

// A large triangle: block by block, each row of blocks only where the edges
// allow. Blocks already nearer everywhere than the triangle can be
// (Framebuffer::coarse) are skipped first, then those it misses, on their
// corners' edge functions (linear, so extreme at corners). In the others
// only the edges that cross the block are tested, and those are small there
// (32 bits, whatever the triangle's size), and the depth clamp is left out
// where the block's plane values need none; the least depth the pixel loop
// gathers then raises the block's coarse depth, reading only the pixels it
// did not hold. None of it changes a pixel's result.
void rasterize_blocks(const TriangleSetup& t, Framebuffer& fb, SoftStats& stats) {
    const SpanConstants c(t);
    constexpr int kB = Framebuffer::kBlock;
    // Bounds on the float depth of any pixel of the box: the plane's value
    // at the corners, widened by more than the rounding of plane_depth.
    const float reach_x = float(std::max(std::abs(t.i0 - t.di0), std::abs(t.i1 - t.di0)));
    const float reach_y = float(std::max(std::abs(t.j0 - t.dj0), std::abs(t.j1 - t.dj0)));
    const float margin =
        (std::abs(t.d_origin) + std::abs(t.d_dx) * reach_x + std::abs(t.d_dy) * reach_y) *
            0x1p-20f +
        std::numeric_limits<float>::min();
    for (int by = t.j0 / kB; by <= t.j1 / kB; ++by) {
        const int y0 = std::max(by * kB, t.j0), y1 = std::min(by * kB + kB - 1, t.j1);
        int first_x, last_x;
        if (!columns_in_rows(t, y0, y1, first_x, last_x)) continue;
        // The edges at the first block's first column and row, stepped a
        // block at a time, and how far they fall and rise down the row.
        const int first_bx = first_x / kB;
        std::int64_t at_xa[3], fall[3], rise[3];
        for (int k = 0; k < 3; ++k) {
            at_xa[k] = t.f[k] + t.step_y[k] * (y0 - t.j0) + t.step_x[k] * (first_bx * kB - t.i0);
            const std::int64_t tall = t.step_y[k] * (y1 - y0);
            fall[k] = std::min<std::int64_t>(tall, 0);
            rise[k] = std::max<std::int64_t>(tall, 0);
        }
        // Depth first, which is cheaper than the edges: the pixels' plane
        // values, each rounded the same way, are monotone along each axis,
        // so over a block they are largest at the corner the steps point to
        // and least at the opposite one. Their row parts are this row's.
        const int high_y = t.d_dy > 0.0f ? y1 : y0;
        const float dy_hi = t.d_dy * float(high_y - t.dj0);
        const float dy_lo = t.d_dy * float(y0 + y1 - high_y - t.dj0);
        const auto next_block = [&] {
            for (int k = 0; k < 3; ++k) at_xa[k] += t.step_x[k] * kB;
        };
        for (int bx = first_bx; bx <= last_x / kB; ++bx, next_block()) {
            const int xa = bx * kB;
            const int x0 = std::max(xa, t.i0), x1 = std::min(xa + kB - 1, t.i1);
            const int high_x = t.d_dx > 0.0f ? x1 : x0;
            // plane_depth's operations, in its order.
            const float d_hi = (t.d_origin + t.d_dx * float(high_x - t.di0)) + dy_hi;
            const float d_lo = (t.d_origin + t.d_dx * float(x0 + x1 - high_x - t.di0)) + dy_lo;
            // Pixels are the plane kept to [d_min, d_max] (for a clipped
            // piece that range is the whole polygon's, which its plane need
            // not meet), and clamping is monotone: so are the bounds (d_max
            // and d_min should the plane give NaN).
            const float high = d_hi + margin, low = d_lo - margin;
            const float upper = high < t.d_max ? std::max(high, t.d_min) : t.d_max;
            const float lower = low > t.d_min ? std::min(low, t.d_max) : t.d_min;
            float& coarse = fb.coarse[std::size_t(by) * std::size_t(fb.blocks_x) + std::size_t(bx)];
            // Behind what the block holds, or (a triangle cut at the near
            // plane pixel by pixel) wholly nearer than the near plane.
            if (upper < coarse || lower > 1.0f) {
                ++stats.hidden_blocks;
                continue;
            }
            // The edges at the block's corners (linear, so extreme there);
            // the vectors start at its first column xa. Branch-free: which
            // edges cross a block is hard to predict.
            bool miss = false;
            int count = 0, edges[3] = {};
            for (int k = 0; k < 3; ++k) {
                const std::int64_t at_x0 = at_xa[k] + t.step_x[k] * (x0 - xa);
                const std::int64_t wide = t.step_x[k] * (x1 - x0);
                const std::int64_t lo = at_x0 + std::min<std::int64_t>(wide, 0) + fall[k];
                const std::int64_t hi = at_x0 + std::max<std::int64_t>(wide, 0) + rise[k];
                miss |= hi < 0;
                edges[count] = k;
                count += lo < 0 ? 1 : 0;
            }
            if (miss) continue;
            // Every pixel's plane value (the extremes d_lo and d_hi, computed
            // as the pixel loops compute them) within the corners' range and
            // in (0, 1]: pixel_depth keeps it as it is.
            const bool plain = d_lo > 0.0f && d_hi <= 1.0f && d_lo >= t.d_min && d_hi <= t.d_max;
            // An edge crossing the box is within |wide| + |tall| < 2^28 of
            // zero everywhere in it, and within 15 |step_x| < 2^27 more in
            // the block's columns to its left: 32 bits hold it.
            // Each kind inlined here (a call per block, and its set-up, cost
            // as much as a quarter of the block's rows).
            std::int32_t least = 0;
            const auto draw = [&](auto plane_plain) {
                const auto kind = [&](auto edges_crossing) {
                    constexpr int kEdges = decltype(edges_crossing)::value;
                    if (count != kEdges) return false;
                    least = draw_box<true, kEdges, decltype(plane_plain)::value>(
                        t, c, xa, x0, x1, y0, y1, at_xa, edges, fb);
                    return true;
                };
                using std::integral_constant;
                (void)(kind(integral_constant<int, 0>{}) || kind(integral_constant<int, 1>{}) ||
                       kind(integral_constant<int, 2>{}) || kind(integral_constant<int, 3>{}));
            };
            if (plain) {
                draw(std::true_type{});
            } else {
                draw(std::false_type{});
            }
            // The vectors held rows y0..y1 of the block, and all its columns
            // unless some vector of them lay wholly outside the box. Their
            // least depth, where it is no more than the coarse depth (or
            // empty), shows that the block's least is too: it stays.
            // Otherwise the block's other pixels are read.
            if (least < 0 || !(std::bit_cast<float>(least) > coarse)) continue;
            const int block_x1 = std::min(fb.width, xa + kB) - 1;
            const int block_y1 = std::min(fb.height, by * kB + kB) - 1;
            const int lanes = static_cast<int>(hn::Lanes(DI()));
            if ((x0 - xa) / lanes == 0 && (x1 - xa) / lanes == (block_x1 - xa) / lanes) {
                float held = std::bit_cast<float>(least);
                if (y0 != by * kB || y1 != block_y1) {
                    held = std::min(held, block_min_depth(fb, bx, by, y0, y1));
                }
                coarse = std::max(coarse, held);
            } else {
                coarse = std::max(coarse, block_min_depth(fb, bx, by, -1, -1));
            }
            fb.coarse_max = std::max(fb.coarse_max, coarse);
        }
    }
}

// Whether every block that pixels i0..i1 x j0..j1 touch is already nearer
// everywhere than `nearest`, the most a triangle there can reach: then none
// of its pixels can win.
bool hidden_by_coarse(const Framebuffer& fb, int i0, int i1, int j0, int j1, float nearest) {
    if (!(nearest < fb.coarse_max)) return false;  // no block can be nearer
    constexpr int kB = Framebuffer::kBlock;
    for (int by = j0 / kB; by <= j1 / kB; ++by) {
        for (int bx = i0 / kB; bx <= i1 / kB; ++bx) {
            if (!(nearest <
                  fb.coarse[std::size_t(by) * std::size_t(fb.blocks_x) + std::size_t(bx)])) {
                return false;
            }
        }
    }
    return true;
}

// Whether every pixel of i0..i1 x j0..j1 already holds a depth nearer than
// `nearest`: then none can go to a triangle there that reaches no nearer
// (a tie would go to the smaller id, so it must be strictly nearer). Rows
// are read as whole vectors (the buffer's padding allows it).
bool hidden_by_depth(const Framebuffer& fb, int i0, int i1, int j0, int j1, float nearest) {
    // Beyond the far plane it draws nothing anyway; from 0 up, bits order as
    // the floats do (empty pixels hold negative bits, which nothing beats).
    if (!(nearest >= 0.0f)) return false;
    const DI di;
    const int lanes = static_cast<int>(hn::Lanes(di));
    // (-0, whose bits are negative, as the +0 a pixel's depth -0 becomes.)
    const VI bound = hn::Set(di, std::bit_cast<std::int32_t>(nearest + 0.0f));
    const VI beyond = hn::Set(di, std::numeric_limits<std::int32_t>::max());
    for (int j = j0; j <= j1; ++j) {
        const std::int32_t* row = fb.depth_bits.data() + std::size_t(j) * std::size_t(fb.width);
        for (int x = i0; x <= i1; x += lanes) {
            const auto columns = hn::FirstN(di, std::size_t(i1 - x + 1));
            const VI d = hn::IfThenElse(columns, hn::LoadU(di, row + x), beyond);
            if (!hn::AllTrue(di, d > bound)) return false;
        }
    }
    return true;
}

// The same tests for a triangle before set-up, from the pixel box of its
// snapped corners and its nearest corner (its pixels keep to the corners'
// depth range): the coarse blocks, then the pixels of the box themselves
// when it is no larger than rasterize_rows draws (reading them costs a
// fraction of drawing them, at every viewport size: at 128^2 and up, where
// the blocks alone used to decide, it saves 0.1% to 5.6% of the
// instructions of rooms views).
bool hidden_before_setup(const Framebuffer& fb, int i0, int i1, int j0, int j1, float nearest) {
    // The front end passes no empty box on; were one to come, set-up decides.
    if (i0 > i1 || j0 > j1) return false;
    if (hidden_by_coarse(fb, i0, i1, j0, j1, nearest)) return true;
    return (i1 - i0 + 1) * (j1 - j0 + 1) <= kBlockedArea &&
           hidden_by_depth(fb, i0, i1, j0, j1, nearest);
}

bool hidden_before_setup(const Framebuffer& fb, const SnappedVertex (&v)[3], float nearest) {
    const std::int32_t min_x = std::min({v[0].x, v[1].x, v[2].x});
    const std::int32_t max_x = std::max({v[0].x, v[1].x, v[2].x});
    const std::int32_t min_y = std::min({v[0].y, v[1].y, v[2].y});
    const std::int32_t max_y = std::max({v[0].y, v[1].y, v[2].y});
    return hidden_before_setup(fb, std::max(0, (min_x + kSubpixelScale - 1) >> kSubpixelBits),
                               std::min(fb.width - 1, max_x >> kSubpixelBits),
                               std::max(0, (min_y + kSubpixelScale - 1) >> kSubpixelBits),
                               std::min(fb.height - 1, max_y >> kSubpixelBits), nearest);
}

// The depth at the centre of the triangle's box, kept to its range: what
// orders the occluders.
float centre_depth(const TriangleSetup& t) {
    const float d = plane_depth(t, (t.i1 - t.i0) / 2, (t.j1 - t.j0) / 2);
    return d > t.d_min ? (d < t.d_max ? d : t.d_max) : t.d_min;
}

}  // namespace HWY_NAMESPACE
}  // namespace rc5d::raster::detail
HWY_AFTER_NAMESPACE();

#endif  // RC5D_RASTER_DETAIL_SOFT_RASTERIZE_INL_H_
