// SoftRenderer: the fill rule and exact coverage, order independence,
// bit-identical results for every compiled SIMD target and the scalar
// reference, robustness on hostile triangles, and the item summaries.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cstring>
#include <map>
#include <numeric>
#include <thread>

#include <glm/common.hpp>
#include <glm/matrix.hpp>

#include "raster/detail/soft_common.h"
#include "raster/detail/soft_kernels.h"
#include "raster/soft_renderer.h"
#include "sample_views.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"

namespace rc5d::raster {
namespace {

using rc5d::testing::TestRng;

// A view in which world x, y are window coordinates (rows down, pixel
// (i, j)'s centre at (i + 0.5, j + 0.5)) and z in [-1, 1] is ndc depth.
View window_view(int w, int h) {
    View v;
    v.width = w;
    v.height = h;
    v.world_to_clip = glm::dmat4(0.0);
    v.world_to_clip[0][0] = 2.0 / w;
    v.world_to_clip[3][0] = -1.0;
    v.world_to_clip[1][1] = -2.0 / h;
    v.world_to_clip[3][1] = 1.0;
    v.world_to_clip[2][2] = 1.0;
    v.world_to_clip[3][3] = 1.0;
    return v;
}

// A triangle soup under construction, each triangle with corners of its own.
struct Soup {
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;

    void add(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        const auto i = std::uint32_t(positions.size());
        positions.insert(positions.end(), {a, b, c});
        triangles.push_back({i, i + 1, i + 2});
    }
    [[nodiscard]] scene::Scene scene(const std::string& name) && {
        return scene::Scene(std::move(positions), std::move(triangles), name);
    }
};

// How many of the triangles cover each pixel, each rendered alone.
std::vector<int> coverage(const scene::Scene& s, const View& view, SoftRenderer& renderer) {
    std::vector<int> count(std::size_t(view.width) * std::size_t(view.height), 0);
    ItemBuffer out;
    for (std::uint32_t id = 0; id < s.triangle_count(); ++id) {
        const std::uint32_t one[] = {id};
        renderer.render(s, one, view, out);
        for (std::size_t p = 0; p < count.size(); ++p) count[p] += out.ids[p] == id ? 1 : 0;
    }
    return count;
}

// Triangle 0 of `s` alone in an 8 x 8 window view.
ItemBuffer render_8x8(const scene::Scene& s) {
    SoftRenderer renderer;
    ItemBuffer out;
    const std::uint32_t ids[] = {0};
    renderer.render(s, ids, window_view(8, 8), out);
    return out;
}

TEST(SoftFillRule, TopAndLeftEdgesThroughPixelCentresAreInsideOthersAreNot) {
    // Corners on pixel centres: (0,0), (4,0), (0,4) in pixel units. The top
    // edge (y = 0) and the left edge (x = 0) keep their centres; the
    // hypotenuse (i + j = 4) does not: pixels with i + j <= 3 remain.
    for (bool flip : {false, true}) {
        std::vector<scene::Triangle> t = {flip ? scene::Triangle{0, 2, 1}
                                               : scene::Triangle{0, 1, 2}};
        const scene::Scene s({{0.5f, 0.5f, 0}, {4.5f, 0.5f, 0}, {0.5f, 4.5f, 0}}, t, "t");
        const ItemBuffer out = render_8x8(s);
        for (int j = 0; j < 8; ++j) {
            for (int i = 0; i < 8; ++i) {
                EXPECT_EQ(out.id_at(i, j) == 0, i + j <= 3) << i << "," << j << " flip " << flip;
            }
        }
    }
}

TEST(SoftFillRule, BottomAndRightEdgesThroughPixelCentresAreOutside) {
    // The mirror image: corners (4,4), (4,0), (0,4) in pixel units. The
    // right edge (x = 4) and the bottom edge (y = 4) lose their centres;
    // the hypotenuse (i + j = 4), now a top-left edge, keeps them.
    const scene::Scene s({{4.5f, 4.5f, 0}, {4.5f, 0.5f, 0}, {0.5f, 4.5f, 0}}, {{0, 1, 2}}, "t");
    const ItemBuffer out = render_8x8(s);
    for (int j = 0; j < 8; ++j) {
        for (int i = 0; i < 8; ++i) {
            EXPECT_EQ(out.id_at(i, j) == 0, i <= 3 && j <= 3 && i + j >= 4) << i << "," << j;
        }
    }
}

TEST(SoftFillRule, TwoTrianglesSharingAnEdgeCoverEachPixelExactlyOnce) {
    TestRng rng(21);
    SoftRenderer renderer;
    const int w = 24, h = 20;
    for (int trial = 0; trial < 200; ++trial) {
        // A quad around the whole viewport, split along a random diagonal
        // through two random points; half the trials snap those points to
        // pixel centres or subpixel positions so edges pass through centres.
        auto point = [&]() {
            float x = float(rng.uniform(2, w - 2)), y = float(rng.uniform(2, h - 2));
            if (trial % 2 == 0) {
                x = std::floor(x) + 0.5f;
                y = std::floor(y) + (trial % 4 == 0 ? 0.5f : 0.25f);
            }
            return glm::vec3(x, y, 0.0f);
        };
        const glm::vec3 p = point(), q = point();
        const glm::vec3 dir = glm::normalize(q - p + glm::vec3(1e-3f, 0, 0));
        // Extend the diagonal far past the viewport and close it with two
        // corners on either side.
        const glm::vec3 a = p - 100.0f * dir, b = p + 100.0f * dir;
        const glm::vec3 n(-dir.y, dir.x, 0.0f);
        const glm::vec3 c = p + 100.0f * n, d = p - 100.0f * n;
        const scene::Scene s({a, b, c, d}, {{0, 1, 2}, {1, 0, 3}}, "pair");
        const std::vector<int> count = coverage(s, window_view(w, h), renderer);
        for (std::size_t k = 0; k < count.size(); ++k) {
            ASSERT_EQ(count[k], 1) << "trial " << trial << " pixel " << k % w << "," << k / w;
        }
    }
}

TEST(SoftFillRule, AFanAndAGridCoverEveryPixelExactlyOnce) {
    TestRng rng(22);
    SoftRenderer renderer;
    const int w = 32, h = 24;
    for (int trial = 0; trial < 20; ++trial) {
        // A fan of 12 triangles around an interior point, its rim far outside.
        std::vector<glm::vec3> fan = {
            glm::vec3{float(rng.uniform(4, w - 4)), float(rng.uniform(4, h - 4)), 0.0f}};
        if (trial % 2 == 0) fan[0] = glm::floor(fan[0]) + glm::vec3(0.5f, 0.5f, 0.0f);
        std::vector<scene::Triangle> fan_tris;
        for (int k = 0; k < 12; ++k) {
            const double angle = 2.0 * 3.14159265358979 * (k + rng.uniform(0.0, 0.5)) / 12;
            fan.emplace_back(
                fan[0] + 200.0f * glm::vec3(float(std::cos(angle)), float(std::sin(angle)), 0.0f));
        }
        for (std::uint32_t k = 0; k < 12; ++k) fan_tris.push_back({0, 1 + k, 1 + (k + 1) % 12});
        const scene::Scene fan_scene(fan, fan_tris, "fan");
        for (int c : coverage(fan_scene, window_view(w, h), renderer)) ASSERT_EQ(c, 1);

        // A jittered 9 x 7 grid of quads over the viewport and beyond.
        std::vector<glm::vec3> grid;
        const int nx = 9, ny = 7;
        for (int y = 0; y <= ny; ++y) {
            for (int x = 0; x <= nx; ++x) {
                glm::vec3 v(float(x) * (w + 8) / nx - 4, float(y) * (h + 8) / ny - 4, 0.0f);
                const bool border = x == 0 || y == 0 || x == nx || y == ny;
                if (!border) {
                    v += glm::vec3{float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 0.0f};
                    if (trial % 2 == 1) v = glm::floor(v * 4.0f) / 4.0f;  // on subpixel centres
                }
                grid.push_back(v);
            }
        }
        std::vector<scene::Triangle> grid_tris;
        for (int y = 0; y < ny; ++y) {
            for (int x = 0; x < nx; ++x) {
                const auto i = std::uint32_t(y * (nx + 1) + x);
                const std::uint32_t right = i + 1, down = i + nx + 1, diag = i + nx + 2;
                grid_tris.push_back({i, right, diag});
                grid_tris.push_back({i, diag, down});
            }
        }
        const scene::Scene grid_scene(grid, grid_tris, "grid");
        for (int c : coverage(grid_scene, window_view(w, h), renderer)) ASSERT_EQ(c, 1);
    }
}

// A jittered n x n grid of quads on the plane z = 0 over [-r, r]^2.
scene::Scene ground_grid(int n, float r, TestRng& rng) {
    std::vector<glm::vec3> positions;
    for (int y = 0; y <= n; ++y) {
        for (int x = 0; x <= n; ++x) {
            glm::vec3 v(-r + 2.0f * r * float(x) / float(n), -r + 2.0f * r * float(y) / float(n),
                        0);
            if (x > 0 && y > 0 && x < n && y < n) {
                v += 0.3f * r / float(n) *
                     glm::vec3{float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 0.0f};
            }
            positions.push_back(v);
        }
    }
    std::vector<scene::Triangle> triangles;
    for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
            const auto i = std::uint32_t(y * (n + 1) + x);
            triangles.push_back({i, i + 1, i + std::uint32_t(n) + 2});
            triangles.push_back({i, i + std::uint32_t(n) + 2, i + std::uint32_t(n) + 1});
        }
    }
    return scene::Scene(std::move(positions), std::move(triangles), "ground");
}

TEST(SoftFillRule, ClippedMeshesStillCoverEveryPixelExactlyOnce) {
    // A camera close above a ground grid, looking steeply down: the
    // triangles beneath it cross the near plane, and (coarse grid) the big
    // ones reach past the guard band, so both are clipped; the pieces must
    // still meet without cracks or overlaps. The near plane stays closer
    // than the ground (height >= 0.6, so every pixel's w there is > 0.3).
    TestRng rng(23);
    SoftRenderer renderer;
    for (const auto& [cells, near] : {std::pair{8, 0.05}, std::pair{3, 1e-4}, std::pair{40, 0.3}}) {
        const scene::Scene grid = ground_grid(cells, 50.0f, rng);
        for (int trial = 0; trial < 6; ++trial) {
            scene::Viewpoint vp;
            vp.position = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.6, 1.0)};
            const double yaw = rng.uniform(0, 6.28);
            vp.direction = {0.5 * std::cos(yaw), 0.5 * std::sin(yaw), -1.0};
            vp.up = {0, 0, 1};
            vp.fovy_degrees = 60 + 10 * trial;
            const scene::PinholeCamera camera(vp, 48, 40);
            const View view = camera_view(camera, near, 1e4);
            for (int c : coverage(grid, view, renderer)) ASSERT_EQ(c, 1) << cells << " " << trial;
        }
    }
}

TEST(SoftClipping, BothTrianglesOfASharedEdgeGetTheSamePointsBitForBit) {
    // Two triangles sharing an edge run it in opposite directions; where it
    // crosses the near plane or the guard band both must place the new
    // vertex on the same bits, or the pieces can part by a subpixel.
    TestRng rng(27);
    const scene::PinholeCamera camera(scene::Viewpoint{}, 64, 48);
    const detail::ViewConstants vc(camera_view(camera, 0.1, 100.0));
    int crossings = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        auto random_clip = [&](double spread) {
            return detail::ClipVertex{float(rng.uniform(-spread, spread)),
                                      float(rng.uniform(-spread, spread)),
                                      float(rng.uniform(-2, 2)), float(rng.uniform(-1, 2))};
        };
        const double spread = trial % 2 == 0 ? 2.0 : 3000.0;  // near plane; guard band too
        const detail::ClipVertex a = random_clip(spread), b = random_clip(spread);
        const detail::ClipVertex first[3] = {a, b, random_clip(spread)};
        const detail::ClipVertex second[3] = {b, a, random_clip(spread)};
        detail::ClipVertex p[detail::kMaxClipVertices], q[detail::kMaxClipVertices];
        const int np = detail::clip_polygon(vc, first, p), nq = detail::clip_polygon(vc, second, q);
        // Every vertex of either polygon that lies on the segment a-b (an
        // original end or a crossing of it) must be in the other one too.
        auto on_edge = [&](const detail::ClipVertex& v) {
            const glm::dvec4 d(double(b.x) - a.x, double(b.y) - a.y, double(b.e) - a.e,
                               double(b.w) - a.w);
            const glm::dvec4 r(double(v.x) - a.x, double(v.y) - a.y, double(v.e) - a.e,
                               double(v.w) - a.w);
            const double s = glm::dot(r, d) / glm::dot(d, d);
            return s > 1e-6 && s < 1 - 1e-6 && glm::length(r - s * d) < 1e-6 * glm::length(d);
        };
        auto contains = [](const detail::ClipVertex* poly, int n, const detail::ClipVertex& v) {
            for (int k = 0; k < n; ++k) {
                if (std::memcmp(&poly[k], &v, sizeof v) == 0) return true;
            }
            return false;
        };
        for (int k = 0; k < np; ++k) {
            if (!on_edge(p[k])) continue;
            ++crossings;
            ASSERT_TRUE(nq >= 3 && contains(q, nq, p[k]))
                << "trial " << trial << " np " << np << " nq " << nq << " vertex " << k << ": "
                << p[k].x << " " << p[k].y << " " << p[k].e << " " << p[k].w;
        }
    }
    EXPECT_GT(crossings, 1000);
}

// SIMD against the reference on one view, ids and depth bits.
void expect_same_as_reference(const ItemSet& items, const View& view, const std::string& what);

TEST(SoftRenderer, TinyOddAndHugeViewportsMatchTheReference) {
    // Triangles reaching thousands of pixels past every side and corner of
    // small viewports: their boxes clamp to one pixel or a border.
    TestRng rng(25);
    for (const auto& [w, h] :
         {std::pair{1, 1}, std::pair{1, 7}, std::pair{7, 1}, std::pair{8, 8}}) {
        std::vector<glm::vec3> positions;
        std::vector<scene::Triangle> triangles;
        for (std::uint32_t k = 0; k < 3000; ++k) {
            for (int c = 0; c < 3; ++c) {
                const double reach = k % 3 == 0 ? 8000.0 : (k % 3 == 1 ? 300.0 : 3.0);
                positions.push_back(glm::vec3{float(rng.uniform(-reach, w + reach)),
                                              float(rng.uniform(-reach, h + reach)),
                                              float(rng.uniform(-1, 1))});
            }
            triangles.push_back({3 * k, 3 * k + 1, 3 * k + 2});
        }
        const scene::Scene s(positions, triangles, "reaching");
        expect_same_as_reference(ItemSet(s), window_view(w, h),
                                 std::to_string(w) + "x" + std::to_string(h));
    }
    const scene::Scene rooms = scene::generate_rooms({}).scene;
    const scene::RoomsScene with_views = scene::generate_rooms({});
    const scene::PinholeCamera camera(with_views.views[0], kMaxViewportSize, kMaxViewportSize);
    expect_same_as_reference(ItemSet(rooms), camera_view(camera, 0.01, 100.0), "4096x4096");
}

TEST(SoftRenderer, EmptyAndFullyCulledSetsDrawNothing) {
    const scene::Scene s({{0, 0, 5}, {1, 0, 5}, {0, 1, 5}}, {{0, 1, 2}}, "behind");
    SoftRenderer renderer;
    ItemBuffer out;
    out.with_depth = true;
    renderer.render(ItemSet(), window_view(16, 9), out);
    EXPECT_EQ(out.ids, std::vector<std::uint32_t>(16 * 9, kNoItem));
    EXPECT_EQ(out.depth, std::vector<float>(16 * 9, 1.0f));
    renderer.render(ItemSet(s), window_view(16, 9), out);  // z = 5: beyond the far plane
    EXPECT_EQ(out.ids, std::vector<std::uint32_t>(16 * 9, kNoItem));
}

// Scenes for the comparisons below: the shared ones when present, always
// the rooms scene.
std::vector<std::pair<std::string, scene::Scene>> test_scenes(bool shared) {
    std::vector<std::pair<std::string, scene::Scene>> scenes;
    scene::RoomsConfig rooms;
    rooms.rooms_x = 2;
    rooms.rooms_y = 2;
    scenes.emplace_back("rooms", scene::generate_rooms(rooms).scene);
    if (shared) {
        for (const char* name : {"oa_dm1", "stanford-bunny", "teapot"}) {
            const auto path = rc5d::testing::shared_scene(std::string(name) + ".obj");
            if (path) scenes.emplace_back(name, scene::load_obj(*path));
        }
    }
    return scenes;
}

std::vector<rc5d::testing::TestView> mixed_views(const scene::Scene& s, TestRng& rng, int count) {
    std::vector<rc5d::testing::TestView> views;
    const int sizes[] = {32, 48, 64, 100, 128};
    for (int k = 0; k < count; ++k) {
        const int w = sizes[rng.below(5)], h = sizes[rng.below(5)];
        if (k % 3 == 0) {
            scene::Viewpoint vp;
            vp.position =
                glm::dvec3(s.bounds().centre()) +
                0.3 * glm::dvec3(s.bounds().extent()) *
                    glm::dvec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
            vp.direction = glm::dvec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
            vp.up = glm::dvec3(0, 0, 1);
            if (!scene::viewpoint_problem(vp).empty()) vp.up = glm::dvec3(1, 0, 0);
            vp.fovy_degrees = rng.uniform(30, 100);
            views.push_back(rc5d::testing::camera_test_view(s, vp, w, h, "camera"));
        } else if (k % 3 == 1) {
            views.push_back(rc5d::testing::point_sample_test_view(s, rng, w, h));
        } else {
            views.push_back(rc5d::testing::area_sample_test_view(s, rng, w, h));
        }
    }
    return views;
}

void expect_identical(const ItemBuffer& a, const ItemBuffer& b, const std::string& what) {
    ASSERT_EQ(a.ids.size(), b.ids.size()) << what;
    std::size_t differ = 0;
    for (std::size_t p = 0; p < a.ids.size(); ++p) {
        differ += (a.ids[p] != b.ids[p] || std::bit_cast<std::uint32_t>(a.depth[p]) !=
                                               std::bit_cast<std::uint32_t>(b.depth[p]))
                      ? 1
                      : 0;
    }
    EXPECT_EQ(differ, 0u) << what;
}

// Pins a SIMD target for a scope, whatever way the scope is left.
class PinnedTarget {
public:
    explicit PinnedTarget(std::int64_t bits) { SoftRenderer::force_simd_target(bits); }
    ~PinnedTarget() { SoftRenderer::force_simd_target(0); }
    PinnedTarget(const PinnedTarget&) = delete;
    PinnedTarget& operator=(const PinnedTarget&) = delete;
};

void expect_same_as_reference(const ItemSet& items, const View& view, const std::string& what) {
    SoftRenderer reference(SoftConfig{.simd = false});
    ItemBuffer expected;
    expected.with_depth = true;
    reference.render(items, view, expected);
    for (const auto& target : SoftRenderer::simd_targets()) {
        const PinnedTarget pin(target.bits);
        SoftRenderer simd;
        ItemBuffer got;
        got.with_depth = true;
        simd.render(items, view, got);
        expect_identical(got, expected, what + " on " + target.name);
    }
}

// One SIMD render's picture and statistics, after checking that every SIMD
// target gives the scalar reference's bits for it.
struct CheckedRender {
    ItemBuffer out;
    SoftStats stats;
};
CheckedRender render_like_reference(const ItemSet& items, const View& view,
                                    const std::string& what) {
    expect_same_as_reference(items, view, what);
    SoftRenderer renderer;
    CheckedRender r;
    renderer.render(items, view, r.out);
    r.stats = renderer.last_stats();
    return r;
}

TEST(SoftRenderer, EverySimdTargetMatchesTheScalarReferenceBitForBit) {
    const auto targets = SoftRenderer::simd_targets();
    ASSERT_GE(targets.size(), 2u) << "at least one SIMD target and the scalar emulation";
    // Only what this CPU runs can be compared here: say which.
    std::printf("SIMD targets compiled and runnable here:");
    for (const auto& t : targets) std::printf(" %s", t.name.c_str());
    std::printf("\n");
    TestRng rng(31);
    SoftRenderer reference(SoftConfig{.simd = false});
    int compared = 0;
    for (const auto& [name, s] : test_scenes(true)) {
        const ItemSet all(s);
        std::vector<std::uint32_t> half;
        for (std::uint32_t id = 0; id < s.triangle_count(); id += 2) half.push_back(id);
        const ItemSet subset(s, half);
        for (const auto& view : mixed_views(s, rng, 12)) {
            for (const ItemSet* items : {&all, &subset}) {
                ItemBuffer expected;
                expected.with_depth = true;
                reference.render(*items, view.view, expected);
                for (const auto& target : targets) {
                    const PinnedTarget pin(target.bits);
                    SoftRenderer simd;
                    ItemBuffer got;
                    got.with_depth = true;
                    simd.render(*items, view.view, got);
                    expect_identical(got, expected, name + " " + view.name + " on " + target.name);
                    ++compared;
                }
            }
        }
    }
    std::printf("compared %d renders on each of %zu targets\n", compared / int(targets.size()),
                targets.size());
}

// A window of a view (View::window) against the whole view's render,
// cropped: the same ids and depth bits on every pixel, on the scalar
// reference and every SIMD target (snapping and depth planes are fixed to
// the frame, not to the window). The windows include single pixels, the
// halves and quarters a cell's split keeps, windows at every edge and a
// window of a window.
TEST(SoftRenderer, AWindowIsItsFramesPixelsBitForBit) {
    TestRng rng(53);
    SoftRenderer renderer;
    std::size_t windows = 0, pixels = 0, drawn = 0;
    for (const auto& [name, s] : test_scenes(true)) {
        const ItemSet items(s);
        for (const auto& view : mixed_views(s, rng, 9)) {
            ItemBuffer whole;
            whole.with_depth = true;
            renderer.render(items, view.view, whole);
            const int w = view.view.width, h = view.view.height;
            std::vector<std::array<int, 4>> boxes = {
                {0, 0, w / 2, h},         {w / 2, 0, w - w / 2, h},
                {0, h / 2, w, h - h / 2}, {w / 4, h / 4, w / 4, h / 4},
                {w - 1, h - 1, 1, 1},     {0, 0, 1, 1}};
            for (int k = 0; k < 3; ++k) {
                const int x0 = int(rng.below(std::uint32_t(w))),
                          y0 = int(rng.below(std::uint32_t(h)));
                boxes.push_back({x0, y0, 1 + int(rng.below(std::uint32_t(w - x0))),
                                 1 + int(rng.below(std::uint32_t(h - y0)))});
            }
            for (const auto& [x0, y0, ww, wh] : boxes) {
                View window = view.view.window(x0, y0, ww, wh);
                // A window of a window, where there is room: the same frame.
                if (ww >= 2 && wh >= 2 && (x0 + y0) % 2 == 0) {
                    window = window.window(1, 1, ww - 1, wh - 1);
                }
                const std::string what =
                    name + " " + view.name + " window " + std::to_string(window.x0) + "," +
                    std::to_string(window.y0) + " " + std::to_string(window.width) + "x" +
                    std::to_string(window.height);
                expect_same_as_reference(items, window, what);
                ItemBuffer got;
                got.with_depth = true;
                renderer.render(items, window, got);
                ItemBuffer crop;
                crop.width = window.width;
                crop.height = window.height;
                for (int j = 0; j < window.height; ++j) {
                    for (int i = 0; i < window.width; ++i) {
                        const int fi = window.x0 + i, fj = window.y0 + j;
                        crop.ids.push_back(whole.id_at(fi, fj));
                        crop.depth.push_back(
                            whole.depth[std::size_t(fj) * std::size_t(w) + std::size_t(fi)]);
                        drawn += whole.id_at(fi, fj) != kNoItem ? 1 : 0;
                    }
                }
                expect_identical(got, crop, what);
                ++windows;
                pixels += crop.ids.size();
            }
        }
    }
    std::printf("%zu windows, %zu pixels (%zu drawn), each the frame's on every target\n", windows,
                pixels, drawn);
    EXPECT_GT(drawn, pixels / 4);
}

// A wall filling the view, layers just behind it (a few ulps to 1e-5 of its
// distance), a floor through the near plane with layers just below it
// (clipped, so their pieces share a depth plane), and many small triangles in
// front of, on and behind the wall: what the coarse depth test works on.
scene::Scene layered_scene(TestRng& rng) {
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;
    auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
        const auto i = std::uint32_t(positions.size());
        positions.insert(positions.end(), {a, b, c, d});
        triangles.push_back({i, i + 1, i + 2});
        triangles.push_back({i, i + 2, i + 3});
    };
    for (int k = 0; k < 1500; ++k) {
        const float x = float(rng.uniform(-4, 4)), y = float(rng.uniform(-3, 3));
        // Mostly behind the wall at z = -5, some in front, some on it.
        const float z = k % 10 == 0
                            ? -5.0f
                            : float(k % 4 == 0 ? rng.uniform(-4.9, -2) : rng.uniform(-30, -5.01));
        const auto i = std::uint32_t(positions.size());
        const float r = float(rng.uniform(0.01, 0.6));
        positions.push_back({x, y, z});
        positions.push_back({x + r, y + float(rng.uniform(-r, r)),
                             z + float(rng.uniform(-0.1, 0.1)) * (z != -5.0f ? 1.0f : 0.0f)});
        positions.push_back({x + float(rng.uniform(-r, r)), y + r, z});
        triangles.push_back({i, i + 1, i + 2});
    }
    for (const float behind : {0.0f, 1e-7f, 1e-6f, 1e-5f}) {
        const float z = -5.0f * (1.0f + behind);
        quad({-40, -40, z}, {40, -40, z}, {40, 40, z}, {-40, 40, z});
    }
    for (const float below : {0.0f, 1e-7f, 1e-6f, 1e-5f}) {
        const float y = -1.0f - below;
        quad({-40, y, 1}, {40, y, 1}, {40, y, -50}, {-40, y, -50});
    }
    return scene::Scene(std::move(positions), std::move(triangles), "layered");
}

TEST(SoftRenderer, CoarseDepthSkipsOnlyWhatIsHidden) {
    // Odd sizes put partial blocks on the right and bottom edges; each SIMD
    // target must still give the reference's bits, while the coarse test
    // (which only the SIMD path has) drops hidden triangles and blocks.
    TestRng rng(43);
    const scene::Scene s = layered_scene(rng);
    const ItemSet items(s);
    SoftStats stats;
    for (const auto& [w, h] : {std::pair{17, 3}, std::pair{33, 20}, std::pair{100, 37},
                               std::pair{64, 64}, std::pair{4096, 1}, std::pair{300, 200}}) {
        const View view = camera_view(scene::PinholeCamera(scene::Viewpoint{}, w, h), 0.1, 100.0);
        const SoftStats last =
            render_like_reference(items, view, std::to_string(w) + "x" + std::to_string(h)).stats;
        EXPECT_EQ(last.triangles, items.size());
        EXPECT_GT(last.clipped, 0u) << "the floor crosses the near plane";
        stats.hidden += last.hidden;
        stats.hidden_blocks += last.hidden_blocks;
    }
    EXPECT_GT(stats.hidden, 500u);
    EXPECT_GT(stats.hidden_blocks, 0u);
}

// In a small view a wall covers columns 0..19 of 32: the blocks of columns
// 16..31 are never full, so their coarse depth hides nothing, and only the
// pixels themselves show that the small triangles behind the wall in
// columns 16..19 are hidden. Those reaching past column 19 are drawn.
TEST(SoftRenderer, SmallViewsHideSmallTrianglesOnTheirPixels) {
    constexpr int kSize = 32;
    const View view = window_view(kSize, kSize);  // x, y window; z ndc depth
    Soup soup;
    // The wall, at ndc depth -0.5 (nearer than everything else), drawn first
    // as the occluder its box (20 x 32 pixels) makes it.
    soup.add({0, 0, -0.5f}, {20, 0, -0.5f}, {20, 32, -0.5f});
    soup.add({0, 0, -0.5f}, {20, 32, -0.5f}, {0, 32, -0.5f});
    TestRng rng(73);
    int behind = 0;
    for (int k = 0; k < 120; ++k) {
        // Boxes of about 2 x 3 pixels, from column 16 on; those reaching
        // past column 19 (x > 19.5) are partly uncovered.
        const float x = 16.2f + float(rng.uniform(0.0, k % 3 == 0 ? 12.0 : 1.3));
        const float y = float(rng.uniform(1.0, 28.0));
        const float z = float(rng.uniform(0.0, 0.9));
        soup.add({x, y, z}, {x + 2.2f, y + 0.4f, z}, {x + 0.7f, y + 3.1f, z});
        behind += x + 2.2f < 19.5f ? 1 : 0;
    }
    const scene::Scene s = std::move(soup).scene("wall and small triangles");
    const ItemSet items(s);
    const auto [out, stats] = render_like_reference(items, view, "wall");
    EXPECT_GE(stats.hidden, std::size_t(behind));
    EXPECT_GT(behind, 50);
    // The wall wins every pixel it covers; small triangles show beside it.
    int beside = 0;
    for (int j = 0; j < kSize; ++j) {
        for (int i = 0; i < kSize; ++i) {
            const std::uint32_t id = out.ids[std::size_t(j) * kSize + std::size_t(i)];
            if (i < 20) {
                EXPECT_LT(id, 2u) << i << ", " << j;
            }
            beside += i >= 20 && id != kNoItem ? 1 : 0;
        }
    }
    EXPECT_GT(beside, 20);
}

// A view 40 pixels wide ends in a block 8 pixels wide, whose vectors on a
// wide target reach past the last column: what those lanes hold (the next
// row's pixels, or padding after the last row) must not keep the wall in
// front from making every block's coarse depth its own, or the wall behind
// would be drawn in the corner block instead of dropped whole.
TEST(SoftRenderer, BlocksAtTheViewsRightEdgeTakeTheirCoarseDepth) {
    constexpr int kSize = 40;
    const View view = window_view(kSize, kSize);  // x, y window; z ndc depth
    Soup soup;
    for (const float z : {-0.5f, 0.5f}) {  // the front wall first, then the one behind
        soup.add({-1, -1, z}, {41, -1, z}, {41, 41, z});
        soup.add({-1, -1, z}, {41, 41, z}, {-1, 41, z});
    }
    const scene::Scene s = std::move(soup).scene("two walls");
    const ItemSet items(s);
    const ItemBuffer out = render_like_reference(items, view, "two walls").out;
    for (const std::uint32_t id : out.ids) ASSERT_LT(id, 2u) << "the front wall hides the other";
    for (const auto& target : SoftRenderer::simd_targets()) {
        const PinnedTarget pin(target.bits);
        SoftRenderer renderer;
        ItemBuffer got;
        renderer.render(items, view, got);
        // Both of its triangles dropped before set-up (however the step
        // counts them), and the pixels are the reference's.
        EXPECT_GE(renderer.last_stats().hidden, 2u)
            << target.name << ": the wall behind is not dropped whole";
        EXPECT_EQ(got.ids, out.ids) << target.name;
    }
}

TEST(ItemSet, BatchBoxesBoundTheirTrianglesExactly) {
    TestRng rng(47);
    const scene::Scene s = layered_scene(rng);
    std::vector<std::uint32_t> some;
    for (std::uint32_t id = 0; id < s.triangle_count(); id += 3) some.push_back(id);
    const ItemSet items(s, some);
    ASSERT_EQ(items.batch_count(), (items.size() + ItemSet::kBatch - 1) / ItemSet::kBatch);
    float magnitude = 0.0f;
    for (std::size_t b = 0; b < items.batch_count(); ++b) {
        for (int axis = 0; axis < 3; ++axis) {
            float lo = INFINITY, hi = -INFINITY;
            for (std::size_t k = b * ItemSet::kBatch;
                 k < std::min(items.size(), (b + 1) * ItemSet::kBatch); ++k) {
                for (const auto& corner : s.vertices(items.ids()[k])) {
                    lo = std::min(lo, corner[axis]);
                    hi = std::max(hi, corner[axis]);
                    magnitude = std::max(magnitude, std::abs(corner[axis]));
                }
            }
            EXPECT_EQ(items.batch_lo(axis)[b], lo) << "batch " << b << " axis " << axis;
            EXPECT_EQ(items.batch_hi(axis)[b], hi) << "batch " << b << " axis " << axis;
        }
    }
    EXPECT_EQ(items.max_magnitude(), magnitude);
    EXPECT_EQ(ItemSet().batch_count(), 0u);
}

// Sum over the batches of kBatch consecutive triangles, in the order given,
// of their box's half surface area, from the scene's corners.
double batch_box_area(const scene::Scene& s, const std::vector<std::uint32_t>& ids) {
    double total = 0.0;
    for (std::size_t first = 0; first < ids.size(); first += ItemSet::kBatch) {
        glm::dvec3 lo(INFINITY), hi(-INFINITY);
        for (std::size_t k = first; k < std::min(ids.size(), first + ItemSet::kBatch); ++k) {
            for (const auto& corner : s.vertices(ids[k])) {
                lo = glm::min(lo, glm::dvec3(corner));
                hi = glm::max(hi, glm::dvec3(corner));
            }
        }
        const glm::dvec3 e = hi - lo;
        total += e.x * e.y + e.y * e.z + e.z * e.x;
    }
    return total;
}

// A 48 x 48 grid of quads, its triangles in row order or shuffled.
scene::Scene grid_scene(bool shuffled) {
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;
    constexpr std::uint32_t kN = 48;
    for (std::uint32_t y = 0; y <= kN; ++y) {
        for (std::uint32_t x = 0; x <= kN; ++x) {
            positions.emplace_back(float(x), float(y), 0.01f * float((x * 7 + y * 3) % 5));
        }
    }
    for (std::uint32_t y = 0; y < kN; ++y) {
        for (std::uint32_t x = 0; x < kN; ++x) {
            const std::uint32_t a = y * (kN + 1) + x;
            triangles.push_back({a, a + 1, a + kN + 1});
            triangles.push_back({a + 1, a + kN + 2, a + kN + 1});
        }
    }
    if (shuffled) {
        TestRng rng(59);
        for (std::size_t k = triangles.size() - 1; k > 0; --k) {
            std::swap(triangles[k], triangles[rng.below(std::uint32_t(k + 1))]);
        }
    }
    return scene::Scene(std::move(positions), std::move(triangles), "grid");
}

// The triangles are stored in whichever of id order and Morton order gives
// the smaller batch boxes, each id once; by_id() lists them by id.
TEST(ItemSet, StoresTheOrderWithTheSmallerBatchBoxes) {
    for (const bool shuffled : {false, true}) {
        const scene::Scene s = grid_scene(shuffled);
        std::vector<std::uint32_t> some;
        for (std::uint32_t id = s.triangle_count(); id-- > 0;) {
            if (id % 5 != 2) some.push_back(id);  // descending, with gaps
        }
        const ItemSet items(s, some);
        std::vector<std::uint32_t> ascending = some;
        std::sort(ascending.begin(), ascending.end());
        ASSERT_EQ(items.size(), ascending.size());
        ASSERT_EQ(items.by_id().size(), ascending.size());
        for (std::size_t k = 0; k < ascending.size(); ++k) {
            ASSERT_LT(items.by_id()[k], items.size());
            EXPECT_EQ(items.ids()[items.by_id()[k]], ascending[k]) << k;
        }
        const std::vector<std::uint32_t> stored(items.ids().begin(), items.ids().end());
        const double area = batch_box_area(s, stored), id_area = batch_box_area(s, ascending);
        EXPECT_LE(area, id_area) << (shuffled ? "shuffled" : "row order");
        // A shuffled grid's batches span it; Morton order makes them local.
        if (shuffled) {
            EXPECT_LT(area, 0.1 * id_area);
        }
    }
}

// Small triangles about the near plane, between it and the far one and
// well inside the guard band, half of them reaching from behind it to a
// third of its distance (reversed depth above 2: too near to be cut pixel
// by pixel): a batch's box that reaches nearer than the near plane must
// still send such triangles through clipping.
TEST(SoftRenderer, TrianglesAcrossTheNearPlaneAreClippedInEveryBatch) {
    Soup soup;
    TestRng rng(67);
    for (int k = 0; k < 16 * 24; ++k) {
        // Eye at the origin looking down -z, near plane at z = -1.
        const float z = -1.0f + float(rng.uniform(-0.3, 0.3));
        const glm::vec3 p{float(rng.uniform(-0.3, 0.3)) * -z, float(rng.uniform(-0.3, 0.3)) * -z,
                          z};
        const glm::vec3 b = k % 2 == 0 ? p * (-0.3f / z) : p + glm::vec3(0.08f, 0.01f, 0.05f);
        soup.add(p, b, p + glm::vec3(0.02f, 0.07f, -0.06f));
    }
    const scene::Scene s = std::move(soup).scene("near plane");
    const ItemSet items(s);
    scene::Viewpoint vp;
    vp.fovy_degrees = 60.0;
    for (const int size : {32, 100}) {
        const View view = camera_view(scene::PinholeCamera(vp, size, size), 1.0, 50.0);
        EXPECT_GT(render_like_reference(items, view, std::to_string(size)).stats.clipped, 50u);
    }
}

// Clusters of 16 tiny triangles, half of them well between pixel centres
// and half around one (covering it or not, to the fill rule): batches whose
// corners all project between centres are skipped, the rest drawn, and the
// picture is the reference's, through orthographic and perspective views.
TEST(SoftRenderer, BatchesBetweenPixelCentresAreSkippedWithoutChangingAPixel) {
    scene::Viewpoint vp;
    vp.fovy_degrees = 50.0;
    constexpr int kW = 37, kH = 29;
    const View views[] = {window_view(kW, kH),
                          camera_view(scene::PinholeCamera(vp, kW, kH), 0.5, 40.0)};
    for (const View& view : views) {
        const glm::dmat4 to_world = glm::inverse(view.world_to_clip);
        // The world point at window position (x, y) (rows down), ndc depth z.
        auto unproject = [&](double x, double y, double z) {
            const glm::dvec4 p =
                to_world * glm::dvec4(2.0 * x / kW - 1.0, 1.0 - 2.0 * y / kH, z, 1.0);
            return glm::vec3(glm::dvec3(p) / p.w);
        };
        TestRng rng(61);
        Soup soup;
        for (int cluster = 0; cluster < 240; ++cluster) {
            const double i = double(rng.below(kW - 1)), j = double(rng.below(kH - 1));
            // Near a centre (i + 0.5, j + 0.5), or near a pixel's corner (i + 1,
            // j + 1): its corners then lie 0.28 pixel or more from every centre.
            const bool near_centre = cluster % 2 == 0;
            const double cx =
                i + (near_centre ? 0.5 + rng.uniform(-0.1, 0.1) : 1.0 + rng.uniform(-0.1, 0.1));
            const double cy =
                j + (near_centre ? 0.5 + rng.uniform(-0.1, 0.1) : 1.0 + rng.uniform(-0.1, 0.1));
            // One depth per cluster: a box deep along the view projects wider
            // than its corners do.
            const double z = rng.uniform(-0.9, 0.9);
            const auto corner = [&] {
                const double x = cx + rng.uniform(-0.12, 0.12);
                const double y = cy + rng.uniform(-0.12, 0.12);
                return unproject(x, y, z);
            };
            for (int t = 0; t < 16; ++t) {
                const glm::vec3 a = corner(), b = corner(), c = corner();
                soup.add(a, b, c);
            }
        }
        const scene::Scene s = std::move(soup).scene("clusters");
        const ItemSet items(s);
        expect_same_as_reference(items, view, "clusters");
        // The batches clearly between centres: every corner's window
        // position, in double, more than 1/4 pixel from a centre's row or
        // column, on the same side of it.
        std::size_t between = 0;
        for (std::size_t b = 0; b < items.batch_count(); ++b) {
            glm::dvec2 lo(INFINITY), hi(-INFINITY);
            for (std::size_t k = b * ItemSet::kBatch;
                 k < std::min(items.size(), (b + 1) * ItemSet::kBatch); ++k) {
                for (const auto& corner : s.vertices(items.ids()[k])) {
                    const glm::dvec4 c = view.world_to_clip * glm::dvec4(glm::dvec3(corner), 1.0);
                    const glm::dvec2 window(0.5 * kW * (c.x / c.w + 1.0),
                                            0.5 * kH * (1.0 - c.y / c.w));
                    lo = glm::min(lo, window);
                    hi = glm::max(hi, window);
                }
            }
            // Centre i + 0.5 lies in [a, b] for some integer i.
            auto holds_centre = [](double from, double to) {
                return std::ceil(from - 0.5) <= std::floor(to - 0.5);
            };
            const bool no_column = !holds_centre(lo.x - 0.25, hi.x + 0.25);
            const bool no_row = !holds_centre(lo.y - 0.25, hi.y + 0.25);
            between += no_column || no_row ? 1 : 0;
        }
        SoftRenderer renderer;
        ItemBuffer out;
        renderer.render(items, view, out);
        EXPECT_GE(renderer.last_stats().empty_batches, between);
        EXPECT_GT(between, items.batch_count() / 4);
        EXPECT_LT(renderer.last_stats().empty_batches, items.batch_count());
        EXPECT_GT(out.visible().size(), 50u) << "the clusters around centres are drawn";
    }
}

// Triangles of a few pixels across the near plane of an orthographic view
// (w = 1; ndc z = world z, near plane z = -1) are drawn without clipping and
// cut pixel by pixel: each pixel shows the nearest triangle whose plane at
// the pixel centre lies between the near and far planes, computed here in
// double (pixels within 1/128 pixel of an edge, or in depth within 1e-5 plus
// what a plane changes over 1/128 pixel of the near plane or of another
// triangle, are left out).
TEST(SoftRenderer, TrianglesAcrossTheNearPlaneAreCutPixelByPixel) {
    constexpr int kW = 37, kH = 29;
    const View view = window_view(kW, kH);
    TestRng rng(71);
    Soup soup;
    for (int t = 0; t < 300; ++t) {
        const double x = rng.uniform(0.0, kW), y = rng.uniform(0.0, kH);
        glm::vec3 corners[3];
        for (auto& c : corners) {
            c = glm::vec3{float(x + rng.uniform(-4.0, 4.0)), float(y + rng.uniform(-4.0, 4.0)),
                          float(rng.uniform(-1.8, 0.2))};
        }
        soup.add(corners[0], corners[1], corners[2]);
    }
    const scene::Scene s = std::move(soup).scene("across the near plane");
    const ItemSet items(s);
    const auto [out, stats] = render_like_reference(items, view, "across the near plane");
    EXPECT_EQ(stats.clipped, 0u);

    std::size_t checked = 0, cut = 0;
    for (int j = 0; j < kH; ++j) {
        for (int i = 0; i < kW; ++i) {
            const glm::dvec2 p(i + 0.5, j + 0.5);
            struct Candidate {
                double z, tolerance;
                std::uint32_t id;
            };
            std::vector<Candidate> candidates;
            bool unclear = false, in_front = false;
            for (std::uint32_t id = 0; id < s.triangle_count(); ++id) {
                const auto v = s.vertices(id);
                const glm::dvec3 a(v[0]), b(v[1]), c(v[2]);
                // Barycentric weights of p in the triangle's (x, y).
                const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
                if (area == 0.0) continue;
                const double wa = ((b.x - p.x) * (c.y - p.y) - (c.x - p.x) * (b.y - p.y)) / area;
                const double wb = ((c.x - p.x) * (a.y - p.y) - (a.x - p.x) * (c.y - p.y)) / area;
                const double wc = 1.0 - wa - wb;
                // Distances to the edges in pixels, from the weights.
                const double edge_a = std::abs(wa * area) / glm::length(glm::dvec2(c - b));
                const double edge_b = std::abs(wb * area) / glm::length(glm::dvec2(a - c));
                const double edge_c = std::abs(wc * area) / glm::length(glm::dvec2(b - a));
                if (std::min({edge_a, edge_b, edge_c}) <= 1.0 / 128.0) {
                    unclear = true;
                    continue;
                }
                if (wa < 0.0 || wb < 0.0 || wc < 0.0) continue;
                const double z = wa * a.z + wb * b.z + wc * c.z;
                // Snapping moves corners by up to 1/512 pixel: allow for
                // what the plane changes over 1/128.
                const double dz_dx = ((b.z - a.z) * (c.y - a.y) - (c.z - a.z) * (b.y - a.y)) / area;
                const double dz_dy = ((c.z - a.z) * (b.x - a.x) - (b.z - a.z) * (c.x - a.x)) / area;
                const double tolerance = 1e-5 + (std::abs(dz_dx) + std::abs(dz_dy)) / 128.0;
                if (std::abs(z + 1.0) < tolerance) unclear = true;
                if (z < -1.0) {
                    in_front = true;
                    continue;
                }
                candidates.push_back({z, tolerance, id});
            }
            // The nearest, unless a rival lies within the tolerances of both.
            std::uint32_t best = kNoItem;
            if (!candidates.empty()) {
                const Candidate nearest = *std::min_element(
                    candidates.begin(), candidates.end(),
                    [](const Candidate& x, const Candidate& y) { return x.z < y.z; });
                for (const Candidate& other : candidates) {
                    unclear =
                        unclear || (other.id != nearest.id &&
                                    other.z - nearest.z < other.tolerance + nearest.tolerance);
                }
                best = nearest.id;
            }
            if (unclear) continue;
            ++checked;
            cut += in_front ? 1 : 0;
            EXPECT_EQ(out.ids[std::size_t(j) * kW + std::size_t(i)], best) << i << ", " << j;
        }
    }
    EXPECT_GT(checked, std::size_t(kW * kH) / 2);
    EXPECT_GT(cut, 100u) << "pixels where a triangle lies in front of the near plane";
}

// The 8 corners of batch b's box in clip coordinates, in double.
std::array<glm::dvec4, 8> batch_box_in_clip(const ItemSet& items, std::size_t b, const View& view) {
    std::array<glm::dvec4, 8> out;
    for (int corner = 0; corner < 8; ++corner) {
        glm::dvec4 p(1.0);
        for (int axis = 0; axis < 3; ++axis) {
            p[axis] = (corner >> axis & 1) != 0 ? items.batch_hi(axis)[b] : items.batch_lo(axis)[b];
        }
        out[std::size_t(corner)] = view.world_to_clip * p;
    }
    return out;
}

// A lattice of small triangles reaching past every side of the view volume,
// behind the eye and beyond the far plane: batches wholly outside are
// skipped, those wholly inside drawn without per-corner plane tests, and
// those that straddle a plane are drawn as if none were.
TEST(SoftRenderer, BatchesOutsideTheViewAreSkippedWithoutChangingAPixel) {
    Soup soup;
    TestRng rng(53);
    // Rows along x (batches that may lie above, below, behind or beyond the
    // view) and then columns along z (batches that may lie left, right,
    // above or below it).
    for (const bool rows : {true, false}) {
        for (int a = 0; a < 17; ++a) {
            for (int b = 0; b < 17; ++b) {
                for (int c = 0; c < 17; ++c) {
                    const int x = rows ? c : a, y = b, z = rows ? a : c;
                    const glm::vec3 p{float(5 * x - 40) + float(rng.uniform(-1, 1)),
                                      float(5 * y - 40) + float(rng.uniform(-1, 1)),
                                      float(4 - 4 * z)};
                    soup.add(p, p + glm::vec3(1.5f, 0.2f, 0.3f), p + glm::vec3(0.1f, 1.5f, -0.3f));
                }
            }
        }
    }
    const scene::Scene s = std::move(soup).scene("lattice");
    const ItemSet items(s);
    std::size_t culled = 0, inside_seen = 0;
    for (const double fovy : {30.0, 60.0, 100.0}) {
        scene::Viewpoint vp;
        vp.fovy_degrees = fovy;
        for (const auto& [w, h] : {std::pair{32, 32}, std::pair{64, 20}, std::pair{37, 101}}) {
            // Far plane at 30: the lattice reaches twice as deep.
            const View view = camera_view(scene::PinholeCamera(vp, w, h), 0.5, 30.0);
            expect_same_as_reference(items, view, "fovy " + std::to_string(fovy));
            SoftRenderer renderer;
            ItemBuffer out;
            renderer.render(items, view, out);
            // The batches whose box is clearly outside one plane (by 1e-4
            // of the coordinates, in double): each must be skipped.
            std::size_t outside = 0;
            for (std::size_t b = 0; b < items.batch_count(); ++b) {
                std::array<bool, 6> all{true, true, true, true, true, true};
                for (const glm::dvec4& c : batch_box_in_clip(items, b, view)) {
                    const double tol =
                        1e-4 * (std::abs(c.x) + std::abs(c.y) + std::abs(c.z) + std::abs(c.w));
                    const double beyond[6] = {-c.x - c.w, c.x - c.w,  -c.y - c.w,
                                              c.y - c.w,  -c.z - c.w, c.z - c.w};
                    for (int k = 0; k < 6; ++k) all[std::size_t(k)] &= beyond[k] > tol;
                }
                outside += std::find(all.begin(), all.end(), true) != all.end() ? 1 : 0;
            }
            const SoftStats& stats = renderer.last_stats();
            EXPECT_GE(stats.culled_batches, outside);
            EXPECT_LT(stats.culled_batches, items.batch_count());
            culled += stats.culled_batches;
            // Batches taken as wholly inside (no per-corner outcodes) must
            // be so: every corner of their box inside every plane.
            std::size_t inside = 0;
            for (std::size_t b = 0; b < items.batch_count(); ++b) {
                bool all_inside = true;
                for (const glm::dvec4& c : batch_box_in_clip(items, b, view)) {
                    all_inside = all_inside && std::abs(c.x) < c.w && std::abs(c.y) < c.w &&
                                 std::abs(c.z) < c.w;
                }
                inside += all_inside ? 1 : 0;
            }
            EXPECT_LE(stats.inside_batches, inside);
            inside_seen += stats.inside_batches;
        }
    }
    EXPECT_GT(culled, items.batch_count()) << "about half the lattice is outside every view";
    EXPECT_GT(inside_seen, 0u) << "some batches lie wholly inside a view";
}

TEST(SoftRenderer, TheResultDoesNotDependOnDrawingOrder) {
    TestRng rng(41);
    for (const auto& [name, s] : test_scenes(true)) {
        const ItemSet items(s);
        for (const auto& view : mixed_views(s, rng, 4)) {
            const detail::ViewConstants vc(view.view);
            detail::Framebuffer first, again;
            detail::FrontEndScratch scratch;
            first.reset(vc.width, vc.height);
            detail::render_dispatch(items, vc, first, scratch);
            std::vector<std::uint32_t> order(items.size());
            std::iota(order.begin(), order.end(), 0u);
            for (int shuffle = 0; shuffle < 3; ++shuffle) {
                for (std::size_t k = order.size(); k > 1; --k) {
                    std::swap(order[k - 1], order[rng.below(std::uint32_t(k))]);
                }
                again.reset(vc.width, vc.height);
                detail::render_dispatch(items, vc, again, scratch, order);
                ASSERT_EQ(again.ids, first.ids) << name << " " << view.name;
                ASSERT_EQ(again.depth_bits, first.depth_bits) << name << " " << view.name;
                again.reset(vc.width, vc.height);
                detail::render_reference(items, vc, again, order);
                ASSERT_EQ(again.ids, first.ids) << name << " " << view.name << " reference";
                ASSERT_EQ(again.depth_bits, first.depth_bits) << name << " " << view.name;
            }
        }
    }
}

TEST(SoftRenderer, HostileTrianglesNeitherCrashNorBreakTheInvariants) {
    // Slivers, huge triangles through the near plane, triangles behind the
    // eye, degenerate ones, at 1e-6 and 1e6 scale, seen from inside.
    TestRng rng(51);
    SoftRenderer simd, reference(SoftConfig{.simd = false});
    for (double scale : {1e-6, 1.0, 1e6}) {
        std::vector<glm::vec3> positions;
        std::vector<scene::Triangle> triangles;
        auto add = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
            const auto i = std::uint32_t(positions.size());
            for (const glm::dvec3& p : {a, b, c}) positions.emplace_back(scale * p);
            triangles.push_back({i, i + 1, i + 2});
        };
        auto random_point = [&](double r) {
            return glm::dvec3{rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-r, r)};
        };
        for (int k = 0; k < 400; ++k) {
            const glm::dvec3 c = random_point(5);
            switch (k % 5) {
                case 0:  // sliver
                    add(c, c + glm::dvec3(3, 1e-4, 0), c + glm::dvec3(6, 2e-4 + 1e-7, 1e-5));
                    break;
                case 1:  // huge, through the eye's near plane
                    add(random_point(1e3), random_point(1e3), random_point(1e3));
                    break;
                case 2:  // degenerate (collinear)
                    add(c, c + glm::dvec3(1, 1, 1), c + glm::dvec3(2, 2, 2));
                    break;
                default:
                    add(c, c + random_point(0.5), c + random_point(0.5));
            }
        }
        const scene::Scene s(positions, triangles, "hostile");
        const ItemSet items(s);
        for (int v = 0; v < 12; ++v) {
            scene::Viewpoint vp;
            vp.position = scale * random_point(2);
            vp.direction = random_point(1);
            vp.up = {0, 0, 1};
            if (!scene::viewpoint_problem(vp).empty()) continue;
            vp.fovy_degrees = v % 2 == 0 ? 170.0 : 20.0;
            const int w = v % 3 == 0 ? 513 : 64, h = v % 3 == 0 ? 37 : 64;
            const scene::PinholeCamera camera(vp, w, h);
            const View view = camera_view(camera, scale * 1e-3, scale * 1e4);
            ItemBuffer a, b;
            a.with_depth = b.with_depth = true;
            simd.render(items, view, a);
            reference.render(items, view, b);
            expect_identical(a, b, "hostile scale " + std::to_string(scale));
            for (std::size_t p = 0; p < a.ids.size(); ++p) {
                if (a.ids[p] == kNoItem) {
                    ASSERT_EQ(a.depth[p], 1.0f);
                    continue;
                }
                ASSERT_LT(a.ids[p], s.triangle_count());
                ASSERT_FALSE(s.is_degenerate(a.ids[p]));
                ASSERT_GE(a.depth[p], 0.0f);
                ASSERT_LE(a.depth[p], 1.0f);
            }
        }
    }
}

TEST(SoftRenderer, TrianglesWhoseClipCoordinatesOverflowAreDroppedAlike) {
    // Corners near the float limit overflow the clip transform, an infinite
    // one gives NaN there (the front end tests for both only when the
    // set's coordinates allow them); ordinary
    // triangles in the same set must still be drawn as the reference draws
    // them, and the overflowing ones not at all.
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;
    auto add = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        const auto i = std::uint32_t(positions.size());
        positions.insert(positions.end(), {a, b, c});
        triangles.push_back({i, i + 1, i + 2});
    };
    add({-1, -1, -5}, {1, -1, -5}, {0, 1, -5});
    const float huge = 3e38f;
    add({-huge, -1, -5}, {huge, -1, -5}, {0, huge, -5});
    add({-1, -1, -huge}, {1, -1, -huge}, {0, 1, -5});
    add({-2, -2, -6}, {2, -2, -6}, {0, 2, -6});
    // Infinity times the matrix's zeros: NaN clip coordinates; here in w.
    add({INFINITY, 0, -5}, {0, 1, -5}, {1, 1, -5});
    // Here w = +inf and x = y = NaN (the view's x and y rows have zeros
    // where z goes): not behind the eye, so only the finiteness test drops
    // it, which the front end must make although every row of the matrix
    // has a zero (0 times the set's infinite magnitude is NaN, not 0).
    add({-1, -1, -5}, {0, 0, -INFINITY}, {1, -1, -5});
    const scene::Scene s(std::move(positions), std::move(triangles), "overflow");
    const ItemSet items(s);
    ASSERT_EQ(items.size(), 6u) << "none is degenerate";
    ASSERT_EQ(items.max_magnitude(), INFINITY);
    const View view = camera_view(scene::PinholeCamera(scene::Viewpoint{}, 40, 30), 0.1, 100.0);
    const ItemBuffer out = render_like_reference(items, view, "overflow").out;
    std::map<std::uint32_t, int> seen;
    for (const std::uint32_t id : out.ids) ++seen[id];
    EXPECT_GT(seen[0], 0);
    EXPECT_GT(seen[3], 0);
    EXPECT_EQ(seen.count(1) + seen.count(2) + seen.count(4) + seen.count(5), 0u);
}

TEST(SoftRenderer, ATriangleAtReversedDepthMinusZeroIsDrawnAtZero) {
    // A view whose z row is its w row puts everything on the far plane,
    // and with -0 in the w row's last column the reversed-depth row is
    // (0, 0, 0, -0): corners with negative coordinates get e = -0, whose
    // bits are negative. pixel_depth draws such a triangle at +0 over
    // empty pixels; the SIMD path's tests before drawing must not take -0
    // for a depth that every pixel, even an empty one, already beats.
    std::vector<glm::vec3> positions = {
        {-0.6f, -0.6f, -1.0f}, {-0.1f, -0.6f, -1.0f}, {-0.1f, -0.1f, -1.0f}};
    const scene::Scene s(std::move(positions), {{0, 1, 2}}, "far plane");
    const ItemSet items(s);
    View view;
    view.width = view.height = 32;
    // glm is column-major: world_to_clip[column][row].
    view.world_to_clip = glm::dmat4(0.0);
    view.world_to_clip[0][0] = 1.0;   // x
    view.world_to_clip[1][1] = 1.0;   // y
    view.world_to_clip[2][2] = -1.0;  // z = -z_world
    view.world_to_clip[2][3] = -1.0;  // w = -z_world
    view.world_to_clip[3][3] = -0.0;
    const ItemBuffer out = render_like_reference(items, view, "far plane").out;
    int covered = 0;
    for (const std::uint32_t id : out.ids) covered += id == 0 ? 1 : 0;
    // Its box in pixels is about 8 x 8 (0.5 of the 16-pixel half width).
    EXPECT_GT(covered, 20);
}

TEST(SoftRenderer, OneRendererPerThreadGivesTheSamePicturesInParallel) {
    const scene::Scene s = scene::generate_rooms({}).scene;
    const ItemSet items(s);
    TestRng rng(71);
    const auto views = mixed_views(s, rng, 24);
    std::vector<ItemBuffer> sequential(views.size()), parallel(views.size());
    SoftRenderer one;
    for (std::size_t k = 0; k < views.size(); ++k) one.render(items, views[k].view, sequential[k]);
    std::vector<std::thread> threads;
    std::atomic<std::size_t> next{0};
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&] {
            SoftRenderer mine;
            for (std::size_t k; (k = next++) < views.size();)
                mine.render(items, views[k].view, parallel[k]);
        });
    }
    for (std::thread& t : threads) t.join();
    for (std::size_t k = 0; k < views.size(); ++k) {
        EXPECT_EQ(parallel[k].ids, sequential[k].ids) << views[k].name;
    }
}

TEST(ItemBuffer, VisibleAndTileListsCountEveryPixel) {
    const scene::Scene s = scene::generate_rooms({}).scene;
    TestRng rng(61);
    SoftRenderer renderer;
    for (const auto& view : mixed_views(s, rng, 6)) {
        ItemBuffer out;
        renderer.render(ItemSet(s), view.view, out);
        std::map<std::uint32_t, std::uint32_t> truth;
        for (std::uint32_t id : out.ids) {
            if (id != kNoItem) ++truth[id];
        }
        const auto visible = out.visible();
        ASSERT_EQ(visible.size(), truth.size());
        std::size_t k = 0;
        for (const auto& [id, count] : truth) {
            EXPECT_EQ(visible[k].id, id);
            EXPECT_EQ(visible[k].pixels, count);
            ++k;
        }
        for (int tiles : {1, 3, 4}) {
            const TileLists lists = out.tile_lists(tiles);
            std::map<std::uint32_t, std::uint32_t> summed;
            for (int ty = 0; ty < tiles; ++ty) {
                for (int tx = 0; tx < tiles; ++tx) {
                    const auto tile = lists.tile(tx, ty);
                    EXPECT_TRUE(std::is_sorted(tile.begin(), tile.end(),
                                               [](auto a, auto b) { return a.id < b.id; }));
                    // Every entry really is in that tile.
                    for (const ItemCount& item : tile) {
                        std::uint32_t here = 0;
                        for (int y = ty * out.height / tiles; y < (ty + 1) * out.height / tiles;
                             ++y)
                            for (int x = tx * out.width / tiles; x < (tx + 1) * out.width / tiles;
                                 ++x)
                                here += out.id_at(x, y) == item.id ? 1 : 0;
                        EXPECT_EQ(here, item.pixels);
                        summed[item.id] += item.pixels;
                    }
                }
            }
            EXPECT_EQ(summed, truth) << tiles << " tiles";
        }
    }
}

}  // namespace
}  // namespace rc5d::raster
