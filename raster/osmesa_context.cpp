#include "raster/osmesa_context.h"

#include <GL/osmesa.h>
#include <malloc.h>

#include <cstdlib>
#include <mutex>

#include "common/error.h"

namespace rc5d::raster {

namespace {

// Process-wide settings, once, before Mesa reads them at its first context.
void configure_mesa_once() {
    static std::once_flag once;
    std::call_once(once, [] {
        ::setenv("GALLIUM_DRIVER", "llvmpipe", /*overwrite=*/0);
        ::setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
        // llvmpipe allocates large buffers per frame; at glibc's default
        // (dynamic) thresholds they are mmapped and unmapped every time.
        ::mallopt(M_MMAP_THRESHOLD, 256 << 20);
        ::mallopt(M_TRIM_THRESHOLD, 512 << 20);
    });
}

}  // namespace

struct OsmesaContext::Handle {
    OSMesaContext context = nullptr;
};

OsmesaContext::OsmesaContext() : handle_(std::make_unique<Handle>()) {
    configure_mesa_once();
    handle_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (handle_->context == nullptr) {
        throw_failure("osmesa", "cannot create an OSMesa context (RGBA8, 24-bit depth)");
    }
}

OsmesaContext::~OsmesaContext() {
    if (handle_->context != nullptr) OSMesaDestroyContext(handle_->context);
}

void OsmesaContext::make_current(int width, int height) {
    if (width != width_ || height != height_) {
        buffer_.assign(std::size_t(width) * std::size_t(height) * 4, 0);
        width_ = width;
        height_ = height;
    }
    if (!OSMesaMakeCurrent(handle_->context, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
        throw_failure("osmesa", "cannot make the OSMesa context current");
    }
    // Rows as OpenGL stores them (bottom first); GlItemDrawer flips.
    OSMesaPixelStore(OSMESA_Y_UP, 1);
    GLint bits = 0;
    glGetIntegerv(GL_DEPTH_BITS, &bits);
    depth_bits_ = bits;
}

}  // namespace rc5d::raster
