// The Scene itself (ids, degenerate flags, bounds, hash) and the pinhole
// camera's rays and matrix.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "scene/camera.h"
#include "scene/scene.h"

namespace rc5d::scene {
namespace {

Scene two_triangles(float shift = 0.0f) {
    return Scene({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {shift, 0, 1}}, {{0, 1, 2}, {0, 1, 3}}, "t");
}

TEST(Scene, HashIsStableAndSeesEveryCoordinateAndIndex) {
    EXPECT_EQ(two_triangles().hash(), two_triangles().hash());
    EXPECT_NE(two_triangles().hash(), two_triangles(1e-7f).hash());
    const Scene swapped({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 3}, {0, 1, 2}}, "t");
    EXPECT_NE(two_triangles().hash(), swapped.hash());
    EXPECT_EQ(hash_hex(0x0123456789abcdefull), "0123456789abcdef");
    EXPECT_EQ(hash_hex(two_triangles().hash()).size(), 16u);
}

TEST(Scene, BoundsCoverTrianglesOnlyNotUnusedVertices) {
    const Scene s({{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {100, 100, 100}}, {{0, 1, 2}}, "t");
    EXPECT_EQ(s.bounds().lo, glm::vec3(0, 0, 0));
    EXPECT_EQ(s.bounds().hi, glm::vec3(1, 2, 0));
}

TEST(Scene, ZeroAreaIsDecidedExactly) {
    // Collinear with coordinates that have full 24-bit mantissas: a, 2a
    // and 4a lie on one line through the origin, exactly.
    const glm::vec3 a(0.1f, 0.2f, 0.3f);
    EXPECT_TRUE(is_zero_area(a, 2.0f * a, 4.0f * a));
    EXPECT_FALSE(is_zero_area(a, 2.0f * a, 4.0f * a + glm::vec3(0, 0, 1e-7f)));
    EXPECT_TRUE(is_zero_area(a, a, glm::vec3(5, 5, 5)));
    EXPECT_TRUE(is_zero_area({0, 0, 0}, {1, 1, 1}, {3, 3, 3}));
    EXPECT_TRUE(is_zero_area({1e6f, 1e6f, 0}, {1e6f + 1, 1e6f + 1, 0}, {1e6f + 2, 1e6f + 2, 0}));
    // The smallest nonzero areas are not zero.
    EXPECT_FALSE(is_zero_area({0, 0, 0}, {1, 0, 0}, {0, 1e-30f, 0}));
    EXPECT_FALSE(is_zero_area({1e6f, 1e6f, 0}, {1e6f + 1, 1e6f + 1, 0},
                              {1e6f + 2, std::nextafter(1e6f + 2, 2e6f), 0}));
}

// Camera -------------------------------------------------------------------------

Viewpoint looking_down_minus_z() {
    Viewpoint v;
    v.position = {1, 2, 3};
    v.direction = {0, 0, -2};  // not unit: the camera normalises
    v.up = {0, 1, 1};          // not orthogonal: the camera orthogonalises
    v.fovy_degrees = 90.0;
    return v;
}

TEST(PinholeCamera, PixelCentresMapToTheImagePlaneAsHandComputed) {
    const PinholeCamera camera(looking_down_minus_z(), 4, 2);
    // fovy 90: the image plane at distance 1 spans y in [-1, 1], x in [-2, 2].
    // Pixel (0, 0) is top left: centre at x = -2 + 0.5 * 4/4 * ..., i.e.
    // x = (2 * 0.5 / 4 - 1) * 2 = -1.5, y = (1 - 2 * 0.5 / 2) * 1 = 0.5.
    const glm::dvec3 d = camera.direction(0.5, 0.5);
    EXPECT_NEAR(d.x, -1.5, 1e-15);
    EXPECT_NEAR(d.y, 0.5, 1e-15);
    EXPECT_NEAR(d.z, -1.0, 1e-15);
    const Ray r = camera.ray(3, 1);  // bottom right: x = 1.5, y = -0.5
    const glm::dvec3 expected = glm::normalize(glm::dvec3(1.5, -0.5, -1.0));
    EXPECT_NEAR(r.dir.x, expected.x, 1e-7);
    EXPECT_NEAR(r.dir.y, expected.y, 1e-7);
    EXPECT_NEAR(r.dir.z, expected.z, 1e-7);
    EXPECT_EQ(r.org, glm::vec3(1, 2, 3));
    EXPECT_NEAR(glm::length(glm::dvec3(r.dir)), 1.0, 1e-7);
}

TEST(PinholeCamera, ClipMatrixPutsEveryPixelRayOnItsPixelCentre) {
    Viewpoint v;
    v.position = {0.5, -3, 1.5};
    v.direction = {0.3, 1, -0.2};
    v.up = {0, 0, 1};
    v.fovy_degrees = 60;
    const int w = 7, h = 5;
    const PinholeCamera camera(v, w, h);
    const glm::dmat4 clip = camera.world_to_clip(0.1, 100.0);
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            const glm::dvec3 p = camera.eye() + 7.0 * camera.direction(i + 0.5, j + 0.5);
            const glm::dvec4 c = clip * glm::dvec4(p, 1.0);
            ASSERT_GT(c.w, 0.0);
            // OpenGL viewport: window x = (ndc + 1) / 2 * W, window y from the bottom.
            const double wx = (c.x / c.w + 1.0) * 0.5 * w;
            const double wy = (c.y / c.w + 1.0) * 0.5 * h;
            EXPECT_NEAR(wx, i + 0.5, 1e-9);
            EXPECT_NEAR(wy, h - (j + 0.5), 1e-9);
            EXPECT_GT(c.z / c.w, -1.0);
            EXPECT_LT(c.z / c.w, 1.0);
        }
    }
    // The near and far planes land on clip z = -w and z = w.
    const glm::dvec4 n = clip * glm::dvec4(camera.eye() + 0.1 * camera.forward(), 1.0);
    const glm::dvec4 f = clip * glm::dvec4(camera.eye() + 100.0 * camera.forward(), 1.0);
    EXPECT_NEAR(n.z / n.w, -1.0, 1e-12);
    EXPECT_NEAR(f.z / f.w, 1.0, 1e-12);
}

}  // namespace
}  // namespace rc5d::scene
