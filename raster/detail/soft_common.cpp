#include "raster/detail/soft_common.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "common/check.h"

namespace rc5d::raster::detail {

ViewConstants::ViewConstants(const View& view)
    : width(view.width),
      height(view.height),
      x0(view.x0),
      y0(view.y0),
      offset_x(view.x0 * kSubpixelScale),
      offset_y(view.y0 * kSubpixelScale) {
    RC5D_CHECK(width >= 1 && width <= kMaxViewportSize);
    RC5D_CHECK(height >= 1 && height <= kMaxViewportSize);
    const int frame_width = view.full_width(), frame_height = view.full_height();
    RC5D_CHECK(frame_width <= kMaxViewportSize && frame_height <= kMaxViewportSize);
    RC5D_CHECK(x0 >= 0 && y0 >= 0 && x0 + width <= frame_width && y0 + height <= frame_height);
    const glm::dmat4& clip = view.world_to_clip;  // clip[column][row]
    for (int c = 0; c < 4; ++c) {
        m[0][c] = static_cast<float>(clip[c][0]);
        m[1][c] = static_cast<float>(clip[c][1]);
        m[2][c] = static_cast<float>(0.5 * (clip[c][3] - clip[c][2]));
        m[3][c] = static_cast<float>(clip[c][3]);
    }
    half_width = 0.5f * float(frame_width);
    half_height = 0.5f * float(frame_height);
    guard_x = 1.0f + 2.0f * kGuardBand / float(frame_width);
    guard_y = 1.0f + 2.0f * kGuardBand / float(frame_height);
}

namespace {

std::int64_t floor_div_256(std::int64_t c) { return c >> kSubpixelBits; }  // arithmetic
std::int64_t ceil_div_256(std::int64_t c) { return (c + (kSubpixelScale - 1)) >> kSubpixelBits; }

bool fits_int32(std::int64_t v) {
    return v >= std::numeric_limits<std::int32_t>::min() &&
           v <= std::numeric_limits<std::int32_t>::max();
}

// Orders the corners for positive area (which in rows-down window space is
// clockwise on screen: the interior is to the right of each edge) and finds
// the pixel box; false for zero area or a box without pixel centres.
bool orient_and_bound(SnappedVertex (&v)[3], int width, int height, TriangleSetup& out) {
    const std::int64_t area = area2(v);
    if (area == 0) return false;
    if (area < 0) std::swap(v[1], v[2]);
    const std::int32_t min_x = std::min({v[0].x, v[1].x, v[2].x});
    const std::int32_t max_x = std::max({v[0].x, v[1].x, v[2].x});
    const std::int32_t min_y = std::min({v[0].y, v[1].y, v[2].y});
    const std::int32_t max_y = std::max({v[0].y, v[1].y, v[2].y});
    out.i0 = std::max<int>(0, static_cast<int>(ceil_div_256(min_x)));
    out.i1 = std::min<int>(width - 1, static_cast<int>(floor_div_256(max_x)));
    out.j0 = std::max<int>(0, static_cast<int>(ceil_div_256(min_y)));
    out.j1 = std::min<int>(height - 1, static_cast<int>(floor_div_256(max_y)));
    return out.i0 <= out.i1 && out.j0 <= out.j1;
}

// Edge k's F at the box origin and its steps (see TriangleSetup). Top edges
// are horizontal going right; left edges go up.
void setup_edge(const SnappedVertex (&v)[3], int k, TriangleSetup& out) {
    const SnappedVertex& a = v[k];
    const SnappedVertex& b = v[(k + 1) % 3];
    const std::int64_t dx = std::int64_t{b.x} - a.x;
    const std::int64_t dy = std::int64_t{b.y} - a.y;
    const bool top_left = (dy == 0 && dx > 0) || dy < 0;
    const std::int64_t c = dx * a.y - dy * a.x;
    const std::int64_t threshold = top_left ? ceil_div_256(c) : floor_div_256(c) + 1;
    out.f[k] = dx * out.j0 - dy * out.i0 - threshold;
    out.step_x[k] = -dy;
    out.step_y[k] = dx;
}

}  // namespace

DepthPlane depth_plane(const SnappedVertex (&p)[3]) {
    const double x1 = double(p[1].x) - p[0].x, y1 = double(p[1].y) - p[0].y;
    const double x2 = double(p[2].x) - p[0].x, y2 = double(p[2].y) - p[0].y;
    const double d1 = double(p[1].d) - p[0].d, d2 = double(p[2].d) - p[0].d;
    const double inverse_area = 1.0 / double(area2(p));
    return {(d1 * y2 - d2 * y1) * inverse_area, (x1 * d2 - x2 * d1) * inverse_area, p[0]};
}

namespace {

// The plane's value at the pixel nearest its origin and its steps per
// pixel.
void place_depth(const DepthPlane& plane, TriangleSetup& out) {
    const SnappedVertex& o = plane.origin;
    out.di0 = nearest_centre(o.x);
    out.dj0 = nearest_centre(o.y);
    out.d_origin = static_cast<float>(o.d + plane.a * (double(out.di0) * kSubpixelScale - o.x) +
                                      plane.b * (double(out.dj0) * kSubpixelScale - o.y));
    out.d_dx = static_cast<float>(plane.a * kSubpixelScale);
    out.d_dy = static_cast<float>(plane.b * kSubpixelScale);
}

}  // namespace

// The depth plane through the snapped corners p.
void setup_depth(const SnappedVertex (&p)[3], TriangleSetup& out) {
    place_depth(depth_plane(p), out);
    out.d_min = std::min({p[0].d, p[1].d, p[2].d});
    out.d_max = std::max({p[0].d, p[1].d, p[2].d});
}

// The depth test and write of one covered pixel (i0 + di, j0 + dj).
void write_pixel(const TriangleSetup& t, int di, int dj, Framebuffer& fb) {
    float d;
    if (!pixel_depth(t, plane_depth(t, di, dj), d)) return;
    const std::int32_t bits = std::bit_cast<std::int32_t>(d);
    const std::size_t p = std::size_t(t.j0 + dj) * std::size_t(fb.width) + std::size_t(t.i0 + di);
    const auto old_id = static_cast<std::int32_t>(fb.ids[p]);
    if (bits > fb.depth_bits[p] || (bits == fb.depth_bits[p] && t.id < old_id)) {
        fb.depth_bits[p] = bits;
        fb.ids[p] = static_cast<std::uint32_t>(t.id);
    }
}

bool setup_triangle(const SnappedVertex (&in)[3], int width, int height, std::int32_t id,
                    TriangleSetup& out, const SharedDepth* shared) {
    SnappedVertex v[3] = {in[0], in[1], in[2]};
    if (!orient_and_bound(v, width, height, out)) return false;
    out.fits_int32 = true;
    for (int k = 0; k < 3; ++k) {
        setup_edge(v, k, out);
        const std::int64_t wide = out.step_x[k] * (out.i1 - out.i0);
        const std::int64_t tall = out.step_y[k] * (out.j1 - out.j0);
        out.fits_int32 = out.fits_int32 && fits_int32(out.f[k]) && fits_int32(out.f[k] + wide) &&
                         fits_int32(out.f[k] + tall) && fits_int32(out.f[k] + wide + tall);
    }
    if (shared != nullptr) {
        place_depth(shared->plane, out);
        out.d_min = shared->d_min;
        out.d_max = shared->d_max;
    } else {
        setup_depth(v, out);
    }
    out.id = id;
    return true;
}

void Framebuffer::reset(int w, int h) {
    width = w;
    height = h;
    const std::size_t pixels = std::size_t(w) * std::size_t(h) + kPadding;
    // Byte patterns, so that both are plain memsets.
    static_assert(kEmptyDepth == std::int32_t(0x80808080u) && kNoItem == 0xFFFFFFFFu);
    depth_bits.resize(pixels);
    std::memset(depth_bits.data(), 0x80, pixels * sizeof(std::int32_t));
    blocks_x = (w + kBlock - 1) / kBlock;
    coarse.assign(std::size_t(blocks_x) * std::size_t((h + kBlock - 1) / kBlock), -1.0f);
    coarse_max = -1.0f;
    ids.resize(pixels);
    std::memset(ids.data(), 0xFF, pixels * sizeof(std::uint32_t));
}

void rasterize_scalar(const TriangleSetup& t, Framebuffer& fb) {
    for (int j = t.j0; j <= t.j1; ++j) {
        for (int i = t.i0; i <= t.i1; ++i) {
            bool inside = true;
            for (int k = 0; k < 3; ++k) {
                const std::int64_t f = t.f[k] + t.step_x[k] * (i - t.i0) + t.step_y[k] * (j - t.j0);
                inside = inside && f >= 0;
            }
            if (inside) write_pixel(t, i - t.i0, j - t.j0, fb);
        }
    }
}

void render_reference(const ItemSet& items, const ViewConstants& vc, Framebuffer& fb,
                      std::span<const std::uint32_t> order) {
    RC5D_CHECK(order.empty() || order.size() == items.size());
    for (std::size_t n = 0; n < items.size(); ++n) {
        const std::size_t k = order.empty() ? n : order[n];
        ClipVertex corners[3];
        unsigned codes[3];
        for (int c = 0; c < 3; ++c) {
            corners[c] =
                to_clip(vc, items.corner(c, 0)[k], items.corner(c, 1)[k], items.corner(c, 2)[k]);
            codes[c] = outcode(vc, corners[c]);
        }
        const auto id = static_cast<std::int32_t>(items.ids()[k]);
        switch (route(codes[0], codes[1], codes[2])) {
            case Route::kCulled:
                break;
            case Route::kFast: {
                const SnappedVertex snapped[3] = {project(vc, corners[0]), project(vc, corners[1]),
                                                  project(vc, corners[2])};
                TriangleSetup setup;
                if (setup_triangle(snapped, vc.width, vc.height, id, setup)) {
                    rasterize_scalar(setup, fb);
                }
                break;
            }
            case Route::kClip:
                clip_and_draw(vc, corners, id,
                              [&](const TriangleSetup& setup) { rasterize_scalar(setup, fb); });
                break;
        }
    }
}

void resolve(Framebuffer& fb, ItemBuffer& out) {
    out.width = fb.width;
    out.height = fb.height;
    const std::size_t pixels = std::size_t(fb.width) * std::size_t(fb.height);
    if (out.with_depth) {
        out.depth.resize(pixels);
        for (std::size_t p = 0; p < pixels; ++p) {
            const bool empty = fb.ids[p] == kNoItem;
            out.depth[p] = empty ? 1.0f : 1.0f - std::bit_cast<float>(fb.depth_bits[p]);
        }
    } else {
        out.depth.clear();
    }
    fb.hand_ids_to(out);
}

void Framebuffer::take_ids_from(ItemBuffer& out) {
    static_assert(sizeof(std::int32_t) == sizeof(std::uint32_t));
    ids.swap(out.ids);
}

void Framebuffer::hand_ids_to(ItemBuffer& out) {
    ids.resize(std::size_t(width) * std::size_t(height));
    out.ids.swap(ids);
}

}  // namespace rc5d::raster::detail
