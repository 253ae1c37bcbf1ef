// The BVH's two 4-lane layers (tracer/simd4.h) against the scalar
// expressions they stand for, lane by lane and bit for bit, on ordinary,
// signed-zero, infinite and NaN inputs: the portable layer is what a
// machine without SSE2 would run, so it is held against SSE2 here.
#include "tracer/simd4.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "test_support.h"

namespace rc5d::tracer::simd {
namespace {

using rc5d::testing::TestRng;

std::uint32_t bits(float x) {
    std::uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// Inputs: random values of many magnitudes, and the awkward ones.
std::vector<float> inputs() {
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> v = {0.0f,
                            -0.0f,
                            1.0f,
                            -1.0f,
                            inf,
                            -inf,
                            nan,
                            -nan,
                            std::numeric_limits<float>::denorm_min(),
                            std::numeric_limits<float>::max(),
                            -std::numeric_limits<float>::max()};
    TestRng rng(31);
    for (int n = 0; n < 200; ++n) {
        v.push_back(float(std::ldexp(rng.uniform(-1, 1), int(rng.below(60)) - 30)));
    }
    return v;
}

// Every operation of one layer on lanes (a[0..3], b[0..3]): the results'
// bits, then the mask.
template <typename V>
std::vector<std::uint32_t> apply(const float* a, const float* b) {
    const V x = V::load(a), y = V::load(b);
    std::vector<std::uint32_t> out;
    for (const V& r :
         {x + y, x - y, x * y, min(x, y), max(x, y), V::broadcast(a[1]), x / y, abs(x)}) {
        float lanes[4];
        r.store(lanes);
        for (const float f : lanes) out.push_back(bits(f));
    }
    out.push_back(std::uint32_t(less_equal_mask(x, y)));
    out.push_back(std::uint32_t(less_mask(x, y)));
    out.push_back(std::uint32_t(equal_mask(x, y)));
    return out;
}

// What each lane of each operation must be: the scalar expression.
std::vector<std::uint32_t> scalar(const float* a, const float* b) {
    std::vector<std::uint32_t> out;
    for (int op = 0; op < 8; ++op) {
        for (int i = 0; i < 4; ++i) {
            const float x = a[i], y = b[i];
            const float r = op == 0   ? x + y
                            : op == 1 ? x - y
                            : op == 2 ? x * y
                            : op == 3 ? (x < y ? x : y)
                            : op == 4 ? (x > y ? x : y)
                            : op == 5 ? a[1]
                            : op == 6 ? x / y
                                      : std::abs(x);
            out.push_back(bits(r));
        }
    }
    int le = 0, lt = 0, eq = 0;
    for (int i = 0; i < 4; ++i) {
        le |= (a[i] <= b[i]) << i;
        lt |= (a[i] < b[i]) << i;
        eq |= (a[i] == b[i]) << i;
    }
    for (const int mask : {le, lt, eq}) out.push_back(std::uint32_t(mask));
    return out;
}

TEST(Simd4, EveryLayerIsTheScalarExpressionBitForBit) {
    const std::vector<float> v = inputs();
    TestRng rng(32);
    for (int n = 0; n < 20000; ++n) {
        float a[4], b[4];
        for (int i = 0; i < 4; ++i) {
            a[i] = v[rng.below(std::uint32_t(v.size()))];
            b[i] = v[rng.below(std::uint32_t(v.size()))];
        }
        const auto want = scalar(a, b);
        // NaN results may differ in payload between the scalar and vector
        // units; compare NaN as NaN.
        const auto same = [](const std::vector<std::uint32_t>& got,
                             const std::vector<std::uint32_t>& expected) {
            for (std::size_t k = 0; k < got.size(); ++k) {
                float g, e;
                std::memcpy(&g, &got[k], 4);
                std::memcpy(&e, &expected[k], 4);
                const bool nan_both = k + 3 < got.size() && std::isnan(g) && std::isnan(e);
                if (got[k] != expected[k] && !nan_both) return false;
            }
            return true;
        };
        ASSERT_TRUE(same(apply<portable::vfloat4>(a, b), want)) << "portable, case " << n;
#if RC5D_SIMD4_SSE2
        ASSERT_TRUE(same(apply<sse2::vfloat4>(a, b), want)) << "sse2, case " << n;
#endif
    }
}

}  // namespace
}  // namespace rc5d::tracer::simd
