#include "raster/renderer.h"

#include "common/error.h"
#include "raster/soft_renderer.h"

#if defined(RC5D_HAVE_EGL)
#include "raster/egl_renderer.h"
#endif
#if defined(RC5D_HAVE_OSMESA)
#include "raster/osmesa_renderer.h"
#endif

namespace rc5d::raster {

GlDepth parse_gl_depth(std::string_view name) {
    if (name == "32f") return GlDepth::k32f;
    if (name == "24") return GlDepth::k24;
    throw_bad_input("--gl-depth", "unknown depth '" + std::string(name) + "' (choose 32f or 24)");
}

std::string_view gl_depth_name(GlDepth depth) { return depth == GlDepth::k32f ? "32f" : "24"; }

std::unique_ptr<Renderer> make_renderer(std::string_view name, const RendererOptions& options) {
    static_cast<void>(options);  // unused in a build without OpenGL
    if (name == "soft") return std::make_unique<SoftRenderer>();
    if (name == "egl") {
#if defined(RC5D_HAVE_EGL)
        return std::make_unique<EglRenderer>(options.gl_depth);
#else
        throw_failure("--backend egl",
                      "this build has no EGL backend: install libegl-dev and libgl-dev "
                      "(scripts/setup.sh does) and configure again");
#endif
    }
    if (name == "osmesa") {
#if defined(RC5D_HAVE_OSMESA)
        return std::make_unique<OsmesaRenderer>(options.gl_depth);
#else
        throw_failure("--backend osmesa",
                      "this build has no OSMesa backend: install libosmesa6-dev "
                      "(scripts/setup.sh does) and configure again");
#endif
    }
    throw_bad_input("--backend",
                    "unknown renderer '" + std::string(name) + "' (choose soft, egl or osmesa)");
}

std::vector<std::string> renderer_names() {
    std::vector<std::string> names = {"soft"};
#if defined(RC5D_HAVE_EGL)
    names.push_back("egl");
#endif
#if defined(RC5D_HAVE_OSMESA)
    names.push_back("osmesa");
#endif
    return names;
}

}  // namespace rc5d::raster
