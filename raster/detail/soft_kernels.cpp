// SoftRenderer's SIMD kernels, compiled once per instruction set by
// Highway's foreach_target and chosen at run time. They compute exactly what
// the scalar reference in soft_common.cpp computes (the tests compare every
// pixel): the front end (soft_front_end-inl.h) transforms, culls and snaps
// many triangles at once, the rasteriser (soft_rasterize-inl.h) covers many
// pixels of a row at once. Here: the order of drawing, and the dispatch.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/detail/soft_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <algorithm>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include <hwy/highway.h>

#include "common/check.h"
#include "raster/detail/soft_common.h"
#include "raster/detail/soft_kernels.h"
// (Each per instruction set, as this file is.)
#include "raster/detail/soft_front_end-inl.h"
#include "raster/detail/soft_rasterize-inl.h"
#include "raster/detail/soft_simd-inl.h"

HWY_BEFORE_NAMESPACE();
namespace rc5d::raster::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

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
    // Where set_up_small placed the plane: at the pixel nearest corner 0.
    setup.di0 = nearest_centre(scratch.x[0][n]);
    setup.dj0 = nearest_centre(scratch.y[0][n]);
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
