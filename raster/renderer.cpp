#include "raster/renderer.h"

#include "raster/soft_renderer.h"
#include "common/error.h"

#if defined(RC5D_HAVE_OSMESA)
#include "raster/osmesa_renderer.h"
#endif

namespace rc5d::raster {

std::unique_ptr<Renderer> make_renderer(std::string_view name) {
    if (name == "soft") return std::make_unique<SoftRenderer>();
    if (name == "osmesa") {
#if defined(RC5D_HAVE_OSMESA)
        return std::make_unique<OsmesaRenderer>();
#else
        throw_failure("--backend osmesa",
                      "this build has no OSMesa backend: install libosmesa6-dev "
                      "(scripts/setup.sh does) and configure again");
#endif
    }
    throw_bad_input("--backend",
                    "unknown renderer '" + std::string(name) + "' (choose soft or osmesa)");
}

std::vector<std::string> renderer_names() {
#if defined(RC5D_HAVE_OSMESA)
    return {"soft", "osmesa"};
#else
    return {"soft"};
#endif
}

}  // namespace rc5d::raster
