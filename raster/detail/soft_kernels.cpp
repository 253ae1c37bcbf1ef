// SoftRenderer's SIMD kernels, compiled once per instruction set by
// Highway's foreach_target and chosen at run time. They compute exactly what
// the scalar reference in soft_common.cpp computes (the tests compare every
// pixel): the front end transforms, culls and snaps many triangles at once,
// the rasteriser covers many pixels of a row at once.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/detail/soft_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>

#include <hwy/highway.h>

#include "raster/detail/soft_common.h"
#include "raster/detail/soft_kernels.h"
#include "common/check.h"

HWY_BEFORE_NAMESPACE();
namespace rc5d::raster::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Fast-route triangles whose snapped corners span at most this many
// subpixel units (64 pixels) each way are set up in the front end.
constexpr std::int32_t kSmallExtent = 1 << 14;

// Boxes larger than this many pixels are drawn block by block.
constexpr int kBlockedArea = 2 * Framebuffer::kBlock * Framebuffer::kBlock;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

// setup_depth's plane (d_origin, d_dx, d_dy) for the lanes `needed` of
// corners x, y, d (oriented for positive area) and box origin i0, j0: the
// same double operations in the same order, a half vector at a time (each
// half only if it holds a needed lane), so the same bits. The other lanes
// give what they give.
template <typename Mask>
void depth_planes(const VI (&x)[3], const VI (&y)[3], const VF (&d)[3], VI i0, VI j0, Mask needed,
                  VF& origin, VF& step_x, VF& step_y) {
    const DF df;
#if HWY_TARGET == HWY_SCALAR
    // One lane: the scalar code itself.
    (void)needed;
    const SnappedVertex v[3] = {{hn::GetLane(x[0]), hn::GetLane(y[0]), hn::GetLane(d[0])},
                                {hn::GetLane(x[1]), hn::GetLane(y[1]), hn::GetLane(d[1])},
                                {hn::GetLane(x[2]), hn::GetLane(y[2]), hn::GetLane(d[2])}};
    TriangleSetup t{};
    t.i0 = hn::GetLane(i0);
    t.j0 = hn::GetLane(j0);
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
    depth_planes(ax, ay, rd, i0, j0, inside, origin, step_x, step_y);
    constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(float);
    alignas(64) std::int32_t pi[kMax], pj[kMax], mask[kMax], pk[kMax];
    alignas(64) float ld[3][kMax], po[kMax], px[kMax], py[kMax];
    for (int k = 0; k < 3; ++k) hn::Store(rd[k], df, ld[k]);
    hn::Store(origin, df, po);
    hn::Store(step_x, df, px);
    hn::Store(step_y, df, py);
    hn::Store(i0, di, pi);
    hn::Store(j0, di, pj);
    hn::Store(hn::VecFromMask(di, inside), di, mask);
    hn::Store(index, di, pk);
    for (std::size_t lane = 0; lane < hn::Lanes(di); ++lane) {
        if (mask[lane] == 0) continue;
        TriangleSetup t{};
        t.i0 = t.i1 = pi[lane];
        t.j0 = t.j1 = pj[lane];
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
        // Snapped-position bounds as project() forms them (rows run down, so
        // y swaps its ends), in 1/256 pixel.
        const VF half = hn::Set(df, 0.5f), scale = hn::Set(df, float(kSubpixelScale));
        const auto snapped = [&](VF ndc, float half_size) {
            const VF h = hn::Set(df, half_size);
            return ((ndc * h + h) - half) * scale;
        };
        const auto centre_between = [&](VF s0, VF s1, float half_size, int size) {
            // 1/16 pixel plus 2^-17 of the positions' size: far above the
            // rounding of either computation.
            const VF relative = hn::Set(df, 0x1p-17f);
            const VF base = hn::Set(df, 16.0f + half_size * float(kSubpixelScale) * 0x1p-17f);
            const VF slack = base + relative * hn::Max(hn::Abs(s0), hn::Abs(s1));
            const VF inv = hn::Set(df, 1.0f / float(kSubpixelScale));
            const VF first = hn::Max(zero, hn::Ceil((s0 - slack) * inv));
            const VF last = hn::Min(hn::Set(df, float(size - 1)), hn::Floor((s1 + slack) * inv));
            return first > last;  // false for NaN
        };
        const auto none_x = centre_between(snapped(nx0, vc.half_width), snapped(nx1, vc.half_width),
                                           vc.half_width, vc.width);
        const auto none_y =
            centre_between(snapped(hn::Neg(ny1), vc.half_height),
                           snapped(hn::Neg(ny0), vc.half_height), vc.half_height, vc.height);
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
//                    and whether it is large (drawn block by block, first)
//
// kAffine: the view's last row is (0, 0, 0, 1), as an area sample's sheared
// orthographic view has it, and every corner is finite. Then w is 1 exactly
// at every corner ((0 x + 0 y) + 0 z + 1 rounds to 1), the divisions by it
// are identities, and they are left out.

using MF = hn::Mask<DF>;
using MI = hn::Mask<DI>;

// The view's constants, as vectors, for the front end's stages.
struct FrontEndConstants {
    VF m[4][4];  // ViewConstants::m
    VF half_width, half_height, guard_x, guard_y;
    VF half, scale, magic;     // 0.5, kSubpixelScale, kRoundMagic
    VI round_up;               // kSubpixelScale - 1
    VI last_column, last_row;  // of the viewport
    VI iota;                   // 0, 1, 2, ...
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
        last_column = hn::Set(di, vc.width - 1);
        last_row = hn::Set(di, vc.height - 1);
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

// project()'s window positions, snapped, for the fast route (the other
// lanes give what they give).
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

HWY_INLINE PixelBox pixel_box(const FrontEndConstants& k, const CornerBounds& b) {
    const VI zero = hn::Zero(DI());
    PixelBox box;
    box.ci0 = hn::ShiftRight<kSubpixelBits>(b.min_x + k.round_up);
    box.ci1 = hn::ShiftRight<kSubpixelBits>(b.max_x);
    box.cj0 = hn::ShiftRight<kSubpixelBits>(b.min_y + k.round_up);
    box.cj1 = hn::ShiftRight<kSubpixelBits>(b.max_y);
    box.i0 = hn::Max(zero, box.ci0);
    box.i1 = hn::Min(k.last_column, box.ci1);
    box.j0 = hn::Max(zero, box.cj0);
    box.j1 = hn::Min(k.last_row, box.cj1);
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
        hn::StoreU(take(s.x[corner]), di, staged.x[corner] + at);
        hn::StoreU(take(s.y[corner]), di, staged.y[corner] + at);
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
    const PixelBox box = pixel_box(k, corner_bounds(snapped.x, snapped.y));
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
    v.box = pixel_box(k, v.bounds);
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
    depth_planes(x, y, d, v.box.i0, v.box.j0, hn::And(out.small, v.live), out.d_origin, out.d_dx,
                 out.d_dy);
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
        const VI di_v = offset + hn::Set(di, xa - t.i0);
        const VF column_depth = c.d_origin + c.d_dx * hn::ConvertTo(df, di_v);
        VI edge[3];
        for (int k = 0; k < kEdges; ++k) {
            edge[k] = hn::Set(di, static_cast<std::int32_t>(base[edges[k]])) + offset * step_x[k];
        }
        const std::size_t first = std::size_t(y0) * width + std::size_t(xa + column);
        std::int32_t* depth = fb.depth_bits.data() + first;
        std::int32_t* owner = fb.id_data() + first;
        // The row's depth part d_dy * float(j - j0), the row number kept as
        // an exact float.
        VF row = hn::Set(df, float(y0 - t.j0));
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
    const VF column_depth = c.d_origin + c.d_dx * hn::ConvertTo(df, column);
    const VF d_dy = hn::Set(df, t.d_dy), rows_step = hn::Set(df, float(kNarrowRows));
    VF row_number = hn::ConvertTo(df, row);  // j - j0, exact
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
    const float margin = (std::abs(t.d_origin) + std::abs(t.d_dx) * float(t.i1 - t.i0) +
                          std::abs(t.d_dy) * float(t.j1 - t.j0)) *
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
        const float dy_hi = t.d_dy * float(high_y - t.j0);
        const float dy_lo = t.d_dy * float(y0 + y1 - high_y - t.j0);
        const auto next_block = [&] {
            for (int k = 0; k < 3; ++k) at_xa[k] += t.step_x[k] * kB;
        };
        for (int bx = first_bx; bx <= last_x / kB; ++bx, next_block()) {
            const int xa = bx * kB;
            const int x0 = std::max(xa, t.i0), x1 = std::min(xa + kB - 1, t.i1);
            const int high_x = t.d_dx > 0.0f ? x1 : x0;
            // plane_depth's operations, in its order.
            const float d_hi = (t.d_origin + t.d_dx * float(high_x - t.i0)) + dy_hi;
            const float d_lo = (t.d_origin + t.d_dx * float(x0 + x1 - high_x - t.i0)) + dy_lo;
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

// The drawing after the front end, in stages: set-up (set_up_slot, or
// clip_slot's pieces), the depth tests before it (draw_fast_slot), and the
// order of drawing (draw_in_order, or draw_occluders then the rest).

// Draws a set-up triangle: row by row when its box is small and its edge
// functions fit in 32 bits, else block by block.
HWY_INLINE void draw_set_up(const TriangleSetup& setup, Framebuffer& fb, SoftStats& stats) {
    ++stats.set_up;
    if (setup.fits_int32 && (setup.i1 - setup.i0 + 1) * (setup.j1 - setup.j0 + 1) <= kBlockedArea) {
        rasterize_rows(setup, fb);
    } else {
        rasterize_blocks(setup, fb, stats);
    }
}

// Slot n's snapped corners (fast route).
HWY_INLINE void slot_corners(const FrontEndScratch& scratch, std::size_t n, SnappedVertex (&v)[3]) {
    for (int c = 0; c < 3; ++c) v[c] = {scratch.x[c][n], scratch.y[c][n], scratch.d[c][n]};
}

HWY_INLINE std::int32_t slot_id(const ItemSet& items, const FrontEndScratch& scratch,
                                std::size_t n) {
    return static_cast<std::int32_t>(items.ids()[std::size_t(scratch.index[n])]);
}

// Sets up fast-route slot n; false when it covers no pixel centre. The
// front end set up a small one: of its corners, only their depths are
// read. Another one's are read here unless `corners` has them.
HWY_INLINE bool set_up_slot(const ItemSet& items, const ViewConstants& vc,
                            const FrontEndScratch& scratch, std::size_t n, TriangleSetup& setup,
                            const SnappedVertex* corners = nullptr) {
    const std::int32_t id = slot_id(items, scratch, n);
    if (scratch.route[n] != kSmall) {
        SnappedVertex snapped[3];
        if (corners != nullptr) {
            std::copy(corners, corners + 3, snapped);
        } else {
            slot_corners(scratch, n, snapped);
        }
        return setup_triangle(snapped, vc.width, vc.height, id, setup);
    }
    setup.i0 = scratch.i0[n];
    setup.i1 = scratch.i1[n];
    setup.j0 = scratch.j0[n];
    setup.j1 = scratch.j1[n];
    for (int e = 0; e < 3; ++e) {
        setup.f[e] = scratch.f[e][n];
        setup.step_x[e] = scratch.step_x[e][n];
        setup.step_y[e] = scratch.step_y[e][n];
    }
    setup.fits_int32 = true;
    setup.d_origin = scratch.d_origin[n];
    setup.d_dx = scratch.d_dx[n];
    setup.d_dy = scratch.d_dy[n];
    const float d0 = scratch.d[0][n], d1 = scratch.d[1][n], d2 = scratch.d[2][n];
    setup.d_min = std::min({d0, d1, d2});
    setup.d_max = std::max({d0, d1, d2});
    setup.id = id;
    return true;
}

// Clips slot n (clip route), from the set's corners, and hands each set-up
// piece to `use`.
template <typename Use>
void clip_slot(const ItemSet& items, const ViewConstants& vc, FrontEndScratch& scratch,
               std::size_t n, Use&& use) {
    const auto k = std::size_t(scratch.index[n]);
    ClipVertex corners[3];
    for (int c = 0; c < 3; ++c) {
        corners[c] =
            to_clip(vc, items.corner(c, 0)[k], items.corner(c, 1)[k], items.corner(c, 2)[k]);
    }
    ++scratch.stats.clipped;
    clip_and_draw(vc, corners, static_cast<std::int32_t>(items.ids()[k]), use);
}

// Draws fast-route slot n, unless the depth already drawn hides it (tested
// before set-up, on the box and the nearest corner).
HWY_INLINE void draw_fast_slot(const ItemSet& items, const ViewConstants& vc,
                               FrontEndScratch& scratch, std::size_t n, Framebuffer& fb) {
    // (The front end found the box of a small one.)
    const bool small = scratch.route[n] == kSmall;
    SnappedVertex snapped[3];
    if (!small) slot_corners(scratch, n, snapped);
    const bool hidden = small ? hidden_before_setup(fb, scratch.i0[n], scratch.i1[n], scratch.j0[n],
                                                    scratch.j1[n], scratch.nearest[n])
                              : hidden_before_setup(fb, snapped, scratch.nearest[n]);
    if (hidden) {
        ++scratch.stats.hidden;
        return;
    }
    TriangleSetup setup;
    if (set_up_slot(items, vc, scratch, n, setup, small ? nullptr : snapped)) {
        draw_set_up(setup, fb, scratch.stats);
    }
}

// Every live triangle in the order given (indices into items).
HWY_INLINE void draw_in_order(const ItemSet& items, const ViewConstants& vc,
                              FrontEndScratch& scratch, std::span<const std::uint32_t> order,
                              Framebuffer& fb) {
    RC5D_CHECK_EQ(order.size(), items.size());
    scratch.slot_of.assign(items.size(), -1);
    for (std::size_t n = 0; n < scratch.live_count; ++n) {
        scratch.slot_of[std::size_t(scratch.index[n])] = static_cast<std::int32_t>(n);
    }
    const auto draw = [&](const TriangleSetup& setup) { draw_set_up(setup, fb, scratch.stats); };
    for (const std::uint32_t k : order) {
        const std::int32_t slot = scratch.slot_of[k];
        if (slot < 0) continue;
        if (scratch.route[std::size_t(slot)] == kClipped) {
            clip_slot(items, vc, scratch, std::size_t(slot), draw);
        } else {
            draw_fast_slot(items, vc, scratch, std::size_t(slot), fb);
        }
    }
}

// The large triangles and the pieces of clipped ones, set up, with the keys
// that order them nearest first: by their depth at their box's centre (a
// clipped piece reaches the near plane, so its nearest corner says little).
struct Occluders {
    std::vector<TriangleSetup>& prepared;
    std::vector<std::uint64_t>& keys;  // sort key, index into prepared

    // Sort keys: the depth's bits turned so that nearer sorts first (the
    // usual order-preserving map of float bits to unsigned ones, inverted),
    // then the index. Integer keys sort faster than pairs under a predicate.
    void operator()(const TriangleSetup& setup) const {
        const auto bits = std::bit_cast<std::uint32_t>(centre_depth(setup));
        const std::uint32_t nearer_first = (bits & 0x80000000u) != 0 ? bits : ~bits & 0x7FFFFFFFu;
        keys.push_back(std::uint64_t{nearer_first} << 32 | prepared.size());
        prepared.push_back(setup);
    }
};

// The occluders set up and drawn nearest first, to seed the coarse depth.
HWY_INLINE void draw_occluders(const ItemSet& items, const ViewConstants& vc,
                               FrontEndScratch& scratch, Framebuffer& fb) {
    Occluders keep{scratch.prepared, scratch.occluders};
    keep.prepared.clear();
    keep.keys.clear();
    for (std::size_t n = 0; n < scratch.live_count; ++n) {
        if (scratch.large[n] == 0) continue;
        if (scratch.route[n] == kClipped) {
            clip_slot(items, vc, scratch, n, keep);
        } else {
            TriangleSetup setup;
            if (set_up_slot(items, vc, scratch, n, setup)) keep(setup);
        }
    }
    // Distinct keys, so the drawing order does not depend on the sort either.
    std::sort(keep.keys.begin(), keep.keys.end());
    for (const std::uint64_t key : keep.keys) {
        const TriangleSetup& setup = keep.prepared[std::size_t(key & 0xFFFFFFFFu)];
        if (hidden_by_coarse(fb, setup.i0, setup.i1, setup.j0, setup.j1, setup.d_max)) {
            ++scratch.stats.hidden;
        } else {
            draw_set_up(setup, fb, scratch.stats);
        }
    }
}

void render_simd(const ItemSet& items, const ViewConstants& vc, Framebuffer& fb,
                 FrontEndScratch& scratch, std::span<const std::uint32_t> order) {
    // The one-pixel path draws in batch order, so an explicit order (a test
    // of order independence) sends every triangle down the general path.
    front_end(items, vc, scratch, order.empty() ? &fb : nullptr);
    if (!order.empty()) {
        draw_in_order(items, vc, scratch, order, fb);
        return;
    }
    // Occluders first, then the rest, in set order.
    draw_occluders(items, vc, scratch, fb);
    for (std::size_t n = 0; n < scratch.live_count; ++n) {
        if (scratch.large[n] == 0) draw_fast_slot(items, vc, scratch, n, fb);
    }
}

void resolve_simd(Framebuffer& fb, ItemBuffer& out) {
    const DF df;
    const DI di;
    const std::size_t lanes = hn::Lanes(df);
    out.width = fb.width;
    out.height = fb.height;
    const std::size_t pixels = std::size_t(fb.width) * std::size_t(fb.height);
    if (out.with_depth) {
        out.depth.resize(pixels + lanes);  // whole vectors; trimmed below
        const VI empty = hn::Set(di, Framebuffer::kEmptyId);
        const VF one = hn::Set(df, 1.0f);
        for (std::size_t p = 0; p < pixels; p += lanes) {
            const VI ids = hn::LoadU(di, fb.id_data() + p);
            const VF d = hn::BitCast(df, hn::LoadU(di, fb.depth_bits.data() + p));
            const auto is_empty = hn::RebindMask(df, ids == empty);
            hn::StoreU(hn::IfThenElse(is_empty, one, one - d), df, out.depth.data() + p);
        }
        out.depth.resize(pixels);
    } else {
        out.depth.clear();
    }
    fb.hand_ids_to(out);
}

}  // namespace HWY_NAMESPACE
}  // namespace rc5d::raster::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rc5d::raster::detail {

HWY_EXPORT(render_simd);
HWY_EXPORT(resolve_simd);

void resolve_dispatch(Framebuffer& fb, ItemBuffer& out) {
    HWY_DYNAMIC_DISPATCH(resolve_simd)(fb, out);
}

void render_dispatch(const ItemSet& items, const ViewConstants& vc, Framebuffer& fb,
                     FrontEndScratch& scratch, std::span<const std::uint32_t> order) {
    HWY_DYNAMIC_DISPATCH(render_simd)(items, vc, fb, scratch, order);
}

std::vector<SimdTarget> compiled_targets() {
    std::vector<SimdTarget> targets;
    for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
        targets.push_back({t, hwy::TargetName(t)});
    }
    return targets;
}

void force_target(std::int64_t target) { hwy::SetSupportedTargetsForTest(target); }

}  // namespace rc5d::raster::detail
#endif
