// Internal to SoftRenderer: clipping against the near plane and the guard
// band (included by soft_common.h).
#pragma once

#include <algorithm>
#include <utility>

namespace rc5d::raster::detail {

// Each plane adds at most one vertex to a convex polygon, but rounding can
// leave one a little non-convex; a pass at most doubles the count.
inline constexpr int kMaxClipVertices = 3 << 5;

// Sutherland-Hodgman against the near plane, then the guard band, in clip
// space; returns the vertex count left in `polygon` (fewer than 3: nothing).
// Each plane is its own pass with its distance inlined; a pass that finds
// every vertex inside leaves the polygon as it is, and passes alternate
// between `polygon` and a spare buffer rather than copy back.
inline int clip_polygon(const ViewConstants& vc, const ClipVertex (&corners)[3],
                        ClipVertex (&polygon)[kMaxClipVertices]) {
    ClipVertex spare[kMaxClipVertices];
    ClipVertex* current = polygon;
    ClipVertex* next = spare;
    polygon[0] = corners[0];
    polygon[1] = corners[1];
    polygon[2] = corners[2];
    int count = 3;
    // `distance`: the signed distance to the plane, inside where >= 0.
    const auto pass = [&](auto distance) {
        if (count < 3) return;
        float dist[kMaxClipVertices];
        bool all_inside = true;
        for (int k = 0; k < count; ++k) {
            dist[k] = distance(current[k]);
            all_inside &= dist[k] >= 0.0f;
        }
        if (all_inside) return;
        int out = 0;
        for (int k = 0; k < count; ++k) {
            const int k1 = k + 1 == count ? 0 : k + 1;
            const ClipVertex& a = current[k];
            const ClipVertex& b = current[k1];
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
        std::swap(current, next);
    };
    // The near plane (z >= -w, that is e <= w), then the guard band: a pass
    // for each of its planes that some vertex lies beyond, as the near pass
    // left them (the corners a pass adds lie on edges between them, inside
    // the others but for rounding; usually one plane of the four cuts).
    pass([](const ClipVertex& c) { return c.w - c.e; });
    const float gx = vc.guard_x, gy = vc.guard_y;
    const auto left = [gx](const ClipVertex& c) { return gx * c.w + c.x; };
    const auto right = [gx](const ClipVertex& c) { return gx * c.w - c.x; };
    const auto bottom = [gy](const ClipVertex& c) { return gy * c.w + c.y; };
    const auto top = [gy](const ClipVertex& c) { return gy * c.w - c.y; };
    unsigned beyond = 0;
    for (int k = 0; k < count; ++k) {
        const ClipVertex& c = current[k];
        beyond |= (left(c) >= 0.0f ? 0u : 1u) | (right(c) >= 0.0f ? 0u : 2u) |
                  (bottom(c) >= 0.0f ? 0u : 4u) | (top(c) >= 0.0f ? 0u : 8u);
    }
    if ((beyond & 1u) != 0) pass(left);
    if ((beyond & 2u) != 0) pass(right);
    if ((beyond & 4u) != 0) pass(bottom);
    if ((beyond & 8u) != 0) pass(top);
    if (current != polygon) std::copy(current, current + count, polygon);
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
    SharedDepth shared;
    shared.d_min = shared.d_max = snapped[0].d;
    std::int32_t min_x = snapped[0].x, max_x = min_x, min_y = snapped[0].y, max_y = min_y;
    for (int k = 1; k < count; ++k) {
        shared.d_min = std::min(shared.d_min, snapped[k].d);
        shared.d_max = std::max(shared.d_max, snapped[k].d);
        min_x = std::min(min_x, snapped[k].x);
        max_x = std::max(max_x, snapped[k].x);
        min_y = std::min(min_y, snapped[k].y);
        max_y = std::max(max_y, snapped[k].y);
    }
    // No piece covers a pixel centre of the viewport that the polygon's box
    // does not hold.
    if (!box_holds_pixel_centre(min_x, max_x, min_y, max_y, vc.width, vc.height)) return;
    int best = 1;
    std::int64_t largest = -1;
    for (int k = 1; k + 1 < count; ++k) {
        const SnappedVertex tri[3] = {snapped[0], snapped[k], snapped[k + 1]};
        const std::int64_t area = area2(tri);
        const std::int64_t magnitude = area < 0 ? -area : area;
        if (magnitude > largest) {
            largest = magnitude;
            best = k;
        }
    }
    // Every piece of zero area draws nothing, and has no plane.
    if (largest <= 0) return;
    shared.plane = depth_plane({snapped[0], snapped[best], snapped[best + 1]});
    for (int k = 1; k + 1 < count; ++k) {
        const SnappedVertex tri[3] = {snapped[0], snapped[k], snapped[k + 1]};
        TriangleSetup setup;
        if (setup_triangle(tri, vc.width, vc.height, id, setup, &shared)) draw(setup);
    }
}

}  // namespace rc5d::raster::detail
