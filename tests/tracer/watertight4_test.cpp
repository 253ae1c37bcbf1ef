// The four-triangle test (tracer/watertight4.h) against four scalar
// nearest_hit_step calls, bit for bit, on every primary ray of a real
// scene's views and on rays aimed exactly at corners and edge midpoints
// (exact zero edge functions, the scalar test's double fallback), for both
// 4-lane layers, groups of 1 to 4 lanes and a tmax that earlier hits lowered.
#include "tracer/watertight4.h"

#include <gtest/gtest.h>

#include <bit>
#include <vector>

#include "scene/obj.h"
#include "scene/rooms.h"
#include "scene/views.h"
#include "test_support.h"
#include "tracer/nearest_hit.h"
#include "tracer/ray_sets.h"

namespace rc5d::tracer {
namespace {

Triangle4 group_of(const scene::Scene& scene, std::uint32_t first, int count) {
    Triangle4 g{};
    for (int lane = 0; lane < 4; ++lane) {
        g.id[lane] = kNoItem;
        if (lane >= count) continue;
        const std::uint32_t id = first + std::uint32_t(lane);
        const auto v = scene.vertices(id);
        for (int a = 0; a < 3; ++a) {
            g.a[a][lane] = v[0][a];
            g.b[a][lane] = v[1][a];
            g.c[a][lane] = v[2][a];
        }
        g.id[lane] = id;
    }
    return g;
}

bool same(const Hit& x, const Hit& y, float tx, float ty) {
    return x.id == y.id && std::bit_cast<std::uint32_t>(x.t) == std::bit_cast<std::uint32_t>(y.t) &&
           std::bit_cast<std::uint32_t>(x.u) == std::bit_cast<std::uint32_t>(y.u) &&
           std::bit_cast<std::uint32_t>(x.v) == std::bit_cast<std::uint32_t>(y.v) &&
           std::bit_cast<std::uint32_t>(tx) == std::bit_cast<std::uint32_t>(ty);
}

struct Tally {
    std::size_t groups = 0, hits = 0, mismatches = 0;
};

// Walks every triangle of the scene in groups (sizes cycling 4, 3, 2, 1)
// with the ray, the scalar way and with layer V, and compares the running
// nearest hit after every group.
template <typename V>
void compare_on(const scene::Scene& scene, const Ray& ray, Tally& tally) {
    const WatertightRay wray(ray);
    Hit scalar, simd;
    float scalar_tmax = ray.tmax, simd_tmax = ray.tmax;
    int size = 4;
    for (std::uint32_t first = 0; first < scene.triangle_count();) {
        const int count = int(std::min<std::uint32_t>(std::uint32_t(size), scene.triangle_count() - first));
        size = size == 1 ? 4 : size - 1;
        bool degenerate = false;
        for (int lane = 0; lane < count; ++lane) degenerate |= scene.is_degenerate(first + std::uint32_t(lane));
        if (!degenerate) {
            for (int lane = 0; lane < count; ++lane) {
                const auto v = scene.vertices(first + std::uint32_t(lane));
                nearest_hit_step(wray, v[0], v[1], v[2], first + std::uint32_t(lane), scalar,
                                 scalar_tmax);
            }
            nearest_hit_step4<V>(wray, group_of(scene, first, count), count, simd, simd_tmax);
            ++tally.groups;
            if (!same(scalar, simd, scalar_tmax, simd_tmax) && ++tally.mismatches <= 5) {
                ADD_FAILURE() << "group at " << first << ": scalar " << scalar.id << " at "
                              << scalar.t << ", 4-wide " << simd.id << " at " << simd.t;
            }
        }
        first += std::uint32_t(count);
    }
    tally.hits += scalar.hit() ? 1 : 0;
}

std::vector<Ray> rays_of(const scene::Scene& scene, const std::vector<scene::Viewpoint>& views,
                         int size) {
    std::vector<Ray> rays = primary_rays(views, size, size);
    // Exactly at corners and edge midpoints from the first eye: edge
    // functions of exactly zero.
    const glm::vec3 eye(views[0].position);
    for (std::uint32_t id = 0; id < scene.triangle_count(); id += 37) {
        const auto v = scene.vertices(id);
        for (const glm::vec3& target : {v[0], v[1], 0.5f * (v[1] + v[2])}) {
            rays.push_back(Ray{eye, target - eye});
        }
    }
    return rays;
}

void check_scene(const scene::Scene& scene, const std::vector<scene::Viewpoint>& views, int size) {
    Tally portable, native;
    for (const Ray& ray : rays_of(scene, views, size)) {
        compare_on<simd::portable::vfloat4>(scene, ray, portable);
        compare_on<simd::vfloat4>(scene, ray, native);
    }
    std::printf("%zu groups, %zu rays hit\n", native.groups, native.hits);
    EXPECT_EQ(portable.mismatches, 0u);
    EXPECT_EQ(native.mismatches, 0u);
    EXPECT_GT(native.hits, 100u);
}

TEST(Watertight4, EqualsFourScalarStepsOnEveryPrimaryRayOfTheTeapot) {
    const auto obj = rc5d::testing::shared_scene("teapot.obj");
    const auto views = rc5d::testing::shared_scene("teapot.views");
    if (!obj || !views) GTEST_SKIP() << "../shared/scenes/teapot.{obj,views} not found";
    const scene::Scene scene = scene::load_obj(*obj);
    check_scene(scene, {scene::load_views(*views)[0]}, 40);
}

TEST(Watertight4, EqualsFourScalarStepsInTheRooms) {
    const scene::RoomsScene rooms =
        scene::generate_rooms(scene::RoomsConfig{.rooms_x = 1, .rooms_y = 1, .seed = 2, .detail = 1});
    check_scene(rooms.scene, {rooms.views[0]}, 32);
}

}  // namespace
}  // namespace rc5d::tracer
