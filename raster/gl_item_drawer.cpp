#include "raster/gl_item_drawer.h"

#include <GL/gl.h>

#include <cstring>

#include <glm/gtc/type_ptr.hpp>

#include "common/error.h"

namespace rc5d::raster {

void GlItemDrawer::draw(const ItemSet& items, const View& view, ItemBuffer& out) {
    const int w = view.width, h = view.height;
    const std::size_t n = items.size();
    vertices_.resize(n * 9);
    colours_.resize(n * 12);
    // In ascending id order: with LESS, the earlier of equal depths wins.
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t at = items.by_id()[k];
        const std::uint32_t id = items.ids()[at];
        for (int c = 0; c < 3; ++c) {
            for (int axis = 0; axis < 3; ++axis) {
                vertices_[k * 9 + std::size_t(c * 3 + axis)] = items.corner(c, axis)[at];
            }
            for (int byte = 0; byte < 4; ++byte) {
                colours_[k * 12 + std::size_t(c * 4 + byte)] =
                    static_cast<std::uint8_t>(id >> (8 * byte));
            }
        }
    }

    glViewport(0, 0, w, h);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(glm::value_ptr(view.world_to_clip));
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    for (GLenum off : {GL_DITHER, GL_BLEND, GL_LIGHTING, GL_MULTISAMPLE, GL_CULL_FACE,
                       GL_ALPHA_TEST, GL_FOG, GL_TEXTURE_2D, GL_SCISSOR_TEST, GL_STENCIL_TEST,
                       GL_POLYGON_SMOOTH, GL_POLYGON_OFFSET_FILL}) {
        glDisable(off);
    }
    glShadeModel(GL_FLAT);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDepthRange(0.0, 1.0);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    if (n > 0) {
        glEnableClientState(GL_VERTEX_ARRAY);
        glEnableClientState(GL_COLOR_ARRAY);
        glVertexPointer(3, GL_FLOAT, 0, vertices_.data());
        glColorPointer(4, GL_UNSIGNED_BYTE, 0, colours_.data());
        glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(3 * n));
        glDisableClientState(GL_COLOR_ARRAY);
        glDisableClientState(GL_VERTEX_ARRAY);
    }

    const std::size_t pixels = std::size_t(w) * std::size_t(h);
    pixels_.resize(pixels * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, pixels_.data());
    if (out.with_depth) {
        depth_.resize(pixels);
        glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth_.data());
    }
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
        throw_failure("osmesa", "OpenGL error " + std::to_string(error) + " while rendering");
    }

    // OpenGL's row 0 is the bottom one; ours is the top.
    out.width = w;
    out.height = h;
    out.ids.resize(pixels);
    out.depth.resize(out.with_depth ? pixels : 0);
    for (int j = 0; j < h; ++j) {
        const std::size_t gl_row = std::size_t(h - 1 - j) * std::size_t(w);
        const std::size_t row = std::size_t(j) * std::size_t(w);
        for (int i = 0; i < w; ++i) {
            const std::uint8_t* p = &pixels_[(gl_row + std::size_t(i)) * 4];
            out.ids[row + std::size_t(i)] = std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 |
                                            std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
            if (out.with_depth) out.depth[row + std::size_t(i)] = depth_[gl_row + std::size_t(i)];
        }
    }
}

}  // namespace rc5d::raster
