// SoftRenderer's SIMD front end: every triangle of a set transformed,
// culled and snapped, many at a time; the one-pixel ones drawn, the small
// ones set up, and the rest binned for the drawing (FrontEndScratch).
//
// Per instruction set: included by soft_kernels.cpp, which Highway's
// foreach_target compiles once for each.
#if defined(RC5D_RASTER_DETAIL_SOFT_FRONT_END_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef RC5D_RASTER_DETAIL_SOFT_FRONT_END_INL_H_
#undef RC5D_RASTER_DETAIL_SOFT_FRONT_END_INL_H_
#else
#define RC5D_RASTER_DETAIL_SOFT_FRONT_END_INL_H_
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <hwy/highway.h>

#include "common/check.h"
#include "raster/detail/soft_common.h"
#include "raster/detail/soft_kernels.h"
#include "raster/detail/soft_simd-inl.h"

HWY_BEFORE_NAMESPACE();
namespace rc5d::raster::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Fast-route triangles whose snapped corners span at most this many
// subpixel units (64 pixels) each way are set up in the front end.
constexpr std::int32_t kSmallExtent = 1 << 14;

// The pixel nearest each snapped position (nearest_centre).
HWY_INLINE VI nearest_centres(VI snapped) {
    return hn::ShiftRight<kSubpixelBits>(snapped + hn::Set(DI(), kSubpixelScale / 2));
}

// setup_depth's plane (d_origin, d_dx, d_dy) for the lanes `needed` of
// corners x, y, d (oriented for positive area), placed at the pixel nearest
// corner 0 (nearest_centres): the same double operations in the same
// order, a half vector at a time (each half only if it holds a needed
// lane), so the same bits. The other lanes give what they give.
template <typename Mask>
void depth_planes(const VI (&x)[3], const VI (&y)[3], const VF (&d)[3], Mask needed, VF& origin,
                  VF& step_x, VF& step_y) {
    const DF df;
#if HWY_TARGET == HWY_SCALAR
    // One lane: the scalar code itself.
    (void)needed;
    const SnappedVertex v[3] = {{hn::GetLane(x[0]), hn::GetLane(y[0]), hn::GetLane(d[0])},
                                {hn::GetLane(x[1]), hn::GetLane(y[1]), hn::GetLane(d[1])},
                                {hn::GetLane(x[2]), hn::GetLane(y[2]), hn::GetLane(d[2])}};
    TriangleSetup t{};
    setup_depth(v, t);
    origin = hn::Set(df, t.d_origin);
    step_x = hn::Set(df, t.d_dx);
    step_y = hn::Set(df, t.d_dy);
#else
    const hn::Half<DF> dfh;
    const hn::Half<DI> dih;
    const hn::Repartition<double, DF> dd;
    using VD = hn::Vec<decltype(dd)>;
    const VD scale = hn::Set(dd, double(kSubpixelScale)), one = hn::Set(dd, 1.0);
    const VI i0 = nearest_centres(x[0]), j0 = nearest_centres(y[0]);
    std::uint64_t bits = 0;
    hn::StoreMaskBits(df, hn::RebindMask(df, needed), reinterpret_cast<std::uint8_t*>(&bits));
    const std::size_t half_lanes = hn::Lanes(dfh);
    hn::Vec<decltype(dfh)> half_result[3][2];
    for (int half = 0; half < 2; ++half) {
        if ((bits >> (half * half_lanes) & ((std::uint64_t{1} << half_lanes) - 1)) == 0) {
            for (auto& r : half_result) r[half] = hn::Zero(dfh);
            continue;
        }
        const auto wide_i = [&](VI v) {
            return hn::PromoteTo(dd, half == 0 ? hn::LowerHalf(dih, v) : hn::UpperHalf(dih, v));
        };
        const auto wide_f = [&](VF v) {
            return hn::PromoteTo(dd, half == 0 ? hn::LowerHalf(dfh, v) : hn::UpperHalf(dfh, v));
        };
        const VD x0 = wide_i(x[0]), y0 = wide_i(y[0]), d0 = wide_f(d[0]);
        const VD x1 = wide_i(x[1]) - x0, y1 = wide_i(y[1]) - y0;
        const VD x2 = wide_i(x[2]) - x0, y2 = wide_i(y[2]) - y0;
        const VD d1 = wide_f(d[1]) - d0, d2 = wide_f(d[2]) - d0;
        // area2() in int64 is exact, and so is this (products below 2^47).
        const VD inverse_area = one / (x1 * y2 - x2 * y1);
        const VD a = (d1 * y2 - d2 * y1) * inverse_area;
        const VD b = (x1 * d2 - x2 * d1) * inverse_area;
        const VD at_origin = (d0 + a * (wide_i(i0) * scale - x0)) + b * (wide_i(j0) * scale - y0);
        half_result[0][half] = hn::DemoteTo(dfh, at_origin);
        half_result[1][half] = hn::DemoteTo(dfh, a * scale);
        half_result[2][half] = hn::DemoteTo(dfh, b * scale);
    }
    origin = hn::Combine(df, half_result[0][1], half_result[0][0]);
    step_x = hn::Combine(df, half_result[1][1], half_result[1][0]);
    step_y = hn::Combine(df, half_result[2][1], half_result[2][0]);
#endif
}

// Draws the one-pixel triangles of a vector (lanes `single`: fast route, box
// holding the one pixel centre (i0, j0); `index`: each lane's place in
// `ids`), deciding coverage in SIMD. It makes
// exactly setup_triangle's decisions: a one-pixel box means every corner lies
// within 256 units of that centre, so with r = corner - centre the edge
// function there is -(dX r_a.y - dY r_a.x) (no rounding: 256 D - C), and the
// area and edge products fit in 32 bits. The depth planes are found in
// vectors too (depth_planes); the write is shared scalar code, lane by lane.
template <typename Mask>
void draw_single_pixels(const VI (&x)[3], const VI (&y)[3], const VF (&d)[3], VI i0, VI j0,
                        Mask single, VI index, const std::uint32_t* ids, Framebuffer& fb) {
    const DF df;
    const DI di;
    const VI zero = hn::Zero(di);
    const VI cx = hn::ShiftLeft<kSubpixelBits>(i0), cy = hn::ShiftLeft<kSubpixelBits>(j0);
    VI rx[3], ry[3];
    VF rd[3] = {d[0], d[1], d[2]};
    for (int k = 0; k < 3; ++k) {
        rx[k] = x[k] - cx;
        ry[k] = y[k] - cy;
    }
    const VI area = (rx[1] - rx[0]) * (ry[2] - ry[0]) - (rx[2] - rx[0]) * (ry[1] - ry[0]);
    const auto flip = area < zero;
    const VI x1 = hn::IfThenElse(flip, rx[2], rx[1]), x2 = hn::IfThenElse(flip, rx[1], rx[2]);
    const VI y1 = hn::IfThenElse(flip, ry[2], ry[1]), y2 = hn::IfThenElse(flip, ry[1], ry[2]);
    const auto flip_f = hn::RebindMask(df, flip);
    const VF d1 = hn::IfThenElse(flip_f, rd[2], rd[1]), d2 = hn::IfThenElse(flip_f, rd[1], rd[2]);
    rx[1] = x1;
    rx[2] = x2;
    ry[1] = y1;
    ry[2] = y2;
    rd[1] = d1;
    rd[2] = d2;
    auto inside = hn::And(hn::RebindMask(di, single), hn::Not(area == zero));
    for (int k = 0; k < 3; ++k) {
        const int b = k == 2 ? 0 : k + 1;
        const VI dx = rx[b] - rx[k], dy = ry[b] - ry[k];
        const VI r = dx * ry[k] - dy * rx[k];
        const auto top_left = hn::Or(hn::And(dy == zero, dx > zero), dy < zero);
        inside = hn::And(inside, hn::Or(r < zero, hn::And(top_left, r == zero)));
    }
    if (hn::AllFalse(di, inside)) return;

    // The oriented corners back in absolute units, and their depth plane.
    VI ax[3], ay[3];
    for (int k = 0; k < 3; ++k) {
        ax[k] = rx[k] + cx;
        ay[k] = ry[k] + cy;
    }
    VF origin, step_x, step_y;
    const VI depth_i = nearest_centres(ax[0]), depth_j = nearest_centres(ay[0]);
    depth_planes(ax, ay, rd, inside, origin, step_x, step_y);
    constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(float);
    alignas(64) std::int32_t pi[kMax], pj[kMax], mask[kMax], pk[kMax], qi[kMax], qj[kMax];
    alignas(64) float ld[3][kMax], po[kMax], px[kMax], py[kMax];
    for (int k = 0; k < 3; ++k) hn::Store(rd[k], df, ld[k]);
    hn::Store(origin, df, po);
    hn::Store(step_x, df, px);
    hn::Store(step_y, df, py);
    hn::Store(i0, di, pi);
    hn::Store(j0, di, pj);
    hn::Store(depth_i, di, qi);
    hn::Store(depth_j, di, qj);
    hn::Store(hn::VecFromMask(di, inside), di, mask);
    hn::Store(index, di, pk);
    for (std::size_t lane = 0; lane < hn::Lanes(di); ++lane) {
        if (mask[lane] == 0) continue;
        TriangleSetup t{};
        t.i0 = t.i1 = pi[lane];
        t.j0 = t.j1 = pj[lane];
        t.di0 = qi[lane];
        t.dj0 = qj[lane];
        t.d_origin = po[lane];
        t.d_dx = px[lane];
        t.d_dy = py[lane];
        t.d_min = std::min({ld[0][lane], ld[1][lane], ld[2][lane]});
        t.d_max = std::max({ld[0][lane], ld[1][lane], ld[2][lane]});
        t.id = static_cast<std::int32_t>(ids[pk[lane]]);
        write_pixel(t, 0, 0, fb);
    }
}

// Tests on the batches' boxes, a vector of batches at a time, each of which drops
// only batches that the front end would find draw nothing.
//
// The six planes of the view volume: plane k is a_k . P + c_k, a sum of two
// rows of the clip transform (x + w >= 0 is the left plane, w - e >= 0 the
// near one, e >= 0 the far one), and a box all of whose points give less
// than -margin lies wholly outside it. Every corner in it is then outside in
// the front end's float arithmetic too: margin, 2^-18 of the largest sum of
// term magnitudes any corner of the set can have, is far above the rounding
// of both computations (below 16 float ulps of that sum).
//
// The box's projection: with w above the margin everywhere in it, the
// x / w and y / w of its points lie between those of its clip intervals'
// ends, and so do those of every corner, and of every piece clipping cuts,
// the same margin and a slack on the snapped positions covering the
// rounding. When no pixel centre lies in that rectangle, no triangle's
// snapped box holds one, and setup_triangle would reject each of them.
struct BatchTests {
    VF a[6][3], c[6];
    VF row[3][3], row_c[3];  // rows x, y, w of the clip transform
    VF margin, neg_margin;

    BatchTests(const ViewConstants& vc, float max_magnitude) {
        const DF df;
        // (row, sign of the row, other row, its sign): x, y, e, w are 0..3.
        constexpr int kPlanes[6][4] = {{0, 1, 3, 1},  {3, 1, 0, -1}, {1, 1, 3, 1},
                                       {3, 1, 1, -1}, {3, 1, 2, -1}, {2, 1, 2, 0}};
        double terms = 0.0;
        for (int col = 0; col < 4; ++col) {
            double largest = 0.0;
            for (int r = 0; r < 4; ++r) largest = std::max(largest, std::abs(double(vc.m[r][col])));
            terms += 2.0 * largest * (col < 3 ? double(max_magnitude) : 1.0);
        }
        margin = hn::Set(df, static_cast<float>(terms * 0x1p-18));
        neg_margin = hn::Neg(margin);
        for (int k = 0; k < 6; ++k) {
            const auto& p = kPlanes[k];
            for (int col = 0; col < 4; ++col) {
                const float v = static_cast<float>(p[1] * double(vc.m[p[0]][col]) +
                                                   p[3] * double(vc.m[p[2]][col]));
                if (col < 3) {
                    a[k][col] = hn::Set(df, v);
                } else {
                    c[k] = hn::Set(df, v);
                }
            }
        }
        constexpr int kRows[3] = {0, 1, 3};
        for (int r = 0; r < 3; ++r) {
            for (int col = 0; col < 3; ++col) row[r][col] = hn::Set(df, vc.m[kRows[r]][col]);
            row_c[r] = hn::Set(df, vc.m[kRows[r]][3]);
        }
    }

    struct Boxes {
        VF lo[3], hi[3];
    };
    [[nodiscard]] static Boxes load(const ItemSet& items, std::size_t group) {
        const DF df;
        Boxes b;
        for (int axis = 0; axis < 3; ++axis) {
            b.lo[axis] = hn::LoadU(df, items.batch_lo(axis) + group);
            b.hi[axis] = hn::LoadU(df, items.batch_hi(axis) + group);
        }
        return b;
    }

    // Lanes whose box lies inside every plane of the view volume by the
    // margin: each corner in it then passes every outcode test in the front
    // end's arithmetic too (inside the view, it is inside the guard band and
    // has w > 0: no culling, no clipping), and those tests are left out.
    [[nodiscard]] auto inside(const Boxes& b) const {
        auto in = hn::Not(hn::FirstN(DF(), 0));
        for (int k = 0; k < 6; ++k) in = hn::And(in, plane_bound(b, k, false) >= margin);
        return in;
    }

    // Lanes whose box is outside a plane.
    [[nodiscard]] auto outside(const Boxes& b) const {
        auto out = hn::FirstN(DF(), 0);
        for (int k = 0; k < 6; ++k) out = hn::Or(out, plane_bound(b, k, true) < neg_margin);
        return out;
    }

    // Plane k's least (or with `greatest`, greatest) value over each box.
    [[nodiscard]] VF plane_bound(const Boxes& b, int k, bool greatest) const {
        VF sum = c[k];
        for (int axis = 0; axis < 3; ++axis) {
            const VF at_lo = a[k][axis] * b.lo[axis];
            const VF at_hi = a[k][axis] * b.hi[axis];
            sum = sum + (greatest ? hn::Max(at_lo, at_hi) : hn::Min(at_lo, at_hi));
        }
        return sum;
    }

    // Lanes whose box projects between pixel centres (or off the viewport).
    [[nodiscard]] auto between_centres(const ViewConstants& vc, const Boxes& b) const {
        const DF df;
        VF lo[3], hi[3];  // x, y, w over the box, widened by the margin
        for (int r = 0; r < 3; ++r) {
            lo[r] = hi[r] = row_c[r];
            for (int axis = 0; axis < 3; ++axis) {
                const VF p = row[r][axis] * b.lo[axis];
                const VF q = row[r][axis] * b.hi[axis];
                lo[r] = lo[r] + hn::Min(p, q);
                hi[r] = hi[r] + hn::Max(p, q);
            }
            lo[r] = lo[r] - margin;
            hi[r] = hi[r] + margin;
        }
        const VF zero = hn::Zero(df);
        const auto ahead = lo[2] > zero;
        const VF w_lo = hn::IfThenElse(ahead, lo[2], hn::Set(df, 1.0f));  // no 0 / 0
        const VF w_hi = hn::IfThenElse(ahead, hi[2], hn::Set(df, 1.0f));
        const auto quotient_range = [&](int r, VF& least, VF& most) {
            least = hn::Min(lo[r] / w_lo, lo[r] / w_hi);
            most = hn::Max(hi[r] / w_lo, hi[r] / w_hi);
        };
        VF nx0, nx1, ny0, ny1;
        quotient_range(0, nx0, nx1);
        quotient_range(1, ny0, ny1);
        // Snapped-position bounds as project() forms them before moving
        // them to the window (rows run down, so y swaps its ends), in 1/256
        // pixel of the frame.
        const VF half = hn::Set(df, 0.5f), scale = hn::Set(df, float(kSubpixelScale));
        const auto snapped = [&](VF ndc, float half_size) {
            const VF h = hn::Set(df, half_size);
            return ((ndc * h + h) - half) * scale;
        };
        // The window's pixels are the frame's first .. last.
        const auto centre_between = [&](VF s0, VF s1, float half_size, int first_centre,
                                        int last_centre) {
            // 1/16 pixel plus 2^-17 of the positions' size: far above the
            // rounding of either computation.
            const VF relative = hn::Set(df, 0x1p-17f);
            const VF base = hn::Set(df, 16.0f + half_size * float(kSubpixelScale) * 0x1p-17f);
            const VF slack = base + relative * hn::Max(hn::Abs(s0), hn::Abs(s1));
            const VF inv = hn::Set(df, 1.0f / float(kSubpixelScale));
            const VF first =
                hn::Max(hn::Set(df, float(first_centre)), hn::Ceil((s0 - slack) * inv));
            const VF last = hn::Min(hn::Set(df, float(last_centre)), hn::Floor((s1 + slack) * inv));
            return first > last;  // false for NaN
        };
        const auto none_x = centre_between(snapped(nx0, vc.half_width), snapped(nx1, vc.half_width),
                                           vc.half_width, vc.x0, vc.x0 + vc.width - 1);
        const auto none_y = centre_between(snapped(hn::Neg(ny1), vc.half_height),
                                           snapped(hn::Neg(ny0), vc.half_height), vc.half_height,
                                           vc.y0, vc.y0 + vc.height - 1);
        return hn::And(ahead, hn::Or(none_x, none_y));
    }
};

// The front end's live lanes, staged: what the rest of its work needs of
// them (the box and its tests are found again from the snapped corners), at
// most two vectors' worth, so that that work runs on full vectors.
struct StagedLanes {
    static constexpr std::size_t kRoom = 2 * HWY_MAX_BYTES / sizeof(float);
    alignas(64) std::int32_t index[kRoom], x[3][kRoom], y[3][kRoom], clip[kRoom];
    alignas(64) float e[3][kRoom], w[3][kRoom];
    std::size_t count = 0;

    // Drops the first `done` lanes (a vector's worth; fewer are left), one
    // vector per array.
    void shift(std::size_t done) {
        const auto move = [&](auto* a) {
            const hn::Rebind<std::remove_pointer_t<decltype(a)>, DF> d;
            hn::StoreU(hn::LoadU(d, a + done), d, a);
        };
        move(index);
        move(clip);
        for (int c = 0; c < 3; ++c) {
            move(x[c]);
            move(y[c]);
            move(e[c]);
            move(w[c]);
        }
        count -= done;
    }
};

// Front end: clip coordinates, route, and (for the fast route) projected and
// snapped corners, for every triangle of the set; with a framebuffer, the
// one-pixel triangles are drawn here and then, and not passed on. Its
// stages, in order:
//
//   cull_batches     whole batches, on their boxes (BatchTests)
//   transform        a vector of triangles: clip coordinates, outcodes and
//                    routes (outcode, route)
//   snap             their corners projected and snapped (project), and
//                    those whose box holds no pixel centre culled
//   stage            the lanes still live (often half or fewer: outside the
//                    view, or between pixel centres) staged, so that the
//                    rest runs on full vectors of them:
//   load_staged      their depth and pixel box
//   draw_one_pixel_triangles
//   set_up_small     edge functions and depth planes of the small ones
//   store_slots      binning: each triangle still live into the next slot,
//                    with its route (set up later, set up here, or clipped)
//                    and whether it is large (drawn first, nearest first:
//                    see draw_occluders)
//
// stage_triangles runs the stages up to staging on a vector of triangles,
// finish_staged the rest on a vector of staged ones, front_end_for both.
//
// kAffine: the view's last row is (0, 0, 0, 1), as an area sample's sheared
// orthographic view has it, and every corner is finite. Then w is 1 exactly
// at every corner ((0 x + 0 y) + 0 z + 1 rounds to 1), the divisions by it
// are identities, and they are left out.

// The view's constants, as vectors, for the front end's stages.
struct FrontEndConstants {
    VF m[4][4];  // ViewConstants::m
    VF half_width, half_height, guard_x, guard_y;
    VF half, scale, magic;  // 0.5, kSubpixelScale, kRoundMagic
    VI round_up;            // kSubpixelScale - 1
    VI offset_x, offset_y;  // the window's corner (ViewConstants)
    // The window's pixels, first and last column and row, in its own
    // coordinates (0 .. width - 1) and in the frame's (x0 .. x0 + width - 1).
    struct Bounds {
        VI first_column, last_column, first_row, last_row;
    } window, frame;
    VI iota;  // 0, 1, 2, ...
    // Whether a clip coordinate may overflow float or be NaN, which then
    // has to be tested for.
    bool check_finite;

    FrontEndConstants(const ViewConstants& vc, const ItemSet& items) {
        const DF df;
        const DI di;
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) m[r][c] = hn::Set(df, vc.m[r][c]);
        }
        half_width = hn::Set(df, vc.half_width);
        half_height = hn::Set(df, vc.half_height);
        guard_x = hn::Set(df, vc.guard_x);
        guard_y = hn::Set(df, vc.guard_y);
        half = hn::Set(df, 0.5f);
        scale = hn::Set(df, float(kSubpixelScale));
        magic = hn::Set(df, kRoundMagic);
        round_up = hn::Set(di, kSubpixelScale - 1);
        offset_x = hn::Set(di, vc.offset_x);
        offset_y = hn::Set(di, vc.offset_y);
        window = {hn::Zero(di), hn::Set(di, vc.width - 1), hn::Zero(di),
                  hn::Set(di, vc.height - 1)};
        frame = {hn::Set(di, vc.x0), hn::Set(di, vc.x0 + vc.width - 1), hn::Set(di, vc.y0),
                 hn::Set(di, vc.y0 + vc.height - 1)};
        iota = hn::Iota(di, 0);
        // A clip coordinate is at most its matrix row's entries times the
        // largest corner coordinate (1 for the last column), in magnitude,
        // plus rounding: when the set's coordinates are finite and that is
        // far below the float range, none can overflow or be NaN. (An
        // infinite coordinate times a zero entry is NaN, which no bound
        // catches: such a set is always tested.)
        double largest_clip = 0.0;
        for (int r = 0; r < 4; ++r) {
            double sum = std::abs(double(vc.m[r][3]));
            for (int col = 0; col < 3; ++col) {
                sum += std::abs(double(vc.m[r][col])) * double(items.max_magnitude());
            }
            largest_clip = std::max(largest_clip, sum);
        }
        check_finite = !std::isfinite(items.max_magnitude()) || !(largest_clip < 1e37);
    }
};

// Which batches of the group of Lanes() from `group` on may draw something
// (`seen`), and which of those lie wholly inside the view (`inside`), as
// bits. Batches whose box lies outside one of the view's planes, or
// projects between pixel centres, hold only triangles that would draw
// nothing: they are skipped, many at a time, before any of their corners
// is read.
struct VisibleBatches {
    std::uint64_t seen = 0, inside = 0;
};

HWY_INLINE VisibleBatches cull_batches(const BatchTests& tests, const ViewConstants& vc,
                                       const ItemSet& items, std::size_t group, bool check_finite,
                                       SoftStats& stats) {
    const DF df;
    const std::size_t batches = items.batch_count();
    const BatchTests::Boxes boxes = BatchTests::load(items, group);
    const auto valid = hn::FirstN(df, batches - group);
    const auto in_view = hn::AndNot(tests.outside(boxes), valid);
    const auto seen = hn::AndNot(tests.between_centres(vc, boxes), in_view);
    stats.culled_batches += std::min(hn::Lanes(df), batches - group) - hn::CountTrue(df, in_view);
    stats.empty_batches += hn::CountTrue(df, in_view) - hn::CountTrue(df, seen);
    VisibleBatches visible;
    hn::StoreMaskBits(df, seen, reinterpret_cast<std::uint8_t*>(&visible.seen));
    if (visible.seen == 0 || check_finite) return visible;
    // (Wholly inside only where no coordinate can overflow.)
    hn::StoreMaskBits(df, hn::And(seen, tests.inside(boxes)),
                      reinterpret_cast<std::uint8_t*>(&visible.inside));
    stats.inside_batches += std::size_t(std::popcount(visible.inside));
    return visible;
}

// A vector of triangles' corners in clip space, e in place of z (to_clip).
struct ClipCorners {
    VF x[3], y[3], e[3], w[3];
};

// Row r of the clip transform at (x, y, z), in to_clip's order.
HWY_INLINE VF clip_row(const FrontEndConstants& k, int r, VF x, VF y, VF z) {
    return ((k.m[r][0] * x + k.m[r][1] * y) + k.m[r][2] * z) + k.m[r][3];
}

// What route decides for a vector of triangles: culled, or to be clipped
// (meaningful where not culled); the other lanes are on the fast route.
struct Routes {
    MF culled, clip;
};

// The corners of the triangles from `base` on in clip space, and their
// routes; lanes `valid` are the set's. With kInside (their batch lies
// inside every plane of the view, and no coordinate can overflow) none is
// culled or clipped: the outcodes are not computed, and e is left for
// clip_e_row, which only vectors with a live lane need.
template <bool kAffine, bool kInside>
HWY_INLINE Routes transform(const FrontEndConstants& k, const ItemSet& items, std::size_t base,
                            MF valid, ClipCorners& clip) {
    const DF df;
    const VF zero = hn::Zero(df);
    // Bits of outcode, each set where every corner has it.
    auto all_left = valid, all_right = valid, all_bottom = valid, all_top = valid, all_near = valid,
         all_far = valid;
    auto to_clip = hn::FirstN(df, 0), not_finite = hn::FirstN(df, 0);
    for (int c = 0; c < 3; ++c) {
        const VF x = hn::LoadU(df, items.corner(c, 0) + base);
        const VF y = hn::LoadU(df, items.corner(c, 1) + base);
        const VF z = hn::LoadU(df, items.corner(c, 2) + base);
        clip.x[c] = clip_row(k, 0, x, y, z);
        clip.y[c] = clip_row(k, 1, x, y, z);
        clip.w[c] = kAffine ? hn::Set(df, 1.0f) : clip_row(k, 3, x, y, z);
        if constexpr (kInside) continue;
        clip.e[c] = clip_row(k, 2, x, y, z);
        const VF cx = clip.x[c], cy = clip.y[c], ce = clip.e[c], cw = clip.w[c];
        if (k.check_finite) {
            not_finite =
                hn::Or(not_finite, hn::Not(hn::And(hn::And(hn::IsFinite(cx), hn::IsFinite(cy)),
                                                   hn::And(hn::IsFinite(ce), hn::IsFinite(cw)))));
        }
        const VF neg_w = hn::Neg(cw);
        // Beyond the near plane, or at or behind the eye's plane (never so
        // for a well-formed view; see outcode); too near to be cut pixel by
        // pixel (see route).
        const auto behind_eye = hn::Not(cw > zero);
        const auto near = hn::Or(ce > cw, behind_eye);
        const auto too_near = hn::Or(ce * k.half > cw, behind_eye);
        all_left = hn::And(all_left, cx < neg_w);
        all_right = hn::And(all_right, cx > cw);
        all_bottom = hn::And(all_bottom, cy < neg_w);
        all_top = hn::And(all_top, cy > cw);
        all_near = hn::And(all_near, near);
        all_far = hn::And(all_far, ce < zero);
        // |x| > g is outcode's x > g || x < -g for every g, NaN included.
        const VF gx = kAffine ? k.guard_x : k.guard_x * cw;
        const VF gy = kAffine ? k.guard_y : k.guard_y * cw;
        const auto guard = hn::Or(hn::Abs(cx) > gx, hn::Abs(cy) > gy);
        to_clip = hn::Or(to_clip, hn::Or(too_near, guard));
    }
    if constexpr (kInside) return {hn::FirstN(df, 0), hn::FirstN(df, 0)};
    const auto culled = hn::Or(hn::Or(hn::Or(all_left, all_right), hn::Or(all_bottom, all_top)),
                               hn::Or(hn::Or(all_near, all_far), not_finite));
    return {culled, to_clip};
}

// The e row that transform<kAffine, true> left out.
HWY_INLINE void clip_e_row(const FrontEndConstants& k, const ItemSet& items, std::size_t base,
                           ClipCorners& clip) {
    const DF df;
    for (int c = 0; c < 3; ++c) {
        clip.e[c] = clip_row(k, 2, hn::LoadU(df, items.corner(c, 0) + base),
                             hn::LoadU(df, items.corner(c, 1) + base),
                             hn::LoadU(df, items.corner(c, 2) + base));
    }
}

// A vector of triangles' snapped corners (SnappedVertex's x and y).
struct SnappedCorners {
    VI x[3], y[3];
};

// round_even.
HWY_INLINE VF round_even(const FrontEndConstants& k, VF v) { return (v + k.magic) - k.magic; }

// project()'s positions, snapped, for the fast route (the other lanes give
// what they give), in the frame: stage() moves the live lanes' to the
// window, a few of the vectors this sees.
template <bool kAffine>
HWY_INLINE SnappedCorners snap(const FrontEndConstants& k, const ClipCorners& clip) {
    const DI di;
    SnappedCorners s;
    for (int c = 0; c < 3; ++c) {
        const VF nx = kAffine ? clip.x[c] : clip.x[c] / clip.w[c];
        const VF ny = kAffine ? clip.y[c] : clip.y[c] / clip.w[c];
        const VF wx = nx * k.half_width + k.half_width;
        const VF wy = hn::Neg(ny) * k.half_height + k.half_height;
        VF rx = round_even(k, (wx - k.half) * k.scale);
        VF ry = round_even(k, (wy - k.half) * k.scale);
#if HWY_TARGET == HWY_SCALAR || HWY_TARGET == HWY_EMU128
        // These targets convert with a C++ cast, which is undefined for NaN
        // (a corner in the eye's plane, whose lane is never live): 0 in its
        // place. (The x86 instructions define it.)
        rx = hn::IfThenElseZero(rx == rx, rx);
        ry = hn::IfThenElseZero(ry == ry, ry);
#endif
        s.x[c] = hn::ConvertTo(di, rx);
        s.y[c] = hn::ConvertTo(di, ry);
    }
    return s;
}

// The extremes of a vector of triangles' snapped corners.
struct CornerBounds {
    VI min_x, max_x, min_y, max_y;
};

HWY_INLINE CornerBounds corner_bounds(const VI (&x)[3], const VI (&y)[3]) {
    return {hn::Min(hn::Min(x[0], x[1]), x[2]), hn::Max(hn::Max(x[0], x[1]), x[2]),
            hn::Min(hn::Min(y[0], y[1]), y[2]), hn::Max(hn::Max(y[0], y[1]), y[2])};
}

// The pixel box of snapped corners' extremes, as box_holds_pixel_centre
// finds it: unclamped (ci0..cj1), and kept to the viewport (i0..j1).
struct PixelBox {
    VI ci0, ci1, cj0, cj1, i0, i1, j0, j1;
};

// `bounds`: the window's in the coordinates of b (FrontEndConstants).
HWY_INLINE PixelBox pixel_box(const FrontEndConstants& k, const FrontEndConstants::Bounds& bounds,
                              const CornerBounds& b) {
    PixelBox box;
    box.ci0 = hn::ShiftRight<kSubpixelBits>(b.min_x + k.round_up);
    box.ci1 = hn::ShiftRight<kSubpixelBits>(b.max_x);
    box.cj0 = hn::ShiftRight<kSubpixelBits>(b.min_y + k.round_up);
    box.cj1 = hn::ShiftRight<kSubpixelBits>(b.max_y);
    box.i0 = hn::Max(bounds.first_column, box.ci0);
    box.i1 = hn::Min(bounds.last_column, box.ci1);
    box.j0 = hn::Max(bounds.first_row, box.cj0);
    box.j1 = hn::Min(bounds.last_row, box.cj1);
    return box;
}

// The lanes `keep` of vectors moved to the front, in order, by a lane
// shuffle: a compressing store to memory is slow on some CPUs (AMD Zen 4),
// and Compress itself is slow where it is emulated (AVX2 builds a table
// each time), so the permutation is found once and applied to each vector.
// The lanes after the kept ones are lane 0's.
struct Compaction {
    std::size_t count;  // of lanes kept
    decltype(hn::IndicesFromVec(DI(), hn::Zero(DI()))) take_i;
    decltype(hn::IndicesFromVec(DF(), hn::Zero(DI()))) take_f;

    Compaction(MI keep, VI iota) : count(hn::CountTrue(DI(), keep)) {
        const VI order = hn::IfThenElseZero(hn::FirstN(DI(), count), hn::Compress(iota, keep));
        take_i = hn::IndicesFromVec(DI(), order);
        take_f = hn::IndicesFromVec(DF(), order);
    }
    [[nodiscard]] VI operator()(VI v) const { return hn::TableLookupLanes(v, take_i); }
    [[nodiscard]] VF operator()(VF v) const { return hn::TableLookupLanes(v, take_f); }
};

// Appends the lanes `live` of the triangles from `base` on to `staged`, in
// lane order (the set's), as whole vectors.
template <bool kAffine>
HWY_INLINE void stage(const FrontEndConstants& k, std::size_t base, MF live, MF clip,
                      const SnappedCorners& s, const ClipCorners& c, StagedLanes& staged) {
    const DF df;
    const DI di;
    const Compaction take(hn::RebindMask(di, live), k.iota);
    const std::size_t at = staged.count;
    hn::StoreU(take(hn::Set(di, std::int32_t(base)) + k.iota), di, staged.index + at);
    for (int corner = 0; corner < 3; ++corner) {
        hn::StoreU(take(s.x[corner] - k.offset_x), di, staged.x[corner] + at);
        hn::StoreU(take(s.y[corner] - k.offset_y), di, staged.y[corner] + at);
        hn::StoreU(take(c.e[corner]), df, staged.e[corner] + at);
        if constexpr (!kAffine) hn::StoreU(take(c.w[corner]), df, staged.w[corner] + at);
    }
    hn::StoreU(take(hn::VecFromMask(di, hn::RebindMask(di, clip))), di, staged.clip + at);
    staged.count += take.count;
}

// The triangles of one vector, from `base` on: transformed, culled and
// snapped, and those still live staged. kInside: see transform.
template <bool kAffine, bool kInside>
HWY_INLINE void stage_triangles(const FrontEndConstants& k, const ItemSet& items, std::size_t base,
                                StagedLanes& staged) {
    const DF df;
    const auto valid = hn::FirstN(df, items.size() - base);
    ClipCorners clip;
    const Routes routes = transform<kAffine, kInside>(k, items, base, valid, clip);
    // Views often see few of the triangles, and neighbours in a set tend to
    // be culled together.
    if (!kInside && hn::AllTrue(df, hn::Or(routes.culled, hn::Not(valid)))) return;
    // Fast-route triangles whose box holds no pixel centre of the viewport
    // go no further (setup_triangle would reject them too).
    const SnappedCorners snapped = snap<kAffine>(k, clip);
    const PixelBox box = pixel_box(k, k.frame, corner_bounds(snapped.x, snapped.y));
    const auto empty = hn::RebindMask(df, hn::Or(box.i0 > box.i1, box.j0 > box.j1));
    const auto live = hn::AndNot(hn::Or(routes.culled, hn::AndNot(routes.clip, empty)), valid);
    // Most small triangles of a large set cover no pixel centre: the rest of
    // the work is theirs alone.
    if (hn::AllFalse(df, live)) return;
    if constexpr (kInside) clip_e_row(k, items, base, clip);
    stage<kAffine>(k, base, live, routes.clip, snapped, clip, staged);
}

// A vector of staged triangles: what the stages after staging read and
// decide. The box and its tests are found again from the snapped corners
// (cheaper than staging them).
struct LiveVector {
    MI live;   // the lanes that go on
    MI clip;   // those of them on the clip route
    VI index;  // into the set
    VI x[3], y[3];
    VF d[3];  // reversed depths (SnappedVertex::d)
    CornerBounds bounds;
    PixelBox box;
};

// The first `count` staged lanes.
template <bool kAffine>
HWY_INLINE LiveVector load_staged(const FrontEndConstants& k, const StagedLanes& staged,
                                  std::size_t count) {
    const DF df;
    const DI di;
    LiveVector v;
    v.live = hn::FirstN(di, count);
    v.index = hn::LoadU(di, staged.index);
    v.clip = hn::And(v.live, hn::LoadU(di, staged.clip) < hn::Zero(di));
    for (int c = 0; c < 3; ++c) {
        v.x[c] = hn::LoadU(di, staged.x[c]);
        v.y[c] = hn::LoadU(di, staged.y[c]);
        const VF e = hn::LoadU(df, staged.e[c]);
        v.d[c] = kAffine ? e : e / hn::LoadU(df, staged.w[c]);
    }
    v.bounds = corner_bounds(v.x, v.y);
    v.box = pixel_box(k, k.window, v.bounds);
    return v;
}

// Draws the vector's one-pixel triangles and takes them out of v.live:
// those on the fast route with one pixel centre in the whole (unclamped)
// box. Every corner is then within 256 units of it, which
// draw_single_pixels relies on.
HWY_INLINE void draw_one_pixel_triangles(LiveVector& v, const ItemSet& items, Framebuffer& fb,
                                         SoftStats& stats) {
    const DI di;
    const auto single = hn::And(v.box.ci0 == v.box.ci1, v.box.cj0 == v.box.cj1);
    const auto drawn = hn::AndNot(v.clip, hn::And(v.live, single));
    if (hn::AllFalse(di, drawn)) return;
    draw_single_pixels(v.x, v.y, v.d, v.box.i0, v.box.j0, drawn, v.index, items.ids().data(), fb);
    stats.one_pixel += hn::CountTrue(di, drawn);
    v.live = hn::AndNot(drawn, v.live);
}

// The small triangles' set-up (lanes `small`), as FrontEndScratch keeps it
// for kSmall; the box is the vector's. The vectors are set only when some
// lane is small.
struct SmallSetups {
    MI small;
    VI f[3], step_x[3], step_y[3];
    VF d_origin, d_dx, d_dy;
};

// Set-up, here in SIMD, of the small fast-route triangles: a box within
// kSmallExtent subpixel units each way keeps every product of
// setup_triangle's edge arithmetic below 2^30, so int32 does it. Same
// orientation, box and edge functions, bit for bit: the small ones' corners
// in v are put in positive-area order, and those of zero area (which draw
// nothing, setup_triangle's answer) taken out of v.live.
HWY_INLINE void set_up_small(const FrontEndConstants& k, LiveVector& v, SmallSetups& out) {
    const DF df;
    const DI di;
    const VI zero = hn::Zero(di), one = hn::Set(di, 1);
    const VI small_limit = hn::Set(di, kSmallExtent + 1);
    out.small =
        hn::AndNot(v.clip, hn::And(v.live, hn::And(small_limit > v.bounds.max_x - v.bounds.min_x,
                                                   small_limit > v.bounds.max_y - v.bounds.min_y)));
    if (hn::AllFalse(di, out.small)) return;
    VI(&x)[3] = v.x;
    VI(&y)[3] = v.y;
    VF(&d)[3] = v.d;
    const VI area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    const auto flat = hn::And(out.small, area == zero);
    v.live = hn::AndNot(flat, v.live);
    out.small = hn::AndNot(flat, out.small);
    const auto flip = hn::And(out.small, area < zero);
    const auto flip_f = hn::RebindMask(df, flip);
    const VI x1 = x[1], y1 = y[1];
    const VF d1 = d[1];
    x[1] = hn::IfThenElse(flip, x[2], x1);
    x[2] = hn::IfThenElse(flip, x1, x[2]);
    y[1] = hn::IfThenElse(flip, y[2], y1);
    y[2] = hn::IfThenElse(flip, y1, y[2]);
    d[1] = hn::IfThenElse(flip_f, d[2], d1);
    d[2] = hn::IfThenElse(flip_f, d1, d[2]);
    const VI box_x = hn::ShiftLeft<kSubpixelBits>(v.box.i0);
    const VI box_y = hn::ShiftLeft<kSubpixelBits>(v.box.j0);
    for (int e = 0; e < 3; ++e) {
        const int b = e == 2 ? 0 : e + 1;
        const VI dx = x[b] - x[e];
        const VI dy = y[b] - y[e];
        const auto top_left = hn::Or(hn::And(dy == zero, dx > zero), dy < zero);
        // E at the box origin, 256 times F's real-valued form.
        const VI at_origin = dx * (box_y - y[e]) - dy * (box_x - x[e]);
        out.f[e] = hn::IfThenElse(top_left, hn::ShiftRight<kSubpixelBits>(at_origin),
                                  hn::ShiftRight<kSubpixelBits>(at_origin + k.round_up) - one);
        out.step_x[e] = hn::Neg(dy);
        out.step_y[e] = dx;
    }
    depth_planes(x, y, d, hn::And(out.small, v.live), out.d_origin, out.d_dx, out.d_dy);
}

// Binning: the vector's live lanes, compacted, into the next slots of
// `out`, with their route (set up later, set up here, or clipped) and
// whether they are large (more than kBlockedArea pixels in the box, or
// clipped), which render_simd draws first, nearest first.
HWY_INLINE void store_slots(const FrontEndConstants& k, const LiveVector& v, const SmallSetups& s,
                            FrontEndScratch& out) {
    const DF df;
    const DI di;
    const Compaction take(v.live, k.iota);
    const std::size_t slot = out.live_count;
    const auto put_i = [&](VI x, std::vector<std::int32_t>& to) {
        hn::StoreU(take(x), di, to.data() + slot);
    };
    const auto put_f = [&](VF x, std::vector<float>& to) {
        hn::StoreU(take(x), df, to.data() + slot);
    };
    put_i(v.index, out.index);
    for (int c = 0; c < 3; ++c) {
        put_i(v.x[c], out.x[c]);
        put_i(v.y[c], out.y[c]);
        put_f(v.d[c], out.d[c]);
    }
    const VF nearest = hn::Max(hn::Max(v.d[0], v.d[1]), v.d[2]);
    const auto clip_f = hn::RebindMask(df, v.clip);
    put_f(hn::IfThenElse(clip_f, hn::Set(df, 2.0f), nearest), out.nearest);
    const VI one = hn::Set(di, 1);
    const VI box_area = ((v.box.i1 - v.box.i0) + one) * ((v.box.j1 - v.box.j0) + one);
    put_i(hn::VecFromMask(di, hn::Or(v.clip, box_area > hn::Set(di, kBlockedArea))), out.large);
    put_i(hn::IfThenElse(v.clip, hn::Set(di, kClipped),
                         hn::IfThenElseZero(s.small, hn::Set(di, kSmall))),
          out.route);
    if (!hn::AllFalse(di, hn::And(s.small, v.live))) {
        put_i(v.box.i0, out.i0);
        put_i(v.box.i1, out.i1);
        put_i(v.box.j0, out.j0);
        put_i(v.box.j1, out.j1);
        for (int e = 0; e < 3; ++e) {
            put_i(s.f[e], out.f[e]);
            put_i(s.step_x[e], out.step_x[e]);
            put_i(s.step_y[e], out.step_y[e]);
        }
        put_f(s.d_origin, out.d_origin);
        put_f(s.d_dx, out.d_dx);
        put_f(s.d_dy, out.d_dy);
    }
    out.live_count += take.count;
}

// The stages after staging, on the first `count` staged lanes. With `fb`,
// the one-pixel triangles are drawn.
template <bool kAffine>
void finish_staged(const FrontEndConstants& k, const StagedLanes& staged, std::size_t count,
                   const ItemSet& items, Framebuffer* fb, FrontEndScratch& out) {
    const DI di;
    LiveVector v = load_staged<kAffine>(k, staged, count);
    if (fb != nullptr) draw_one_pixel_triangles(v, items, *fb, out.stats);
    if (hn::AllFalse(di, v.live)) return;
    SmallSetups small;
    set_up_small(k, v, small);
    if (hn::AllFalse(di, v.live)) return;
    store_slots(k, v, small, out);
}

template <bool kAffine>
void front_end_for(const ItemSet& items, const ViewConstants& vc, FrontEndScratch& out,
                   Framebuffer* fb) {
    const std::size_t lanes = hn::Lanes(DF());
    // Corner arrays are padded for this many lanes, no more.
    RC5D_CHECK_LE(lanes, ItemSet::kPadding);
    const std::size_t n = items.size();
    out.resize(n);
    out.live_count = 0;
    const FrontEndConstants k(vc, items);
    const BatchTests tests(vc, items.max_magnitude());
    StagedLanes staged;
    for (std::size_t group = 0; group < items.batch_count(); group += lanes) {
        const VisibleBatches visible =
            cull_batches(tests, vc, items, group, k.check_finite, out.stats);
        for (std::uint64_t bits = visible.seen; bits != 0; bits &= bits - 1) {
            const std::size_t batch = std::size_t(std::countr_zero(bits));
            const std::size_t first = (group + batch) * ItemSet::kBatch;
            const std::size_t last = std::min(n, first + ItemSet::kBatch);
            const bool wholly_inside = (visible.inside >> batch & 1) != 0;
            for (std::size_t base = first; base < last; base += lanes) {
                if (wholly_inside) {
                    stage_triangles<kAffine, true>(k, items, base, staged);
                } else {
                    stage_triangles<kAffine, false>(k, items, base, staged);
                }
                if (staged.count >= lanes) {
                    finish_staged<kAffine>(k, staged, lanes, items, fb, out);
                    staged.shift(lanes);
                }
            }
        }
    }
    if (staged.count > 0) finish_staged<kAffine>(k, staged, staged.count, items, fb, out);
}

void front_end(const ItemSet& items, const ViewConstants& vc, FrontEndScratch& out,
               Framebuffer* fb) {
    const bool affine = vc.m[3][0] == 0.0f && vc.m[3][1] == 0.0f && vc.m[3][2] == 0.0f &&
                        vc.m[3][3] == 1.0f && std::isfinite(items.max_magnitude());
    if (affine) {
        front_end_for<true>(items, vc, out, fb);
    } else {
        front_end_for<false>(items, vc, out, fb);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace rc5d::raster::detail
HWY_AFTER_NAMESPACE();

#endif  // RC5D_RASTER_DETAIL_SOFT_FRONT_END_INL_H_
