// Internal to SoftRenderer: clipping against the near plane and the guard
// band (included by soft_common.h).
#pragma once

#include <algorithm>

namespace rc5d::raster::detail {

// Each plane adds at most one vertex to a convex polygon, but rounding can
// leave one a little non-convex; a pass at most doubles the count.
inline constexpr int kMaxClipVertices = 3 << 5;

// Sutherland-Hodgman against the near plane, then the guard band, in clip
// space; returns the vertex count left in `polygon` (fewer than 3: nothing).
inline int clip_polygon(const ViewConstants& vc, const ClipVertex (&corners)[3],
                        ClipVertex (&polygon)[kMaxClipVertices]) {
    ClipVertex next[kMaxClipVertices];
    polygon[0] = corners[0];
    polygon[1] = corners[1];
    polygon[2] = corners[2];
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
    float dist[kMaxClipVertices];
    for (int plane = 0; plane < 5 && count >= 3; ++plane) {
        bool all_inside = true;
        for (int k = 0; k < count; ++k) {
            dist[k] = distance(plane, polygon[k]);
            all_inside = all_inside && dist[k] >= 0.0f;
        }
        if (all_inside) continue;  // the pass would copy the polygon as it is
        int out = 0;
        for (int k = 0; k < count; ++k) {
            const int k1 = k + 1 == count ? 0 : k + 1;
            const ClipVertex& a = polygon[k];
            const ClipVertex& b = polygon[k1];
            const float da = dist[k];
            const float db = dist[k1];
            if (da >= 0.0f) next[out++] = a;
            if ((da >= 0.0f) != (db >= 0.0f)) {
                // From the inside end, so that the two triangles sharing
                // this edge (which run it in opposite directions) compute
                // the same point, bit for bit, and meet without a crack.
                const bool a_in = da >= 0.0f;
                const ClipVertex& p = a_in ? a : b;
                const ClipVertex& q = a_in ? b : a;
                const float dp = a_in ? da : db, dq = a_in ? db : da;
                const float t = dp / (dp - dq);
                next[out++] = {p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.e + t * (q.e - p.e),
                               p.w + t * (q.w - p.w)};
            }
        }
        count = out;
        for (int k = 0; k < count; ++k) polygon[k] = next[k];
    }
    return count;
}

template <typename Draw>
void clip_and_draw(const ViewConstants& vc, const ClipVertex (&corners)[3], std::int32_t id,
                   Draw&& draw) {
    ClipVertex polygon[kMaxClipVertices];
    const int count = clip_polygon(vc, corners, polygon);
    if (count < 3) return;
    // Clipping leaves w >= the near plane's w > 0 for a well-formed view; a
    // degenerate matrix may not, and such a polygon has no projection.
    for (int k = 0; k < count; ++k) {
        if (!(polygon[k].w > 0.0f)) return;
    }
    SnappedVertex snapped[kMaxClipVertices];
    for (int k = 0; k < count; ++k) snapped[k] = project(vc, polygon[k]);
    // The fan piece of largest area carries the depth plane for all of them,
    // the whole polygon the depth range.
    SharedDepth shared{{snapped[0], snapped[1], snapped[2]}, snapped[0].d, snapped[0].d};
    for (int k = 1; k < count; ++k) {
        shared.d_min = std::min(shared.d_min, snapped[k].d);
        shared.d_max = std::max(shared.d_max, snapped[k].d);
    }
    std::int64_t largest = -1;
    for (int k = 1; k + 1 < count; ++k) {
        const SnappedVertex tri[3] = {snapped[0], snapped[k], snapped[k + 1]};
        const std::int64_t area = area2(tri);
        const std::int64_t magnitude = area < 0 ? -area : area;
        if (magnitude > largest) {
            largest = magnitude;
            shared.plane[0] = tri[0];
            shared.plane[1] = tri[1];
            shared.plane[2] = tri[2];
        }
    }
    for (int k = 1; k + 1 < count; ++k) {
        const SnappedVertex tri[3] = {snapped[0], snapped[k], snapped[k + 1]};
        TriangleSetup setup;
        if (setup_triangle(tri, vc.width, vc.height, id, setup, &shared)) draw(setup);
    }
}

}  // namespace rc5d::raster::detail
