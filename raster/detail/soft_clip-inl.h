// Internal to SoftRenderer: clipping against the near plane and the guard
// band (included by soft_common.h).
#pragma once

namespace rc5d::raster::detail {

template <typename Draw>
void clip_and_draw(const ViewConstants& vc, const ClipVertex (&corners)[3], std::int32_t id,
                   Draw&& draw) {
    // Each plane adds at most one vertex: 3 + 5.
    constexpr int kMaxVertices = 8;
    ClipVertex polygon[kMaxVertices] = {corners[0], corners[1], corners[2]};
    ClipVertex next[kMaxVertices];
    int count = 3;
    // Signed distances to: the near plane (z >= -w, that is e <= w), then
    // the guard band.
    auto distance = [&](int plane, const ClipVertex& c) {
        switch (plane) {
            case 0:
                return c.w - c.e;
            case 1:
                return vc.guard_x * c.w + c.x;
            case 2:
                return vc.guard_x * c.w - c.x;
            case 3:
                return vc.guard_y * c.w + c.y;
            default:
                return vc.guard_y * c.w - c.y;
        }
    };
    for (int plane = 0; plane < 5 && count >= 3; ++plane) {
        int out = 0;
        for (int k = 0; k < count; ++k) {
            const ClipVertex& a = polygon[k];
            const ClipVertex& b = polygon[(k + 1) % count];
            const float da = distance(plane, a);
            const float db = distance(plane, b);
            if (da >= 0.0f) next[out++] = a;
            if ((da >= 0.0f) != (db >= 0.0f)) {
                const float t = da / (da - db);
                next[out++] = {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.e + t * (b.e - a.e),
                               a.w + t * (b.w - a.w)};
            }
        }
        count = out;
        for (int k = 0; k < count; ++k) polygon[k] = next[k];
    }
    if (count < 3) return;
    SnappedVertex snapped[kMaxVertices];
    for (int k = 0; k < count; ++k) snapped[k] = project(vc, polygon[k]);
    // The fan piece of largest area carries the depth plane for all of them.
    SnappedVertex plane[3] = {snapped[0], snapped[1], snapped[2]};
    std::int64_t largest = -1;
    for (int k = 1; k + 1 < count; ++k) {
        const SnappedVertex tri[3] = {snapped[0], snapped[k], snapped[k + 1]};
        const std::int64_t area = area2(tri);
        const std::int64_t magnitude = area < 0 ? -area : area;
        if (magnitude > largest) {
            largest = magnitude;
            plane[0] = tri[0];
            plane[1] = tri[1];
            plane[2] = tri[2];
        }
    }
    for (int k = 1; k + 1 < count; ++k) {
        const SnappedVertex tri[3] = {snapped[0], snapped[k], snapped[k + 1]};
        TriangleSetup setup;
        if (setup_triangle(tri, vc.width, vc.height, id, setup, &plane)) draw(setup);
    }
}

}  // namespace rc5d::raster::detail
