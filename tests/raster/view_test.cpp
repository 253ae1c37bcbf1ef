// The views' matrices against DESIGN.md's pixel definitions: the line
// through each pixel centre of the view is the ray DESIGN.md defines for
// that pixel, and depth runs from the near to the far end.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "raster/view.h"
#include "test_support.h"

namespace rc5d::raster {
namespace {

// The world points at ndc depth z on the line of sight of pixel (i, j).
glm::dvec3 unproject(const View& view, int i, int j, double z) {
    const double x = 2.0 * (i + 0.5) / view.width - 1.0;
    const double y = 1.0 - 2.0 * (j + 0.5) / view.height;
    const glm::dvec4 p = glm::inverse(view.world_to_clip) * glm::dvec4(x, y, z, 1.0);
    return glm::dvec3(p) / p.w;
}

// Both points on the line of sight lie on the pixel's ray, at its tmin (ndc
// z = -1) and at its tmax (ndc z = +1).
void expect_view_matches_rays(const View& view, auto pixel_ray, double tolerance) {
    for (int j = 0; j < view.height; ++j) {
        for (int i = 0; i < view.width; ++i) {
            const Ray ray = pixel_ray(i, j);
            const glm::dvec3 o(ray.org), d(ray.dir);
            const glm::dvec3 near = unproject(view, i, j, -1.0);
            const glm::dvec3 far = unproject(view, i, j, 1.0);
            const glm::dvec3 want_near = o + double(ray.tmin) * d;
            const glm::dvec3 want_far = o + double(ray.tmax) * d;
            ASSERT_LT(glm::length(near - want_near), tolerance) << i << "," << j;
            ASSERT_LT(glm::length(far - want_far), tolerance * 100) << i << "," << j;
        }
    }
}

TEST(PointSampleView, EveryPixelIsTheRayDesignMdDefines) {
    rc5d::testing::TestRng rng(1);
    for (int face = 0; face < 6; ++face) {
        PointSampleView s;
        s.origin = {0.5, -1.25, 3.0};
        s.face = DirectionFace{face};
        s.u0 = rng.uniform(-1, 0);
        s.u1 = s.u0 + rng.uniform(0.1, 1);
        s.v0 = rng.uniform(-1, 0);
        s.v1 = s.v0 + rng.uniform(0.1, 1);
        s.near = 0.01;
        s.far = 50.0;
        const int w = 16 + face, h = 9 + 2 * face;
        expect_view_matches_rays(
            s.view(w, h), [&](int i, int j) { return s.pixel_ray(i, j, w, h); }, 1e-5);
    }
}

TEST(PointSampleView, PixelRayIsAsDesignMdWritesIt) {
    // Face -Y (3): axis 1, sign -1, u along z, v along x.
    PointSampleView s;
    s.origin = {1, 2, 3};
    s.face = DirectionFace{3};
    s.u0 = -0.5;
    s.u1 = 0.5;
    s.v0 = 0.0;
    s.v1 = 1.0;
    const Ray r = s.pixel_ray(1, 0, 4, 2);  // u = -0.5 + 1.5 / 4, v = 0.5 / 2
    EXPECT_EQ(r.dir, glm::vec3(0.25f, -1.0f, -0.125f));
    EXPECT_EQ(r.org, glm::vec3(1, 2, 3));
}

TEST(AreaSampleView, EveryPixelIsTheRayDesignMdDefines) {
    rc5d::testing::TestRng rng(2);
    for (int face = 0; face < 6; ++face) {
        for (int normal = 0; normal < 3; ++normal) {
            AreaSampleView s;
            s.box_lo = {-1.0, 0.5, 2.0};
            s.box_hi = {0.5, 1.5, 4.0};
            s.normal_axis = normal;
            s.face = DirectionFace{face};
            s.u = rng.uniform(-1, 1);
            s.v = rng.uniform(-1, 1);
            // The face the rays leave through: the side d points to.
            const double dn = s.face.direction(s.u, s.v)[normal];
            if (dn == 0.0) continue;
            s.high_side = dn > 0.0;
            s.far = 20.0;
            const int w = 12, h = 7;
            expect_view_matches_rays(
                s.view(w, h), [&](int i, int j) { return s.pixel_ray(i, j, w, h); }, 1e-5);
        }
    }
}

TEST(AreaSampleView, PixelRayStartsOnTheFaceAsDesignMdWritesIt) {
    AreaSampleView s;
    s.box_lo = {0, 0, 0};
    s.box_hi = {4, 2, 8};
    s.normal_axis = 2;  // the face z = 8; i runs along x, j along y
    s.high_side = true;
    s.face = DirectionFace{4};  // +Z: u along x, v along y
    s.u = 0.5;
    s.v = -0.25;
    const Ray r = s.pixel_ray(1, 3, 4, 4);
    EXPECT_EQ(r.org, glm::vec3(1.5f, 1.75f, 8.0f));
    EXPECT_EQ(r.dir, glm::vec3(0.5f, -0.25f, 1.0f));
    EXPECT_EQ(r.tmin, 0.0f);
}

TEST(CameraView, EveryPixelIsTheCamerasPrimaryRay) {
    scene::Viewpoint vp;
    vp.position = {1, 2, 3};
    vp.direction = {0.2, -1, 0.1};
    vp.up = {0, 0, 1};
    vp.fovy_degrees = 50;
    const scene::PinholeCamera camera(vp, 20, 14);
    const View view = camera_view(camera, 0.1, 100.0);
    for (int j = 0; j < 14; ++j) {
        for (int i = 0; i < 20; ++i) {
            const glm::dvec3 a = unproject(view, i, j, -1.0), b = unproject(view, i, j, 1.0);
            const glm::dvec3 along = glm::normalize(b - a);
            const glm::dvec3 want = glm::normalize(glm::dvec3(camera.ray(i, j).dir));
            ASSERT_GT(glm::dot(along, want), 1.0 - 1e-12) << i << "," << j;
            // The line passes through the eye.
            const glm::dvec3 eye_offset = glm::dvec3(camera.eye()) - a;
            ASSERT_LT(glm::length(eye_offset - glm::dot(eye_offset, along) * along), 1e-9);
        }
    }
}

}  // namespace
}  // namespace rc5d::raster
