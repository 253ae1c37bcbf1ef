#include "raster/osmesa_context.h"

#include <GL/osmesa.h>

#include "common/error.h"
#include "raster/detail/mesa_env.h"

namespace rc5d::raster {

struct OsmesaContext::Handle {
    OSMesaContext context = nullptr;
};

OsmesaContext::OsmesaContext() : handle_(std::make_unique<Handle>()) {
    detail::configure_mesa_once();
    // No depth buffer of its own: the drawer renders into a framebuffer
    // object. Mesa gives the highest version it has of the profile asked for.
    const int core[] = {OSMESA_FORMAT,
                        OSMESA_RGBA,
                        OSMESA_DEPTH_BITS,
                        0,
                        OSMESA_STENCIL_BITS,
                        0,
                        OSMESA_ACCUM_BITS,
                        0,
                        OSMESA_PROFILE,
                        OSMESA_CORE_PROFILE,
                        OSMESA_CONTEXT_MAJOR_VERSION,
                        3,
                        OSMESA_CONTEXT_MINOR_VERSION,
                        3,
                        0};
    handle_->context = OSMesaCreateContextAttribs(core, nullptr);
    if (handle_->context == nullptr) {
        const int compat[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_COMPAT_PROFILE,
                              0};
        handle_->context = OSMesaCreateContextAttribs(compat, nullptr);
    }
    if (handle_->context == nullptr) {
        throw_failure("osmesa", "cannot create an OSMesa context");
    }
}

OsmesaContext::~OsmesaContext() {
    if (handle_->context != nullptr) OSMesaDestroyContext(handle_->context);
}

void OsmesaContext::make_current() {
    if (!OSMesaMakeCurrent(handle_->context, buffer_, GL_UNSIGNED_BYTE, 1, 1)) {
        throw_failure("osmesa", "cannot make the OSMesa context current");
    }
}

void OsmesaContext::release() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

void (*OsmesaContext::proc_address(const char* name))() { return OSMesaGetProcAddress(name); }

}  // namespace rc5d::raster
