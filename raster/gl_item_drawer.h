// Draws an item buffer with OpenGL into whatever context is current: the
// drawing half of OsmesaRenderer, kept apart from context creation so that
// another context (EGL surfaceless, say) can use it unchanged.
//
// The request is the one SoftRenderer gets: the view's matrix loaded as it
// is (projection, identity modelview), the same viewport, no dithering,
// blending, lighting, multisampling or face culling, flat shading with the
// id in the colour (RGBA8 = id's bytes, low first; the clear colour
// 0xFFFFFFFF is kNoItem), depth test LESS with the items drawn in ascending
// id order, so that on equal depth the smaller id wins as in SoftRenderer.
#pragma once

#include <cstdint>
#include <vector>

#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/view.h"

namespace rc5d::raster {

class GlItemDrawer {
public:
    // Needs a current context whose framebuffer is at least the view's size,
    // with RGBA8 colour and a depth buffer.
    void draw(const ItemSet& items, const View& view, ItemBuffer& out);

private:
    std::vector<float> vertices_;
    std::vector<std::uint8_t> colours_;
    std::vector<std::uint8_t> pixels_;
    std::vector<float> depth_;
};

}  // namespace rc5d::raster
