#include "raster/osmesa_renderer.h"

#include "raster/osmesa_context.h"

namespace rc5d::raster {

OsmesaRenderer::OsmesaRenderer() : context_(std::make_unique<OsmesaContext>()) {
    // Current once, so that depth_bits() is known before the first render.
    context_->make_current(1, 1);
}

OsmesaRenderer::~OsmesaRenderer() = default;

void OsmesaRenderer::render(const ItemSet& items, const View& view, ItemBuffer& out) {
    context_->make_current(view.width, view.height);
    drawer_.draw(items, view, out);
}

int OsmesaRenderer::depth_bits() const { return context_->depth_bits(); }

}  // namespace rc5d::raster
