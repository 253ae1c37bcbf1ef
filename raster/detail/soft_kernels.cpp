// SoftRenderer's SIMD kernels, compiled once per instruction set by
// Highway's foreach_target and chosen at run time. They compute exactly what
// the scalar reference in soft_common.cpp computes (the tests compare every
// pixel): the front end transforms, culls and snaps many triangles at once,
// the rasteriser covers many pixels of a row at once.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/detail/soft_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "raster/detail/soft_common.h"
#include "raster/detail/soft_kernels.h"
#include "scene/check.h"

HWY_BEFORE_NAMESPACE();
namespace rc5d::raster::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

// Front end: clip coordinates, route, and (for the fast route) projected and
// snapped corners, for every triangle of the set.
void front_end(const ItemSet& items, const ViewConstants& vc, FrontEndScratch& out) {
    const DF df;
    const DI di;
    const std::size_t lanes = hn::Lanes(df);
    const std::size_t n = items.size();
    const std::size_t padded = (n + ItemSet::kPadding - 1) / ItemSet::kPadding * ItemSet::kPadding;
    out.resize(padded);

    VF m[4][4];
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) m[r][c] = hn::Set(df, vc.m[r][c]);
    }
    const VF half_w = hn::Set(df, vc.half_width), half_h = hn::Set(df, vc.half_height);
    const VF guard_x = hn::Set(df, vc.guard_x), guard_y = hn::Set(df, vc.guard_y);
    const VF half = hn::Set(df, 0.5f), scale = hn::Set(df, float(kSubpixelScale));
    const VF magic = hn::Set(df, kRoundMagic);
    const VF zero = hn::Zero(df);

    for (std::size_t base = 0; base < n; base += lanes) {
        auto all_left = hn::FirstN(df, n - base), all_right = all_left, all_bottom = all_left,
             all_top = all_left, all_near = all_left, all_far = all_left;
        auto clip = hn::FirstN(df, 0);  // none yet
        const auto valid = hn::FirstN(df, n - base);
        for (int c = 0; c < 3; ++c) {
            const VF x = hn::LoadU(df, items.corner(c, 0) + base);
            const VF y = hn::LoadU(df, items.corner(c, 1) + base);
            const VF z = hn::LoadU(df, items.corner(c, 2) + base);
            VF clip_coord[4];
            for (int r = 0; r < 4; ++r) {
                const VF p = hn::Mul(m[r][0], x);
                const VF q = hn::Mul(m[r][1], y);
                const VF s = hn::Mul(m[r][2], z);
                clip_coord[r] = hn::Add(hn::Add(hn::Add(p, q), s), m[r][3]);
            }
            const VF cx = clip_coord[0], cy = clip_coord[1], ce = clip_coord[2], cw = clip_coord[3];
            const VF neg_w = hn::Neg(cw);
            const auto near = hn::Gt(ce, cw);
            all_left = hn::And(all_left, hn::Lt(cx, neg_w));
            all_right = hn::And(all_right, hn::Gt(cx, cw));
            all_bottom = hn::And(all_bottom, hn::Lt(cy, neg_w));
            all_top = hn::And(all_top, hn::Gt(cy, cw));
            all_near = hn::And(all_near, near);
            all_far = hn::And(all_far, hn::Lt(ce, zero));
            const VF gx = hn::Mul(guard_x, cw), gy = hn::Mul(guard_y, cw);
            const auto guard = hn::Or(hn::Or(hn::Gt(cx, gx), hn::Lt(cx, hn::Neg(gx))),
                                      hn::Or(hn::Gt(cy, gy), hn::Lt(cy, hn::Neg(gy))));
            clip = hn::Or(clip, hn::Or(near, guard));

            // Projection for the fast route (other lanes are ignored).
            const VF nx = hn::Div(cx, cw), ny = hn::Div(cy, cw), depth = hn::Div(ce, cw);
            const VF wx = hn::Add(hn::Mul(nx, half_w), half_w);
            const VF wy = hn::Add(hn::Mul(hn::Neg(ny), half_h), half_h);
            const VF sx = hn::Mul(hn::Sub(wx, half), scale);
            const VF sy = hn::Mul(hn::Sub(wy, half), scale);
            const VF rx = hn::Sub(hn::Add(sx, magic), magic);
            const VF ry = hn::Sub(hn::Add(sy, magic), magic);
            hn::StoreU(hn::ConvertTo(di, rx), di, out.x[c].data() + base);
            hn::StoreU(hn::ConvertTo(di, ry), di, out.y[c].data() + base);
            hn::StoreU(depth, df, out.d[c].data() + base);
        }
        const auto culled = hn::Or(hn::Or(hn::Or(all_left, all_right), hn::Or(all_bottom, all_top)),
                                   hn::Or(all_near, all_far));
        const auto live = hn::AndNot(culled, valid);
        const VI route_clip = hn::Set(di, static_cast<std::int32_t>(Route::kClip));
        const VI route_fast = hn::Set(di, static_cast<std::int32_t>(Route::kFast));
        const VI routes =
            hn::IfThenElseZero(hn::RebindMask(di, live),
                               hn::IfThenElse(hn::RebindMask(di, clip), route_clip, route_fast));
        hn::StoreU(routes, di, out.route.data() + base);
    }
}

// Covers the pixels of one triangle whose edge functions fit in 32 bits,
// a row at a time, Lanes() pixels at once. Integer arithmetic wraps, so an
// intermediate that overflows still yields the exact in-range result.
void rasterize_rows(const TriangleSetup& t, Framebuffer& fb) {
    const DF df;
    const DI di;
    const auto lanes = static_cast<int>(hn::Lanes(di));
    const VI iota = hn::Iota(di, 0);
    const VI zero = hn::Zero(di);
    const VF zero_f = hn::Zero(df), one_f = hn::Set(df, 1.0f);
    const VI local = hn::Set(di, t.local);
    const VI last = hn::Set(di, t.i1 - t.i0);
    const VF d_origin = hn::Set(df, t.d_origin), d_dx = hn::Set(df, t.d_dx);
    VI step_x[3];
    for (int k = 0; k < 3; ++k) step_x[k] = hn::Set(di, static_cast<std::int32_t>(t.step_x[k]));

    for (int j = t.j0; j <= t.j1; ++j) {
        const int dj = j - t.j0;
        VI row_f[3];
        for (int k = 0; k < 3; ++k) {
            row_f[k] = hn::Set(di, static_cast<std::int32_t>(t.f[k] + t.step_y[k] * dj));
        }
        const VF dy = hn::Set(df, t.d_dy * float(dj));
        const std::size_t row = std::size_t(j) * std::size_t(fb.width);
        for (int i = t.i0; i <= t.i1; i += lanes) {
            const VI di_v = hn::Add(hn::Set(di, i - t.i0), iota);
            const VI f0 = hn::Add(row_f[0], hn::Mul(di_v, step_x[0]));
            const VI f1 = hn::Add(row_f[1], hn::Mul(di_v, step_x[1]));
            const VI f2 = hn::Add(row_f[2], hn::Mul(di_v, step_x[2]));
            // All three >= 0 exactly when their bitwise or is; and in the box.
            // (Highway 1.0 has no integer >= or <=.)
            const auto inside =
                hn::Not(hn::Or(hn::Lt(hn::Or(hn::Or(f0, f1), f2), zero), hn::Gt(di_v, last)));
            if (hn::AllFalse(di, inside)) continue;
            const VF dx = hn::Mul(d_dx, hn::ConvertTo(df, di_v));
            VF d = hn::Add(hn::Add(d_origin, dx), dy);
            const auto ok = hn::And(inside, hn::RebindMask(di, hn::Ge(d, zero_f)));
            d = hn::Add(hn::IfThenElse(hn::Lt(d, one_f), d, one_f), zero_f);
            std::int32_t* depth = fb.depth_bits.data() + row + std::size_t(i);
            std::int32_t* owner = fb.local.data() + row + std::size_t(i);
            const VI d_bits = hn::BitCast(di, d);
            const VI old_d = hn::LoadU(di, depth);
            const VI old_owner = hn::LoadU(di, owner);
            const auto nearer = hn::Or(hn::Gt(d_bits, old_d),
                                       hn::And(hn::Eq(d_bits, old_d), hn::Lt(local, old_owner)));
            const auto win = hn::And(ok, nearer);
            hn::BlendedStore(d_bits, win, di, depth);
            hn::BlendedStore(local, win, di, owner);
        }
    }
}

void render_simd(const ItemSet& items, const ViewConstants& vc, Framebuffer& fb,
                 FrontEndScratch& scratch, std::span<const std::uint32_t> order) {
    front_end(items, vc, scratch);
    auto draw = [&](const TriangleSetup& setup) {
        if (setup.fits_int32) {
            rasterize_rows(setup, fb);
        } else {
            rasterize_scalar(setup, fb);
        }
    };
    for (std::size_t n = 0; n < items.size(); ++n) {
        const std::size_t k = order.empty() ? n : order[n];
        const auto route = static_cast<Route>(scratch.route[k]);
        if (route == Route::kCulled) continue;
        const auto local = static_cast<std::int32_t>(k);
        if (route == Route::kFast) {
            const SnappedVertex snapped[3] = {{scratch.x[0][k], scratch.y[0][k], scratch.d[0][k]},
                                              {scratch.x[1][k], scratch.y[1][k], scratch.d[1][k]},
                                              {scratch.x[2][k], scratch.y[2][k], scratch.d[2][k]}};
            TriangleSetup setup;
            if (setup_triangle(snapped, vc.width, vc.height, local, setup)) draw(setup);
        } else {
            ClipVertex corners[3];
            for (int c = 0; c < 3; ++c) {
                corners[c] = to_clip(vc, items.corner(c, 0)[k], items.corner(c, 1)[k],
                                     items.corner(c, 2)[k]);
            }
            clip_and_draw(vc, corners, local, draw);
        }
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace rc5d::raster::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rc5d::raster::detail {

HWY_EXPORT(render_simd);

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
