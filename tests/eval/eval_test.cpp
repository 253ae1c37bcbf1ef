// The evaluation (eval/evaluate.h): its figures checked by hand on a
// constructed case, and its power to tell a fine preprocess from a coarse
// one.
#include "eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "eval/report.h"
#include <tbb/global_control.h>
#include "kdtree5d/build.h"
#include "scene/camera.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "tracer/bvh.h"

namespace rc5d::eval {
namespace {

// A back wall at z = -10 (x, y in [-4, 4], ids 0-1) and a frame at z = -5
// (outer square [-2, 2]^2 around a hole [-1, 1]^2, ids 2-9).
scene::Scene wall_with_a_hole() {
    std::vector<glm::vec3> p;
    std::vector<scene::Triangle> t;
    auto quad = [&](float x0, float y0, float x1, float y1, float z) {
        const auto base = std::uint32_t(p.size());
        p.insert(p.end(), {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
        t.push_back({base, base + 1, base + 2});
        t.push_back({base, base + 2, base + 3});
    };
    quad(-4, -4, 4, 4, -10);
    quad(-2, 1, 2, 2, -5);    // top strip
    quad(-2, -2, 2, -1, -5);  // bottom strip
    quad(-2, -1, -1, 1, -5);  // left strip
    quad(1, -1, 2, 1, -5);    // right strip
    return scene::Scene(std::move(p), std::move(t), "wall-with-a-hole");
}

// Six root leaves over the scene's box whose one list holds the frame only:
// the back wall is "falsely excluded" everywhere.
kdtree5d::Tree5D frame_only_tree(const scene::Scene& scene) {
    kdtree5d::Tree5D tree;
    tree.scene_hash = scene.hash();
    tree.triangle_count = scene.triangle_count();
    tree.root_lo = glm::dvec3(scene.bounds().lo) - 1.0;
    tree.root_hi = glm::dvec3(scene.bounds().hi) + 1.0;
    tree.lists = {{2, 3, 4, 5, 6, 7, 8, 9}};
    for (int f = 0; f < 6; ++f) {
        tree.roots[std::size_t(f)] = std::uint32_t(tree.nodes.size());
        tree.nodes.push_back(kdtree5d::Node{});  // a leaf of list 0
    }
    return tree;
}

TEST(Eval, FiguresOfAWallWithAHoleMatchTheHandCount) {
    const scene::Scene scene = wall_with_a_hole();
    const tracer::Bvh bvh(scene);
    const kdtree5d::VisibilityTree tree(scene, frame_only_tree(scene));
    // View 0 looks at the frame and the wall behind it; view 1 looks out of
    // the frame's back, where nothing lies behind the hole.
    const std::vector<scene::Viewpoint> views = {
        {.position = {0, 0, 0}, .direction = {0, 0, -1}, .up = {0, 1, 0}, .fovy_degrees = 60},
        {.position = {0, 0, -7}, .direction = {0, 0, 1}, .up = {0, 1, 0}, .fovy_degrees = 60}};
    EvalConfig config;
    config.width = 40;
    config.height = 30;
    config.measure_speed = false;
    std::vector<GroupAnswers> answers;
    const EvalResult r = evaluate(scene, bvh, tree, views, config, {}, &answers);

    // By hand: in view 0 a ray is answered wrongly exactly when it passes
    // the frame's plane outside the frame (or through the hole) and then
    // meets the back wall: the reference hits the wall, 5D nothing.
    const scene::PinholeCamera camera(views[0], config.width, config.height);
    std::size_t expected_wrong = 0, frame = 0;
    for (int j = 0; j < config.height; ++j) {
        for (int i = 0; i < config.width; ++i) {
            const Ray ray = camera.ray(i, j);
            const double s5 = -5.0 / ray.dir.z, s10 = -10.0 / ray.dir.z;
            const double x5 = ray.dir.x * s5, y5 = ray.dir.y * s5;
            const double x10 = ray.dir.x * s10, y10 = ray.dir.y * s10;
            // No ray runs within rounding of an edge at this size.
            for (double c : {x5, y5}) {
                for (double edge : {1.0, 2.0}) ASSERT_GT(std::abs(std::abs(c) - edge), 1e-4);
            }
            const bool in_outer = std::abs(x5) < 2 && std::abs(y5) < 2;
            const bool in_hole = std::abs(x5) < 1 && std::abs(y5) < 1;
            const bool on_frame = in_outer && !in_hole;
            const bool on_wall = std::abs(x10) < 4 && std::abs(y10) < 4;
            frame += on_frame ? 1 : 0;
            expected_wrong += !on_frame && on_wall ? 1 : 0;
        }
    }
    const std::size_t pixels = std::size_t(config.width * config.height);
    ASSERT_GT(frame, 0u);
    ASSERT_GT(expected_wrong, 0u);
    ASSERT_EQ(r.groups.size(), 2u);
    EXPECT_EQ(r.groups[0].rays, pixels);
    EXPECT_EQ(r.groups[0].wrong, expected_wrong);
    EXPECT_EQ(r.groups[1].wrong, 0u);  // through the hole both miss
    const double s = double(expected_wrong) / double(pixels);
    EXPECT_DOUBLE_EQ(r.error.min, 0.0);
    EXPECT_DOUBLE_EQ(r.error.max, s);
    EXPECT_DOUBLE_EQ(r.error.avg, s / 2);
    EXPECT_DOUBLE_EQ(r.error.std, s / 2);  // population deviation of {0, s}
    EXPECT_EQ(r.views, 2u);
    EXPECT_EQ(r.rays_total, 2 * pixels);
    EXPECT_DOUBLE_EQ(r.tests_naive, 10.0);
    EXPECT_DOUBLE_EQ(r.speedup_5d, r.tests_naive / r.tests_5d);
    EXPECT_GT(r.tests_5d, 0.0);
    EXPECT_LE(r.tests_5d, 8.0);  // never more than the leaf's list

    // The answers behind the figures, and the picture marks exactly the
    // wrong pixels.
    ASSERT_EQ(answers.size(), 2u);
    const tracer::Image picture =
        difference_picture(scene, views[0], config.width, config.height, answers[0], r.rays);
    EXPECT_EQ(picture.width, 2 * config.width + 4);
    std::size_t magenta = 0;
    for (int y = 0; y < config.height; ++y) {
        for (int x = 0; x < config.width; ++x) {
            magenta += picture.at(config.width + 4 + x, y) == tracer::Rgb{255, 0, 255} ? 1 : 0;
        }
    }
    EXPECT_EQ(magenta, expected_wrong);

    // The report carries DESIGN.md's keys with these figures.
    const auto j = eval_json(r);
    EXPECT_EQ(j["rays"], "primary");
    EXPECT_EQ(j["views"], 2);
    EXPECT_DOUBLE_EQ(j["error"]["avg"].get<double>(), s / 2);
    EXPECT_TRUE(j["rays_per_second"]["embree"].is_null());
    EXPECT_TRUE(j["tests_per_ray"].contains("5d"));
    EXPECT_TRUE(j["speedup_vs_naive"].contains("bvh"));
}

TEST(Eval, DiffuseAndRandomRaysComeInOneGroupPerView) {
    const scene::Scene scene = wall_with_a_hole();
    const tracer::Bvh bvh(scene);
    const kdtree5d::VisibilityTree tree(scene, frame_only_tree(scene));
    const std::vector<scene::Viewpoint> views = {
        {.position = {0, 0, 0}, .direction = {0, 0, -1}, .up = {0, 1, 0}, .fovy_degrees = 60}};
    EvalConfig config;
    config.width = config.height = 24;
    config.measure_speed = false;
    config.rays = RayKind::kRandom;
    const EvalResult random = evaluate(scene, bvh, tree, views, config);
    EXPECT_EQ(random.rays_total, 24u * 24u);
    // Rays from in the box: the back wall is hit by some, wrongly missed by 5D.
    EXPECT_GT(random.groups[0].wrong, 0u);

    config.rays = RayKind::kDiffuse;
    const EvalResult diffuse = evaluate(scene, bvh, tree, views, config);
    // One bounce per primary hit: every pixel that hit something.
    std::size_t primary_hits = 0;
    const scene::PinholeCamera camera(views[0], 24, 24);
    for (int j = 0; j < 24; ++j) {
        for (int i = 0; i < 24; ++i) primary_hits += bvh.closest_hit(camera.ray(i, j)).hit();
    }
    EXPECT_EQ(diffuse.rays_total, primary_hits);
    // The same figures again: the bounces are a function of the seed.
    const EvalResult again = evaluate(scene, bvh, tree, views, config);
    EXPECT_EQ(again.groups[0].wrong, diffuse.groups[0].wrong);
    config.seed = 2;
    EXPECT_EQ(evaluate(scene, bvh, tree, views, config).rays_total, primary_hits);
}

TEST(Eval, DiffuseBouncesLeaveOnTheSideTheRayCameFrom) {
    const scene::Scene scene = wall_with_a_hole();
    const tracer::Bvh bvh(scene);
    const Ray primary{{0.5f, 0.5f, 0.0f}, {0.0f, 0.0f, -1.0f}};
    const tracer::Hit hit = bvh.closest_hit(primary);
    ASSERT_TRUE(hit.hit());
    ASSERT_LE(hit.id, 1u);  // the back wall
    double mean_cos = 0.0;
    for (std::uint64_t k = 0; k < 4000; ++k) {
        const auto bounce = diffuse_bounce(scene, primary, hit, 1, k);
        ASSERT_TRUE(bounce);
        ASSERT_GT(bounce->dir.z, 0.0f);  // back towards the eye's side
        EXPECT_NEAR(bounce->org.z, -10.0f, 1e-5f);
        mean_cos += bounce->dir.z / 4000.0;
    }
    // Cosine-weighted: E[cos] = 2/3 (uniform on the hemisphere would give 1/2).
    EXPECT_NEAR(mean_cos, 2.0 / 3.0, 0.02);
    EXPECT_FALSE(diffuse_bounce(scene, primary, tracer::Hit{}, 1, 0));
}

TEST(Eval, SummaryIsMinMaxMeanAndPopulationDeviation) {
    const double values[] = {0.0, 0.1, 0.2, 0.5};
    const Summary s = summarise(values);
    EXPECT_DOUBLE_EQ(s.min, 0.0);
    EXPECT_DOUBLE_EQ(s.max, 0.5);
    EXPECT_DOUBLE_EQ(s.avg, 0.2);
    EXPECT_NEAR(s.std, std::sqrt((0.04 + 0.01 + 0.0 + 0.09) / 4.0), 1e-15);
    const Summary none = summarise({});
    EXPECT_EQ(none.max, 0.0);
}

// A fine preprocess and a deliberately coarse one of the same small scene:
// the evaluation tells them apart.
TEST(Eval, TellsAFinePreprocessFromACoarseOne) {
    const scene::RoomsScene rooms =
        scene::generate_rooms(scene::RoomsConfig{.rooms_x = 1, .rooms_y = 2, .seed = 3, .detail = 1});
    const scene::Scene& scene = rooms.scene;
    const tracer::Bvh bvh(scene);
    kdtree5d::BuildConfig fine;
    fine.max_depth = 6;
    fine.sampling.sample_depth = 4;
    fine.sampling.resolution = 128;
    kdtree5d::BuildConfig coarse = fine;
    coarse.sampling.sample_depth = 0;
    coarse.sampling.resolution = 8;
    coarse.sampling.min_resolution = 8;
    EvalConfig config;
    config.width = config.height = 64;
    config.measure_speed = false;
    const auto error_of = [&](const kdtree5d::BuildConfig& c) {
        const kdtree5d::VisibilityTree tree(scene, kdtree5d::build_tree(scene, c));
        return evaluate(scene, bvh, tree, rooms.views, config).error;
    };
    const Summary f = error_of(fine);
    const Summary c = error_of(coarse);
    std::printf("error: fine avg %.5f max %.5f, coarse avg %.5f max %.5f\n", f.avg, f.max, c.avg,
                c.max);
    EXPECT_LT(f.avg, 0.002);
    EXPECT_GT(c.avg, 3.0 * f.avg);
    EXPECT_GT(c.avg, 0.002);
}

// Every figure but the rates is the same on one thread and on two, run
// after run (the parallel work is over independent rays).
TEST(Eval, FiguresDoNotDependOnTheThreadCount) {
    const scene::RoomsScene rooms =
        scene::generate_rooms(scene::RoomsConfig{.rooms_x = 1, .rooms_y = 2, .seed = 3, .detail = 1});
    const tracer::Bvh bvh(rooms.scene);
    kdtree5d::BuildConfig build;
    build.max_depth = 6;
    build.sampling.sample_depth = 1;
    build.sampling.resolution = 16;
    const kdtree5d::VisibilityTree tree(rooms.scene, kdtree5d::build_tree(rooms.scene, build));
    EvalConfig config;
    config.width = config.height = 48;
    config.measure_speed = false;
    for (const RayKind kind : {RayKind::kPrimary, RayKind::kDiffuse, RayKind::kRandom}) {
        config.rays = kind;
        const auto figures = [&](int threads) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                      std::size_t(threads));
            auto j = eval_json(evaluate(rooms.scene, bvh, tree, rooms.views, config));
            EXPECT_EQ(j["rays_per_second_all_threads"]["threads"], threads);
            j.erase("rays_per_second_all_threads");  // names the thread count
            return j.dump();
        };
        const std::string one = figures(1);
        EXPECT_EQ(one, figures(2)) << ray_kind_name(kind);
        EXPECT_EQ(one, figures(2)) << ray_kind_name(kind);
    }
}

}  // namespace
}  // namespace rc5d::eval
