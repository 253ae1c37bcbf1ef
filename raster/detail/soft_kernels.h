// Internal to SoftRenderer: the dispatching entry point of the SIMD kernels
// and what they share with their caller.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raster/detail/soft_common.h"
#include "raster/soft_renderer.h"

namespace rc5d::raster::detail {

// How a live triangle goes on: set up from its snapped corners, already set
// up by the front end (small ones), or clipped first.
enum SlotRoute : std::int32_t { kSetUp = 0, kSmall = 1, kClipped = 2 };

// The front end's output: the triangles that go on (live), compacted, slot
// n for the n-th in set order. Culled triangles cost no stores, which
// matters when a view sees few of many triangles.
struct FrontEndScratch {
    std::vector<std::int32_t> index;  // slot -> index into the ItemSet
    // Snapped corners and depths (fast route; ignored for clip), in
    // positive-area order for small ones.
    std::vector<std::int32_t> x[3], y[3];
    std::vector<float> d[3];
    std::vector<std::int32_t> route;  // SlotRoute
    // For kSmall: the pixel box, the edge functions and the depth plane, as
    // setup_triangle would find them (it is not called for these).
    std::vector<std::int32_t> i0, i1, j0, j1;
    std::vector<std::int32_t> f[3], step_x[3], step_y[3];
    std::vector<float> d_origin, d_dx, d_dy;
    // Reversed depth of the nearest corner (2 for triangles to clip, which
    // reach the near plane), and whether the box is large (or the triangle
    // is clipped): large ones are drawn first, nearest first, so that they
    // hide what lies behind them from the coarse depth test.
    std::vector<float> nearest;
    std::vector<std::int32_t> large;
    std::size_t live_count = 0;
    std::vector<TriangleSetup> prepared;   // large ones, set up
    std::vector<std::uint64_t> occluders;  // sort key, index into prepared
    std::vector<std::int32_t> slot_of;     // index -> slot, or -1
    SoftStats stats;                       // of the last render

    // Room for n triangles; stores write whole vectors, so more.
    void resize(std::size_t n) {
        const std::size_t room = n + 64;
        index.resize(room);
        for (int c = 0; c < 3; ++c) {
            x[c].resize(room);
            y[c].resize(room);
            d[c].resize(room);
        }
        route.resize(room);
        for (auto* v : {&i0, &i1, &j0, &j1}) v->resize(room);
        for (int k = 0; k < 3; ++k) {
            f[k].resize(room);
            step_x[k].resize(room);
            step_y[k].resize(room);
        }
        for (auto* v : {&d_origin, &d_dx, &d_dy}) v->resize(room);
        nearest.resize(room);
        large.resize(room);
    }
};

// Renders with the best instruction set the CPU has (or the one forced),
// the triangles in `order` (indices into items) or, when it is empty, in
// items' order. The result does not depend on the order (tested).
void render_dispatch(const ItemSet& items, const ViewConstants& vc, Framebuffer& fb,
                     FrontEndScratch& scratch, std::span<const std::uint32_t> order = {});

// resolve() with vectors (the same result).
void resolve_dispatch(Framebuffer& fb, ItemBuffer& out);

struct SimdTarget {
    std::int64_t bits;
    std::string name;
};
// The instruction sets compiled in that this CPU runs, best first.
std::vector<SimdTarget> compiled_targets();
// Makes render_dispatch use `target` (one of compiled_targets()); 0 undoes it.
void force_target(std::int64_t target);

}  // namespace rc5d::raster::detail
