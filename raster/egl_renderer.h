// EglRenderer: GlItemDrawer in an EGL context without a surface: llvmpipe
// through Mesa's surfaceless platform where there is no GPU, a GPU through
// the EGL device platform where there is one (egl_context.h says which), so
// that the differential test holds SoftRenderer against real GPU sampling
// wherever a GPU is present.
//
// Only in builds that found EGL (make_renderer("egl") says so otherwise).
// Sets Mesa's environment and glibc's malloc thresholds for the process
// before its first context, as OsmesaRenderer does (detail/mesa_env.h). The
// context is current only during render(), so a renderer may move between
// threads, but serves one at a time.
#pragma once

#include <memory>
#include <string>

#include "raster/renderer.h"

namespace rc5d::raster {

class EglContext;
class GlItemDrawer;

class EglRenderer final : public Renderer {
public:
    // Throws kFailure when no context can be created or it lacks what
    // `depth` needs.
    explicit EglRenderer(GlDepth depth = GlDepth::k32f);
    ~EglRenderer() override;
    [[nodiscard]] std::string_view name() const override { return "egl"; }
    using Renderer::render;
    void render(const ItemSet& items, const View& view, ItemBuffer& out) override;
    [[nodiscard]] GlDepth depth() const;
    // "egl", the depth mode, the EGL platform, the OpenGL renderer and version.
    [[nodiscard]] std::string description() const override;

private:
    std::unique_ptr<EglContext> context_;
    std::unique_ptr<GlItemDrawer> drawer_;
};

}  // namespace rc5d::raster
