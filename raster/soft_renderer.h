// SoftRenderer: our deterministic z-buffer item-buffer rasteriser.
//
// Vertices are transformed in float, clipped against the near plane (and a
// guard band, for huge triangles), snapped to 8 subpixel bits as llvmpipe
// does it (minus the half-pixel offset, times 256, round to nearest even),
// and covered with exact integer edge functions and the top-left fill rule,
// at pixel centres. Depth is the plane through the snapped corners, kept
// reversed (1 - window depth, with its own matrix row) so that floats resolve
// it as finely far away as near by; nearer wins and on equal depth the
// smaller id, so the picture does not depend on the order triangles are
// drawn in. SIMD (Highway, chosen at run time) over
// triangles in the front end and over pixels in the rasteriser; every
// compiled instruction set and the scalar reference give the same bits.
//
// One render runs on the calling thread; render() keeps no state between
// calls but its scratch memory, so use one SoftRenderer per thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "raster/renderer.h"

namespace rc5d::raster {

// What the last render did with its triangles, for measurements and tests.
// Counted by the SIMD path; the scalar reference path sets only `triangles`.
struct SoftStats {
    std::size_t triangles = 0;       // in the set
    std::size_t culled_batches = 0;  // ItemSet batches outside a plane of the view
    std::size_t empty_batches = 0;   // the others whose box projects between pixel centres
    std::size_t inside_batches = 0;  // the rest wholly inside the view: no outcode tests
    std::size_t one_pixel = 0;       // drawn by the front end's one-pixel path
    std::size_t set_up = 0;          // set up and rasterised (clipped pieces counted once each)
    std::size_t clipped = 0;         // clipped: a corner too near, or outside the guard band
    std::size_t hidden = 0;          // dropped before drawing: behind the coarse depth or,
                                     // small ones in small views, every pixel of their box
    std::size_t hidden_blocks = 0;   // blocks of large triangles skipped on coarse depth
                                     // (before their edges are tested), or wholly nearer
                                     // than the near plane
};

struct SoftConfig {
    // false: the plain scalar reference path (slow; the SIMD kernels'
    // specification, which the tests compare them against).
    bool simd = true;
};

class SoftRenderer final : public Renderer {
public:
    explicit SoftRenderer(const SoftConfig& config = {});
    ~SoftRenderer() override;
    [[nodiscard]] std::string_view name() const override { return "soft"; }
    using Renderer::render;
    void render(const ItemSet& items, const View& view, ItemBuffer& out) override;
    [[nodiscard]] const SoftStats& last_stats() const;

    // The instruction sets compiled in that this CPU runs (best first; only
    // the pinned one while one is), and a way to pin one for tests and
    // benchmarks (0 unpins). Process-wide: it sets Highway's global target
    // mask, so pin only while no render runs.
    struct Target {
        std::int64_t bits;
        std::string name;
    };
    [[nodiscard]] static std::vector<Target> simd_targets();
    static void force_simd_target(std::int64_t bits);

private:
    struct Scratch;
    SoftConfig config_;
    std::unique_ptr<Scratch> scratch_;
};

}  // namespace rc5d::raster
