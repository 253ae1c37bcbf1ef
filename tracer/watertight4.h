// The watertight test (watertight.h) on four triangles at once, bit for bit
// the scalar test: every lane runs the scalar expressions in the same order
// (IEEE single precision, no fused operations, -ffp-contract=off), and a
// lane whose edge function is exactly zero, which the scalar test redoes in
// double, is handed to the scalar test whole. nearest_hit_step4 then takes
// the lanes' hits in lane order under the scalar tie rule, which gives the
// (t, id) that four nearest_hit_step calls would: a hit the scalar walk
// refuses because an earlier lane lowered tmax is one the tie rule refuses
// here (tests/tracer/watertight4_test.cpp compares them on every ray of
// real scenes, on both 4-lane layers).
#pragma once

#include <cstdint>

#include "scene/scene.h"
#include "tracer/hit.h"
#include "tracer/simd4.h"
#include "tracer/watertight.h"

namespace rc5d::tracer {

// Four triangles in lanes: corner coordinates by axis (a[axis][lane]).
// Lanes past a group's count are never read as hits.
struct Triangle4 {
    float a[3][4], b[3][4], c[3][4];
    std::uint32_t id[4];
};

// Lanes 0..count-1 of `tri` against the ray, as nearest_hit_step would in
// lane order. V: simd::vfloat4 (simd::portable::vfloat4 for the test).
template <typename V = simd::vfloat4>
inline void nearest_hit_step4(const WatertightRay& r, const Triangle4& tri, int count, Hit& best,
                              float& tmax) {
    const V ox = V::broadcast(r.org[r.kx]), oy = V::broadcast(r.org[r.ky]),
            oz = V::broadcast(r.org[r.kz]);
    const V sx = V::broadcast(r.sx), sy = V::broadcast(r.sy), sz = V::broadcast(r.sz);
    // The corners less the origin, along the shear's axes.
    const V Ax = V::load(tri.a[r.kx]) - ox, Ay = V::load(tri.a[r.ky]) - oy,
            Az = V::load(tri.a[r.kz]) - oz;
    const V Bx = V::load(tri.b[r.kx]) - ox, By = V::load(tri.b[r.ky]) - oy,
            Bz = V::load(tri.b[r.kz]) - oz;
    const V Cx = V::load(tri.c[r.kx]) - ox, Cy = V::load(tri.c[r.ky]) - oy,
            Cz = V::load(tri.c[r.kz]) - oz;
    const V ax = Ax - sx * Az, ay = Ay - sy * Az;
    const V bx = Bx - sx * Bz, by = By - sy * Bz;
    const V cx = Cx - sx * Cz, cy = Cy - sy * Cz;
    const V u = cx * by - cy * bx;
    const V v = ax * cy - ay * cx;
    const V w = bx * ay - by * ax;
    const V zero = V::broadcast(0.0f);
    const int lanes = (1 << count) - 1;
    const int exact_zero =
        (equal_mask(u, zero) | equal_mask(v, zero) | equal_mask(w, zero)) & lanes;
    const int negative = less_mask(u, zero) | less_mask(v, zero) | less_mask(w, zero);
    const int positive = less_mask(zero, u) | less_mask(zero, v) | less_mask(zero, w);
    const V det = u + v + w;
    const V t = (u * (sz * Az) + v * (sz * Bz) + w * (sz * Cz)) / det;
    const int in_range =
        less_equal_mask(V::broadcast(r.tmin), t) & less_equal_mask(t, V::broadcast(tmax));
    // det_error_bound, lane by lane.
    const V exA = abs(Ax) + abs(sx * Az), exB = abs(Bx) + abs(sx * Bz), exC = abs(Cx) + abs(sx * Cz);
    const V eyA = abs(Ay) + abs(sy * Az), eyB = abs(By) + abs(sy * Bz), eyC = abs(Cy) + abs(sy * Cz);
    const V sum_x = abs(ax) + abs(bx) + abs(cx);
    const V sum_y = abs(ay) + abs(by) + abs(cy);
    const V bound = V::broadcast(0x1p-21f) * (sum_x * (eyA + eyB + eyC) + sum_y * (exA + exB + exC)) +
                    V::broadcast(0x1p-146f);
    const int not_edge_on = less_mask(bound, abs(det));
    const int hits = lanes & ~exact_zero & ~(negative & positive) & ~equal_mask(det, zero) &
                     in_range & not_edge_on;
    if ((hits | exact_zero) == 0) return;

    float t_lane[4], det_lane[4], v_lane[4], w_lane[4];
    t.store(t_lane);
    det.store(det_lane);
    v.store(v_lane);
    w.store(w_lane);
    const float limit = tmax;  // every lane was tested against the group's tmax
    for (int k = 0; k < count; ++k) {
        float tk, uk, vk;
        if ((exact_zero >> k) & 1) {
            const glm::vec3 a(tri.a[0][k], tri.a[1][k], tri.a[2][k]);
            const glm::vec3 b(tri.b[0][k], tri.b[1][k], tri.b[2][k]);
            const glm::vec3 c(tri.c[0][k], tri.c[1][k], tri.c[2][k]);
            if (!intersect_watertight(r, a, b, c, limit, tk, uk, vk)) continue;
        } else if ((hits >> k) & 1) {
            tk = t_lane[k];
            uk = v_lane[k] / det_lane[k];
            vk = w_lane[k] / det_lane[k];
        } else {
            continue;
        }
        if (best.loses_to(tk, tri.id[k])) {
            best = Hit{tri.id[k], tk, uk, vk};
            tmax = tk;
        }
    }
}

}  // namespace rc5d::tracer
