// OsmesaRenderer: GlItemDrawer in an OSMesa context (Mesa's off-screen
// llvmpipe), for the differential test and for comparison while the
// distribution ships OSMesa (Mesa removed it in 25.1; EglRenderer reaches
// the same llvmpipe, or a GPU).
//
// Only in builds that found libosmesa6-dev (make_renderer("osmesa") says so
// otherwise). Before its first context the backend sets Mesa's environment
// and glibc's malloc thresholds for the whole process
// (detail/mesa_env.h: GALLIUM_DRIVER=llvmpipe, LP_NUM_THREADS=0 unless the
// user set them; freed memory then stays with the process, which peak-memory
// figures show): create the first renderer before starting threads that
// read the environment. The context is current only during render(), so a
// renderer may move between threads, but serves one at a time.
#pragma once

#include <memory>
#include <string>

#include "raster/renderer.h"

namespace rc5d::raster {

class OsmesaContext;
class GlItemDrawer;

class OsmesaRenderer final : public Renderer {
public:
    // Throws kFailure when no context can be created or it lacks what
    // `depth` needs.
    explicit OsmesaRenderer(GlDepth depth = GlDepth::k32f);
    ~OsmesaRenderer() override;
    [[nodiscard]] std::string_view name() const override { return "osmesa"; }
    using Renderer::render;
    void render(const ItemSet& items, const View& view, ItemBuffer& out) override;
    [[nodiscard]] GlDepth depth() const;
    // "osmesa", the depth mode, the OpenGL renderer and version.
    [[nodiscard]] std::string description() const override;

private:
    std::unique_ptr<OsmesaContext> context_;
    std::unique_ptr<GlItemDrawer> drawer_;
};

}  // namespace rc5d::raster
