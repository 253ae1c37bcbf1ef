// Item-buffer renderers behind one interface, chosen by name, so that
// everything above can run on either (DESIGN.md: "soft" is ours and
// deterministic, "osmesa" renders the same requests through OpenGL).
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

// "soft" or "osmesa". Throws kBadInput for an unknown name and kFailure when
// the backend is not in this build or cannot start.
[[nodiscard]] std::unique_ptr<Renderer> make_renderer(std::string_view name);
// The backends this build has.
[[nodiscard]] std::vector<std::string> renderer_names();

}  // namespace rc5d::raster
