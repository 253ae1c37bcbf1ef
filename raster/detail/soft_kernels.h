// Internal to SoftRenderer: the dispatching entry point of the SIMD kernels
// and what they share with their caller.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raster/detail/soft_common.h"

namespace rc5d::raster::detail {

// The front end's output, one entry per triangle (padded), and the
// triangles that go on, in order.
struct FrontEndScratch {
    std::vector<std::int32_t> x[3], y[3];
    std::vector<float> d[3];
    std::vector<std::int32_t> route;
    // Reversed depth of the nearest corner (2 for triangles to clip, which
    // reach the near plane), and whether the box is large: large ones are
    // drawn first, nearest first, so that they hide what lies behind them
    // from the coarse depth test.
    std::vector<float> nearest;
    std::vector<std::int32_t> large;
    std::vector<std::int32_t> live;
    std::size_t live_count = 0;
    std::vector<std::pair<float, std::int32_t>> occluders;

    void resize(std::size_t n) {
        for (int c = 0; c < 3; ++c) {
            x[c].resize(n);
            y[c].resize(n);
            d[c].resize(n);
        }
        route.resize(n);
        nearest.resize(n);
        large.resize(n);
        live.resize(n + 64);  // compressed stores may write a whole vector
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
