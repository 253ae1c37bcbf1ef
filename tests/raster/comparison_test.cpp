// The rasteriser held against exact ray casting (the BVH) for the ray
// DESIGN.md defines for every pixel: every pixel agrees or its disagreement
// is explained (pixel_check.h); the test prints the statistics. OpenGL
// rendering the same requests is gl_differential_test.cpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "pixel_check.h"
#include "raster/soft_renderer.h"
#include "sample_views.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "tracer/bvh.h"


namespace rc5d::raster {
namespace {

using rc5d::testing::TestRng;
using rc5d::testing::TestView;

struct Tally {
    std::size_t views = 0, pixels = 0, covered = 0, agree = 0, edge = 0, depth = 0, unexplained = 0;

    void print(const char* what) const {
        std::printf(
            "%-28s %4zu views %9zu pixels %9zu covered: agree %.5f, explained by edge "
            "%zu, by depth %zu, unexplained %zu\n",
            what, views, pixels, covered, covered ? double(agree) / double(covered) : 1.0, edge,
            depth, unexplained);
    }
    Tally& operator+=(const Tally& o) {
        views += o.views;
        pixels += o.pixels;
        covered += o.covered;
        agree += o.agree;
        edge += o.edge;
        depth += o.depth;
        unexplained += o.unexplained;
        return *this;
    }
};

// Compares `got` with `truth` pixel by pixel; records the disagreements and
// fails the test for any that is not explained.
Tally compare(const scene::Scene& s, const TestView& view, const ItemBuffer& got,
              const std::vector<std::uint32_t>& truth, const std::string& what) {
    const rc5d::testing::PixelCheck check(s, view.view);
    Tally tally;
    tally.views = 1;
    int reported = 0;
    for (int j = 0; j < view.view.height; ++j) {
        for (int i = 0; i < view.view.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(view.view.width) + std::size_t(i);
            const std::uint32_t a = got.ids[p], b = truth[p];
            ++tally.pixels;
            if (a == kNoItem && b == kNoItem) continue;
            ++tally.covered;
            if (a == b) {
                ++tally.agree;
                continue;
            }
            std::string why;
            if (check.explained(a, b, i, j, &why)) {
                ++(why == "edge" ? tally.edge : tally.depth);
                continue;
            }
            ++tally.unexplained;
            if (reported++ < 3) {
                ADD_FAILURE() << what << " " << view.name << ": pixel " << i << "," << j << " soft "
                              << a << " vs " << b << " (edge distances "
                              << (a != kNoItem ? check.edge_distance(a, i, j) : -1) << ", "
                              << (b != kNoItem ? check.edge_distance(b, i, j) : -1)
                              << " px; depths " << (a != kNoItem ? check.depth(a, i, j) : -1)
                              << ", " << (b != kNoItem ? check.depth(b, i, j) : -1) << ")";
            }
        }
    }
    return tally;
}

struct NamedScene {
    std::string name;
    scene::Scene scene;
    std::vector<scene::Viewpoint> viewpoints;
};

std::vector<NamedScene> comparison_scenes() {
    std::vector<NamedScene> scenes;
    scene::RoomsScene rooms = scene::generate_rooms({});
    scenes.push_back({"rooms", std::move(rooms.scene), rooms.views});
    for (const char* name :
         {"oa_dm1", "oa_dm2", "oa_dm5", "islandctf", "stanford-bunny", "teapot"}) {
        const auto path = rc5d::testing::shared_scene(std::string(name) + ".obj");
        if (!path) continue;
        scenes.push_back({name, scene::load_obj(*path),
                          scene::load_views(path->parent_path() / (std::string(name) + ".views"))});
    }
    if (scenes.size() == 1) {
        std::printf("shared scenes not found in %s: comparing on the rooms scene only\n",
                    rc5d::testing::shared_scenes_dir().c_str());
    }
    return scenes;
}

// `count` views of a scene: its real viewpoints, point-samples and
// area-samples of random cells, at sizes from 32 to `max_size`.
std::vector<TestView> views_of(const NamedScene& s, TestRng& rng, int count, int max_size) {
    std::vector<TestView> views;
    std::vector<int> sizes;
    for (int size = 32; size <= max_size; size *= 2) sizes.push_back(size);
    for (int k = 0; k < count; ++k) {
        const int w = sizes[rng.below(std::uint32_t(sizes.size()))];
        const int h = k % 4 == 0 ? w : sizes[rng.below(std::uint32_t(sizes.size()))];
        switch (k % 3) {
            case 0:
                views.push_back(rc5d::testing::camera_test_view(
                    s.scene, s.viewpoints[std::size_t(k / 3) % s.viewpoints.size()], w, h,
                    "view " + std::to_string(k / 3)));
                break;
            case 1:
                views.push_back(rc5d::testing::point_sample_test_view(s.scene, rng, w, h));
                break;
            default:
                views.push_back(rc5d::testing::area_sample_test_view(s.scene, rng, w, h));
        }
    }
    return views;
}

TEST(SoftVsRayCasting, EveryPixelIsTheBvhAnswerForItsRayOrExplained) {
    TestRng rng(71);
    SoftRenderer soft;
    Tally total;
    for (const NamedScene& s : comparison_scenes()) {
        const ItemSet items(s.scene);
        const tracer::Bvh bvh(s.scene);
        Tally scene_tally;
        for (const TestView& view : views_of(s, rng, 18, 256)) {
            ItemBuffer got;
            soft.render(items, view.view, got);
            std::vector<std::uint32_t> truth(got.ids.size());
            for (int j = 0; j < view.view.height; ++j) {
                for (int i = 0; i < view.view.width; ++i) {
                    truth[std::size_t(j) * std::size_t(view.view.width) + std::size_t(i)] =
                        bvh.closest_hit(view.pixel_ray(i, j)).id;
                }
            }
            scene_tally += compare(s.scene, view, got, truth, s.name);
        }
        scene_tally.print(("soft vs bvh " + s.name).c_str());
        total += scene_tally;
    }
    total.print("soft vs bvh, all");
    EXPECT_EQ(total.unexplained, 0u);
}


}  // namespace
}  // namespace rc5d::raster
