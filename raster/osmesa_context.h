// An OSMesa context for GlItemDrawer: OpenGL 3.3 or later, core profile
// where Mesa gives one (else compatibility), bound to a 1 x 1 RGBA8 buffer
// that nothing draws into (the drawer has its own framebuffer object).
#pragma once

#include <memory>

namespace rc5d::raster {

class OsmesaContext {
public:
    // Throws kFailure when Mesa cannot create the context.
    OsmesaContext();
    ~OsmesaContext();
    OsmesaContext(const OsmesaContext&) = delete;
    OsmesaContext& operator=(const OsmesaContext&) = delete;

    // Makes the context current on this thread, and no context current.
    void make_current();
    static void release();
    // OSMesaGetProcAddress.
    static void (*proc_address(const char* name))();

private:
    struct Handle;
    std::unique_ptr<Handle> handle_;
    unsigned char buffer_[4] = {};
};

}  // namespace rc5d::raster
