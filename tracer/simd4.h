// Four-lane float vectors for the BVH's box tests and the four-triangle
// test (watertight4.h): SSE2 (the x86-64
// baseline, no dispatch needed) where available, plain arrays elsewhere.
// Both compute each lane exactly as the scalar expression would (IEEE
// single precision, no fused operations; min/max return the second operand
// when either is NaN or both are zeros, as minps/maxps do). Both are always
// compiled, in namespaces of their own, so that tests/tracer/simd4_test.cpp
// holds the portable one against SSE2 lane by lane on every machine that
// has SSE2; `vfloat4` names the one the BVH uses. (Highway is not used
// here: its static baseline target on x86-64 is scalar, and the BVH needs no
// run-time dispatch for 4 lanes that SSE2 always has.)
#pragma once

#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#define RC5D_SIMD4_SSE2 1
#else
#define RC5D_SIMD4_SSE2 0
#endif

namespace rc5d::tracer::simd {

#if RC5D_SIMD4_SSE2

namespace sse2 {

struct vfloat4 {
    __m128 v;
    static vfloat4 load(const float* p) { return {_mm_loadu_ps(p)}; }
    static vfloat4 broadcast(float x) { return {_mm_set1_ps(x)}; }
    friend vfloat4 operator+(vfloat4 a, vfloat4 b) { return {_mm_add_ps(a.v, b.v)}; }
    friend vfloat4 operator-(vfloat4 a, vfloat4 b) { return {_mm_sub_ps(a.v, b.v)}; }
    friend vfloat4 operator*(vfloat4 a, vfloat4 b) { return {_mm_mul_ps(a.v, b.v)}; }
    friend vfloat4 operator/(vfloat4 a, vfloat4 b) { return {_mm_div_ps(a.v, b.v)}; }
    // |a|: the sign bit cleared, as std::abs does (NaN stays NaN).
    friend vfloat4 abs(vfloat4 a) { return {_mm_andnot_ps(_mm_set1_ps(-0.0f), a.v)}; }
    friend vfloat4 min(vfloat4 a, vfloat4 b) { return {_mm_min_ps(a.v, b.v)}; }
    friend vfloat4 max(vfloat4 a, vfloat4 b) { return {_mm_max_ps(a.v, b.v)}; }
    // Bit i set where a[i] <= b[i].
    friend int less_equal_mask(vfloat4 a, vfloat4 b) {
        return _mm_movemask_ps(_mm_cmple_ps(a.v, b.v));
    }
    // Bit i set where a[i] < b[i], a[i] == b[i], a[i] > b[i] (false for NaN).
    friend int less_mask(vfloat4 a, vfloat4 b) { return _mm_movemask_ps(_mm_cmplt_ps(a.v, b.v)); }
    friend int equal_mask(vfloat4 a, vfloat4 b) {
        return _mm_movemask_ps(_mm_cmpeq_ps(a.v, b.v));
    }
    void store(float* p) const { _mm_storeu_ps(p, v); }
};

}  // namespace sse2

#endif

namespace portable {

struct vfloat4 {
    float v[4];
    static vfloat4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
    static vfloat4 broadcast(float x) { return {{x, x, x, x}}; }
    template <typename F>
    static vfloat4 zip(vfloat4 a, vfloat4 b, F f) {
        return {{f(a.v[0], b.v[0]), f(a.v[1], b.v[1]), f(a.v[2], b.v[2]), f(a.v[3], b.v[3])}};
    }
    friend vfloat4 operator+(vfloat4 a, vfloat4 b) {
        return zip(a, b, [](float x, float y) { return x + y; });
    }
    friend vfloat4 operator-(vfloat4 a, vfloat4 b) {
        return zip(a, b, [](float x, float y) { return x - y; });
    }
    friend vfloat4 operator*(vfloat4 a, vfloat4 b) {
        return zip(a, b, [](float x, float y) { return x * y; });
    }
    friend vfloat4 operator/(vfloat4 a, vfloat4 b) {
        return zip(a, b, [](float x, float y) { return x / y; });
    }
    friend vfloat4 abs(vfloat4 a) {
        return zip(a, a, [](float x, float) { return std::fabs(x); });
    }
    friend vfloat4 min(vfloat4 a, vfloat4 b) {
        return zip(a, b, [](float x, float y) { return x < y ? x : y; });
    }
    friend vfloat4 max(vfloat4 a, vfloat4 b) {
        return zip(a, b, [](float x, float y) { return x > y ? x : y; });
    }
    friend int less_equal_mask(vfloat4 a, vfloat4 b) {
        int m = 0;
        for (int i = 0; i < 4; ++i) m |= (a.v[i] <= b.v[i]) << i;
        return m;
    }
    friend int less_mask(vfloat4 a, vfloat4 b) {
        int m = 0;
        for (int i = 0; i < 4; ++i) m |= (a.v[i] < b.v[i]) << i;
        return m;
    }
    friend int equal_mask(vfloat4 a, vfloat4 b) {
        int m = 0;
        for (int i = 0; i < 4; ++i) m |= (a.v[i] == b.v[i]) << i;
        return m;
    }
    void store(float* p) const {
        for (int i = 0; i < 4; ++i) p[i] = v[i];
    }
};

}  // namespace portable

#if RC5D_SIMD4_SSE2
using sse2::vfloat4;
#else
using portable::vfloat4;
#endif

}  // namespace rc5d::tracer::simd
