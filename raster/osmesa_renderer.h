// OsmesaRenderer: the same requests through OpenGL, in Mesa's off-screen
// llvmpipe driver, for the differential test and for comparison.
//
// Only in builds that found libosmesa6-dev (make_renderer("osmesa") says so
// otherwise). The backend pins GALLIUM_DRIVER=llvmpipe and LP_NUM_THREADS=0
// (all rendering in the calling thread, about 3x faster than 1 for small
// buffers) unless the user set them, before its first context; and raises
// glibc's mmap and trim thresholds for the whole process (256 and 512 MiB),
// so that llvmpipe does not map and unmap its buffers every frame: freed
// memory then stays with the process, which peak-memory figures show.
// Contexts are per thread: use one OsmesaRenderer per thread, and create
// the first before starting threads that read the environment.
// OSMesa was removed in Mesa 25.1; the GL drawing is in GlItemDrawer, apart
// from the context, so that an EGL context can take its place.
#pragma once

#include <memory>

#include "raster/gl_item_drawer.h"
#include "raster/renderer.h"

namespace rc5d::raster {

class OsmesaContext;

class OsmesaRenderer final : public Renderer {
public:
    // Throws kFailure when no context can be created.
    OsmesaRenderer();
    ~OsmesaRenderer() override;
    [[nodiscard]] std::string_view name() const override { return "osmesa"; }
    using Renderer::render;
    void render(const ItemSet& items, const View& view, ItemBuffer& out) override;
    // Depth buffer bits of the context (24 with llvmpipe).
    [[nodiscard]] int depth_bits() const;

private:
    std::unique_ptr<OsmesaContext> context_;
    GlItemDrawer drawer_;
};

}  // namespace rc5d::raster
