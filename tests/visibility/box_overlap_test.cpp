// Triangle/box overlap against an independent check: the triangle clipped
// by the box's six closed half-spaces in double (Sutherland-Hodgman); it
// overlaps when something is left. Random cases at many scales, and the
// touching cases that a closed box must count.
#include "visibility/box_overlap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.h"

namespace rc5d::visibility {
namespace {

using rc5d::testing::TestRng;

// What is left of the triangle in the closed box.
std::vector<glm::dvec3> clip_to_box(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                                    const glm::dvec3& lo, const glm::dvec3& hi) {
    std::vector<glm::dvec3> poly = {glm::dvec3(a), glm::dvec3(b), glm::dvec3(c)};
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = 0; side < 2; ++side) {
            // Inside: x >= lo (side 0) or x <= hi (side 1); as s(x) >= 0.
            const auto s = [&](const glm::dvec3& p) {
                return side == 0 ? p[axis] - lo[axis] : hi[axis] - p[axis];
            };
            std::vector<glm::dvec3> out;
            for (std::size_t k = 0; k < poly.size(); ++k) {
                const glm::dvec3& p = poly[k];
                const glm::dvec3& q = poly[(k + 1) % poly.size()];
                const double sp = s(p), sq = s(q);
                if (sp >= 0.0) out.push_back(p);
                if ((sp >= 0.0) != (sq >= 0.0)) {
                    glm::dvec3 x = p + (q - p) * (sp / (sp - sq));
                    x[axis] = side == 0 ? lo[axis] : hi[axis];
                    out.push_back(x);
                }
            }
            poly = std::move(out);
            if (poly.empty()) return poly;
        }
    }
    return poly;
}

bool overlaps_by_clipping(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                          const glm::dvec3& lo, const glm::dvec3& hi) {
    return !clip_to_box(a, b, c, lo, hi).empty();
}

TEST(TriangleBoxOverlap, AgreesWithClippingOnRandomCasesAtManyScales) {
    TestRng rng(21);
    int overlapping = 0, separate = 0;
    for (int n = 0; n < 200000; ++n) {
        const double scale = std::ldexp(1.0, int(rng.below(20)) - 10);
        glm::dvec3 lo, hi;
        for (int k = 0; k < 3; ++k) {
            lo[k] = scale * rng.uniform(-1.0, 0.5);
            hi[k] = lo[k] + scale * rng.uniform(0.01, 1.0);
        }
        glm::vec3 v[3];
        const double spread = scale * (n % 2 ? 0.3 : 2.0);
        const glm::dvec3 centre(scale * rng.uniform(-1.5, 1.5), scale * rng.uniform(-1.5, 1.5),
                                scale * rng.uniform(-1.5, 1.5));
        for (glm::vec3& p : v) {
            p = glm::vec3(centre + spread * glm::dvec3(rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                       rng.uniform(-1, 1)));
        }
        const bool sat = triangle_overlaps_box(v[0], v[1], v[2], lo, hi);
        const bool clip = overlaps_by_clipping(v[0], v[1], v[2], lo, hi);
        ASSERT_EQ(sat, clip) << "case " << n;
        (sat ? overlapping : separate)++;
    }
    // Both answers are common, so neither can be always given.
    EXPECT_GT(overlapping, 5000);
    EXPECT_GT(separate, 30000);
}

TEST(TriangleBoxOverlap, TouchingCountsAndAHairAwayDoesNot) {
    const glm::dvec3 lo(0.0), hi(1.0);
    const float above = std::nextafter(1.0f, 2.0f);
    struct Case {
        const char* what;
        glm::vec3 a, b, c;
        bool overlaps;
    } cases[] = {
        {"a corner on a face", {1, 0.5f, 0.5f}, {2, 0.5f, 0.5f}, {2, 0.7f, 0.5f}, true},
        {"a corner a hair beyond the face",
         {above, 0.5f, 0.5f},
         {2, 0.5f, 0.5f},
         {2, 0.7f, 0.5f},
         false},
        {"lying on a face", {1, -1, -1}, {1, 3, -1}, {1, -1, 3}, true},
        {"a hair above a face", {above, -1, -1}, {above, 3, -1}, {above, -1, 3}, false},
        {"an edge along a box edge", {1, 1, -1}, {1, 1, 2}, {3, 3, 0}, true},
        {"its plane through a box corner", {3, 0, 0}, {0, 3, 0}, {0, 0, 3}, true},
        {"its plane a hair past the corner",
         {3.0001f, 0, 0},
         {0, 3.0001f, 0},
         {0, 0, 3.0001f},
         false},
        {"an edge crossing a box edge", {2, 0, 0.5f}, {0, 2, 0.5f}, {2, 2, 0.5f}, true},
        {"an edge touching a box edge", {2, 0, 0.5f}, {0, 2, 0.5f}, {3, 3, 0.5f}, true},
        {"a needle through the box", {-5, 0.5f, 0.5f}, {5, 0.5f, 0.5f}, {5, 0.5f, 0.5f}, true},
        {"a needle beside the box", {-5, 1.5f, 0.5f}, {5, 1.5f, 0.5f}, {5, 1.5f, 0.5f}, false},
        {"a point inside", {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, true},
        {"around the box, crossing it", {-10, -10, 0.5f}, {10, -10, 0.5f}, {0, 10, 0.5f}, true},
        {"a big triangle beside the box", {-10, -10, 2}, {10, -10, 2}, {0, 10, 2}, false},
        {"cutting only a corner off",
         {0.5f, 1.2f, 1.2f},
         {1.2f, 0.5f, 1.2f},
         {1.2f, 1.2f, 0.5f},
         true},
        {"missing the corner", {1.2f, 1.5f, 1.5f}, {1.5f, 1.2f, 1.5f}, {1.5f, 1.5f, 1.2f}, false},
    };
    for (const Case& c : cases) {
        EXPECT_EQ(triangle_overlaps_box(c.a, c.b, c.c, lo, hi), c.overlaps) << c.what;
        EXPECT_EQ(overlaps_by_clipping(c.a, c.b, c.c, lo, hi), c.overlaps)
            << c.what << " (the reference)";
    }
}

TEST(TriangleBoxOverlap, EdgeAxesSeparateWhatTheBoxAxesAndPlaneCannot) {
    // The triangle's box overlaps the box, and its plane passes through the
    // box, yet the two are apart: only an edge-by-axis direction shows it.
    const glm::dvec3 lo(0.0), hi(1.0);
    const glm::vec3 a(1.2f, -0.5f, 0.5f), b(1.9f, 0.2f, 0.5f), c(1.5f, 0.3f, 3.0f);
    EXPECT_FALSE(overlaps_by_clipping(a, b, c, lo, hi));
    EXPECT_FALSE(triangle_overlaps_box(a, b, c, lo, hi));
}

}  // namespace
}  // namespace rc5d::visibility
