// Watertight ray/triangle intersection (Woop, Benthin and Wald 2013,
// "Watertight Ray/Triangle Intersection", JCGT 2(1)).
//
// The ray is sheared so that it runs along +z through the origin; the 2D
// edge functions of the sheared triangle then decide the hit. An edge shared
// by two triangles gets the same edge function (with opposite sign) in both,
// so a ray through the edge hits at least one of them: no ray slips between
// the triangles of a closed mesh. When an edge function is exactly zero it
// is recomputed in double, where the product of two floats is exact, so the
// sign is right even then. No back-face culling: rays hit both sides.
//
// A ray in, or within rounding of, the triangle's plane sees the triangle
// edge on: its three edge functions are rounding noise that may all take one
// sign, and the t computed from them is noise too, possibly far outside the
// triangle. Such "hits" are refused: the determinant (the sum of the edge
// functions) must exceed a bound on its rounding error (see det_error_bound),
// so that every hit reported lies on the triangle, which the BVH's boxes
// rely on to agree with the naive loop on every ray.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/vec3.hpp>

#include "common/axis.h"
#include "common/ray.h"

namespace rc5d::tracer {

// The per-ray part of the test, computed once per ray.
struct WatertightRay {
    glm::vec3 org;
    int kx, ky, kz;  // kz: the axis of largest |dir|; kx, ky keep the winding
    float sx, sy, sz;
    float tmin;

    explicit WatertightRay(const Ray& ray) : org(ray.org), tmin(ray.tmin) {
        const glm::vec3 a(std::abs(ray.dir.x), std::abs(ray.dir.y), std::abs(ray.dir.z));
        kz = largest_axis(a.x, a.y, a.z);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        if (ray.dir[kz] < 0.0f) {
            const int swap = kx;
            kx = ky;
            ky = swap;
        }
        sx = ray.dir[kx] / ray.dir[kz];
        sy = ray.dir[ky] / ray.dir[kz];
        sz = 1.0f / ray.dir[kz];
    }
};

// A bound on the rounding error of the determinant u + v + w, first order in
// the unit roundoff. Each sheared coordinate, px = P[kx] - sx * P[kz] for a
// corner P, carries an error of a few ulps of ex(P) = |P[kx]| + |sx P[kz]|
// (from P - org, from sx, and from the product and difference); an edge
// function such as u = cx * by - cy * bx then errs by about
// |cx| ey(B) + ex(C) |by| + |cy| ex(B) + ey(C) |bx|, plus its own product
// rounding, which these terms cover. Summed over the three edges these are
// the cross terms of (sum |px|)(sum ey) + (sum |py|)(sum ex), which bound
// them with two products. The factor 8 ulps leaves a margin over the 4 to 5
// that the operation count gives. Products below FLT_MIN lose relative
// precision, so 8 subnormal ulps are added: a ray that runs a subnormal
// distance beside a plane would otherwise escape the bound. Only near
// edge-on views reach it: for a triangle of size s at distance D seen at
// angle a, |det| ~ s^2 sin a while the bound is ~ 100 s D 2^-24, so hits with
// s sin a / D above about 10^-5 are never refused.
inline float det_error_bound(const WatertightRay& r, const glm::vec3& A, const glm::vec3& B,
                             const glm::vec3& C, float ax, float ay, float bx, float by, float cx,
                             float cy) {
    const auto ex = [&](const glm::vec3& P) {
        return std::abs(P[r.kx]) + std::abs(r.sx * P[r.kz]);
    };
    const auto ey = [&](const glm::vec3& P) {
        return std::abs(P[r.ky]) + std::abs(r.sy * P[r.kz]);
    };
    const float sum_x = std::abs(ax) + std::abs(bx) + std::abs(cx);
    const float sum_y = std::abs(ay) + std::abs(by) + std::abs(cy);
    return 0x1p-21f * (sum_x * (ey(A) + ey(B) + ey(C)) + sum_y * (ex(A) + ex(B) + ex(C))) +
           0x1p-146f;
}

// Tests the triangle (a, b, c) against the ray for tmin <= t <= tmax. On a
// hit, writes t and the barycentrics of b and c and returns true.
// kRefuseEdgeOn = false leaves out the refusal of edge-on hits (see above):
// only the benchmark that measures what the refusal costs asks for that.
template <bool kRefuseEdgeOn = true>
inline bool intersect_watertight(const WatertightRay& r, const glm::vec3& a, const glm::vec3& b,
                                 const glm::vec3& c, float tmax, float& t_out, float& u_out,
                                 float& v_out) {
    const glm::vec3 A = a - r.org;
    const glm::vec3 B = b - r.org;
    const glm::vec3 C = c - r.org;
    const float ax = A[r.kx] - r.sx * A[r.kz];
    const float ay = A[r.ky] - r.sy * A[r.kz];
    const float bx = B[r.kx] - r.sx * B[r.kz];
    const float by = B[r.ky] - r.sy * B[r.kz];
    const float cx = C[r.kx] - r.sx * C[r.kz];
    const float cy = C[r.ky] - r.sy * C[r.kz];

    float u = cx * by - cy * bx;
    float v = ax * cy - ay * cx;
    float w = bx * ay - by * ax;
    if (u == 0.0f || v == 0.0f || w == 0.0f) [[unlikely]] {
        u = float(double(cx) * double(by) - double(cy) * double(bx));
        v = float(double(ax) * double(cy) - double(ay) * double(cx));
        w = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return false;
    const float det = u + v + w;
    if (det == 0.0f) return false;

    const float az = r.sz * A[r.kz];
    const float bz = r.sz * B[r.kz];
    const float cz = r.sz * C[r.kz];
    const float t = (u * az + v * bz + w * cz) / det;
    if (!(t >= r.tmin && t <= tmax)) return false;
    // Last, so that only hits that would count pay for it (t is noise when
    // this refuses, but refused either way).
    if constexpr (kRefuseEdgeOn) {
        if (!(std::abs(det) > det_error_bound(r, A, B, C, ax, ay, bx, by, cx, cy))) return false;
    }
    t_out = t;
    u_out = v / det;
    v_out = w / det;
    return true;
}

}  // namespace rc5d::tracer
