// Draws an item buffer with OpenGL 3.3 (core or compatibility profile) into
// a framebuffer object of its own, in whatever context is current: the
// drawing half of EglRenderer and OsmesaRenderer, apart from context
// creation, so that both context APIs share it unchanged.
//
// The request is the one SoftRenderer gets: the view's matrix (in double on
// the CPU, uploaded as float as SoftRenderer rounds it, its y row negated
// so that window y runs down the rows as SoftRenderer's does: the fill rule
// then splits shared edges as SoftRenderer does), the same viewport,
// nothing but the depth test (no blending, dithering, multisampling or
// culling), the id written as an unsigned integer into a GL_R32UI
// attachment cleared to kNoItem. The items are drawn in ascending id order:
// GREATER and LESS both let the earlier of equal depths win, so on equal
// depth the smaller id wins as in SoftRenderer.
//
// GlDepth::k32f is reversed Z, a GPU's most precise mode: the matrix's z row
// is replaced by e = (w - z) / 2, formed in double, and clip control
// GL_ZERO_TO_ONE makes the window depth e / w directly (1 at the near plane,
// 0 at the far one; clipping keeps 0 <= e <= w, the view's own volume), in
// a GL_DEPTH_COMPONENT32F attachment, GREATER, cleared to 0. That is the
// depth SoftRenderer keeps, where float resolves far surfaces as finely as
// near ones. A triangle exactly on the far plane (depth +0) fails GREATER
// against the clear value, where SoftRenderer draws it. GlDepth::k24 is the
// classic set-up: the matrix as it is, GL_DEPTH_COMPONENT24, LESS, cleared
// to 1 (window depth near 1 for most of a perspective view, where 24 bits
// and the float z / w resolve only about 6e-8).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raster/detail/gl_functions.h"
#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/renderer.h"
#include "raster/view.h"

namespace rc5d::raster {

class GlItemDrawer {
public:
    using Proc = void (*)();
    using ProcLoader = Proc (*)(const char*);

    // Needs its context current; looks the functions up with `loader`,
    // compiles the program and creates the buffers. Throws kFailure (naming
    // `backend`) when the context lacks OpenGL 3.3, or clip control for
    // GlDepth::k32f. The objects belong to the context and go with it.
    GlItemDrawer(GlDepth depth, ProcLoader loader, std::string backend);

    // Needs the same context current.
    void draw(const ItemSet& items, const View& view, ItemBuffer& out);

    [[nodiscard]] GlDepth depth() const { return depth_; }
    // GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6,
    // 256 bits), 4.5 (Core Profile) Mesa 22.3.6".
    [[nodiscard]] const std::string& description() const { return description_; }

private:
    void resize_framebuffer(int width, int height);
    void check_error(const char* what) const;

    GlDepth depth_;
    std::string backend_;
    std::string description_;
    detail::GlFunctions gl_;
    unsigned program_ = 0, vertex_array_ = 0, vertex_buffer_ = 0;
    unsigned framebuffer_ = 0, id_buffer_ = 0, depth_buffer_ = 0;
    int matrix_location_ = -1;
    int width_ = 0, height_ = 0;

    struct Vertex {
        float position[3];
        std::uint32_t id;
    };
    std::vector<Vertex> vertices_;
    std::vector<float> depths_;
};

}  // namespace rc5d::raster
