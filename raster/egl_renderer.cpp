#include "raster/egl_renderer.h"

#include "raster/egl_context.h"
#include "raster/gl_item_drawer.h"

namespace rc5d::raster {

namespace {

// Releases the context however the scope is left.
struct CurrentEgl {
    explicit CurrentEgl(EglContext& c) : context(c) { context.make_current(); }
    ~CurrentEgl() { context.release(); }
    CurrentEgl(const CurrentEgl&) = delete;
    CurrentEgl& operator=(const CurrentEgl&) = delete;
    EglContext& context;
};

}  // namespace

EglRenderer::EglRenderer(GlDepth depth) : context_(std::make_unique<EglContext>()) {
    const CurrentEgl current(*context_);
    drawer_ = std::make_unique<GlItemDrawer>(depth, &EglContext::proc_address, "egl");
}

// The drawer's objects go with the context.
EglRenderer::~EglRenderer() = default;

void EglRenderer::render(const ItemSet& items, const View& view, ItemBuffer& out) {
    const CurrentEgl current(*context_);
    drawer_->draw(items, view, out);
}

GlDepth EglRenderer::depth() const { return drawer_->depth(); }

std::string EglRenderer::description() const {
    return "egl, depth " + std::string(gl_depth_name(drawer_->depth())) + ", " +
           context_->platform() + ": " + drawer_->description();
}

}  // namespace rc5d::raster
