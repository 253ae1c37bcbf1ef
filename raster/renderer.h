// Item-buffer renderers behind one interface, chosen by name, so that
// everything above can run on any of them (DESIGN.md: "soft" is ours and
// deterministic; "egl" and "osmesa" render the same requests through
// OpenGL, one drawer under two context APIs).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/view.h"
#include "scene/scene.h"

namespace rc5d::raster {

class Renderer {
public:
    virtual ~Renderer() = default;
    [[nodiscard]] virtual std::string_view name() const = 0;
    // What draws: the name, and for the OpenGL backends the platform, the GL
    // renderer and its version (whether llvmpipe or a GPU answered).
    [[nodiscard]] virtual std::string description() const { return std::string(name()); }
    // Draws `items` as seen by `view` into `out` (resized and cleared):
    // per pixel the nearest item, on equal depth the smaller id.
    virtual void render(const ItemSet& items, const View& view, ItemBuffer& out) = 0;

    // The same for an id subset of a scene (builds the ItemSet each call;
    // build it once instead when the same set is drawn from many views).
    void render(const scene::Scene& scene, std::span<const std::uint32_t> ids, const View& view,
                ItemBuffer& out) {
        render(ItemSet(scene, ids), view, out);
    }
};

// The depth buffer of the OpenGL backends.
enum class GlDepth {
    // Reversed Z, as a GPU samples at its most precise: a 32-bit float depth
    // attachment, window depth (w - z) / 2w straight from the matrix (clip
    // control GL_ZERO_TO_ONE), GREATER, cleared to 0. The same depth
    // SoftRenderer keeps.
    k32f,
    // The classic set-up, for comparison: a 24-bit fixed-point attachment,
    // window depth z / 2w + 1/2, LESS, cleared to 1.
    k24,
};
// "32f" or "24"; kBadInput otherwise.
[[nodiscard]] GlDepth parse_gl_depth(std::string_view name);
[[nodiscard]] std::string_view gl_depth_name(GlDepth depth);

struct RendererOptions {
    // The depth buffer of "egl" and "osmesa" (soft ignores it).
    GlDepth gl_depth = GlDepth::k32f;
};

// "soft", "egl" or "osmesa". Throws kBadInput for an unknown name and
// kFailure when the backend is not in this build or cannot start (no EGL
// display or OSMesa context, or no OpenGL 3.3 with clip control there).
[[nodiscard]] std::unique_ptr<Renderer> make_renderer(std::string_view name,
                                                      const RendererOptions& options = {});
// The backends this build has.
[[nodiscard]] std::vector<std::string> renderer_names();

}  // namespace rc5d::raster
