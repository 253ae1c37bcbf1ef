#include "raster/osmesa_renderer.h"

#include "raster/gl_item_drawer.h"
#include "raster/osmesa_context.h"

namespace rc5d::raster {

namespace {

// Releases the context however the scope is left.
struct CurrentOsmesa {
    explicit CurrentOsmesa(OsmesaContext& context) { context.make_current(); }
    ~CurrentOsmesa() { OsmesaContext::release(); }
    CurrentOsmesa(const CurrentOsmesa&) = delete;
    CurrentOsmesa& operator=(const CurrentOsmesa&) = delete;
};

}  // namespace

OsmesaRenderer::OsmesaRenderer(GlDepth depth) : context_(std::make_unique<OsmesaContext>()) {
    const CurrentOsmesa current(*context_);
    drawer_ = std::make_unique<GlItemDrawer>(depth, &OsmesaContext::proc_address, "osmesa");
}

// The drawer's objects go with the context.
OsmesaRenderer::~OsmesaRenderer() = default;

void OsmesaRenderer::render(const ItemSet& items, const View& view, ItemBuffer& out) {
    const CurrentOsmesa current(*context_);
    drawer_->draw(items, view, out);
}

GlDepth OsmesaRenderer::depth() const { return drawer_->depth(); }
std::string OsmesaRenderer::description() const {
    return "osmesa, depth " + std::string(gl_depth_name(drawer_->depth())) + ": " +
           drawer_->description();
}

}  // namespace rc5d::raster
