// An OSMesa context with an RGBA8 colour buffer and a depth buffer, made
// current on the calling thread at the size asked for.
#pragma once

#include <memory>
#include <vector>

namespace rc5d::raster {

class OsmesaContext {
public:
    // Throws kFailure when Mesa cannot create the context.
    OsmesaContext();
    ~OsmesaContext();
    OsmesaContext(const OsmesaContext&) = delete;
    OsmesaContext& operator=(const OsmesaContext&) = delete;

    // Binds the context to a width x height buffer on this thread.
    void make_current(int width, int height);
    [[nodiscard]] int depth_bits() const { return depth_bits_; }

private:
    struct Handle;
    std::unique_ptr<Handle> handle_;
    std::vector<unsigned char> buffer_;
    int width_ = 0, height_ = 0;
    int depth_bits_ = 0;
};

}  // namespace rc5d::raster
