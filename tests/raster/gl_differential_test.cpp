// SoftRenderer against OpenGL (GlItemDrawer under EGL and under OSMesa, in
// both depth modes) on the very same requests: the scenes' own views (with
// the raster tests' depth range, and with `rc5d-cpu render`'s far deeper
// one) and point-sample and area-sample views of random cells at 32^2,
// 64^2, 128^2 and 512^2, whole scenes. Every pixel is equal or falls in one named class (see
// classify() in gl_pixel_class.h): a depth tie, an edge pixel, or a defect. The tests
// print the table and fail on any defect. They print too whether each scene
// meets the target of 99.98% of its covered pixels equal with
// --gl-depth 32f, and fail where the ties that depth precision decides
// (between faces that are not coplanar) exceed those 0.02%.
//
// Every test name starts with "GlDifferential." so that CTest can label
// them together.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "common/error.h"
#include "gl_pixel_class.h"
#include "pixel_check.h"
#include "raster/renderer.h"
#include "raster/soft_renderer.h"
#include "sample_views.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "tracer/bvh.h"

namespace rc5d::raster {
namespace {

using rc5d::testing::classify;
using rc5d::testing::DepthModel;
using rc5d::testing::Judgement;
using rc5d::testing::PixelClass;
using rc5d::testing::TestRng;
using rc5d::testing::TestView;

// Section: the runs.

struct Tally {
    std::size_t views = 0, covered = 0, equal = 0, tie = 0, edge = 0, defect = 0;
    // The ties between triangles whose exact depths are equal there
    // (overlapping coplanar faces, as game levels have): no depth precision
    // decides those, only each backend's rounding.
    std::size_t coplanar = 0;
    // Where the two differ, whose id the BVH's ray (DESIGN.md's ray of the
    // pixel) hits: soft's, GL's, or another.
    std::size_t bvh_soft = 0, bvh_gl = 0, bvh_other = 0;

    Tally& operator+=(const Tally& o) {
        views += o.views;
        covered += o.covered;
        equal += o.equal;
        tie += o.tie;
        edge += o.edge;
        defect += o.defect;
        coplanar += o.coplanar;
        bvh_soft += o.bvh_soft;
        bvh_gl += o.bvh_gl;
        bvh_other += o.bvh_other;
        return *this;
    }
    [[nodiscard]] double equal_share() const {
        return covered ? double(equal) / double(covered) : 1.0;
    }
    // The same counting coplanar ties as equal.
    [[nodiscard]] double equal_or_coplanar_share() const {
        return covered ? double(equal + coplanar) / double(covered) : 1.0;
    }
};

void print_header() {
    std::printf("%-15s %-6s %-5s %-3s %-6s %5s %9s %10s %6s %6s %6s %6s | %6s %6s %6s\n", "scene",
                "kind", "size", "z", "gl", "views", "covered", "equal", "tie", "(copl)", "edge",
                "defect", "bvh:s", "bvh:gl", "other");
}

void print_row(const std::string& scene, const std::string& kind, const std::string& size,
               const std::string& z, const std::string& gl, const Tally& t) {
    std::printf(
        "%-15s %-6s %-5s %-3s %-6s %5zu %9zu %9.5f%% %6zu %6zu %6zu %6zu | %6zu %6zu %6zu\n",
        scene.c_str(), kind.c_str(), size.c_str(), z.c_str(), gl.c_str(), t.views, t.covered,
        100.0 * t.equal_share(), t.tie, t.coplanar, t.edge, t.defect, t.bvh_soft, t.bvh_gl,
        t.bvh_other);
}

struct DifferentialView {
    // camera (camera_test_view), render (render_test_view), point, area
    std::string kind;
    int size;
    TestView view;
    ItemBuffer soft;
};

struct DifferentialScene {
    std::string name;
    scene::Scene scene;
    std::unique_ptr<ItemSet> items;
    std::unique_ptr<tracer::Bvh> bvh;
    std::vector<DifferentialView> views;
};

// A scene's viewpoint as `rc5d-cpu render --accel raster` draws it: the
// near plane at 1e-5 of the far one, which lies just past the scene's
// farthest corner (app/render_command.cpp), a far deeper range than
// camera_test_view's: where a classic depth buffer runs out of precision.
TestView render_test_view(const scene::Scene& s, const scene::Viewpoint& vp, int w, int h) {
    const scene::PinholeCamera camera(vp, w, h);
    double far = 0.0;
    const Aabb& b = s.bounds();
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 p(corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                           corner & 4 ? b.hi.z : b.lo.z);
        far = std::max(far, glm::dot(p - camera.eye(), camera.forward()));
    }
    far = std::max(far * 1.01, 1e-30);
    TestView t;
    t.name = "render view";
    t.view = camera_view(camera, far * 1e-5, far);
    t.pixel_ray = [camera](int i, int j) { return camera.ray(i, j); };
    return t;
}

bool empty(const ItemBuffer& b) {
    return std::all_of(b.ids.begin(), b.ids.end(), [](std::uint32_t id) { return id == kNoItem; });
}

// Views per kind at each size: fewer at 512^2, where one render costs what
// sixteen at 128^2 do.
constexpr std::array<int, 4> kSizes = {32, 64, 128, 512};
constexpr std::array<int, 4> kViewsPerKind = {6, 6, 6, 2};

// The scenes, their views and SoftRenderer's pictures of them, once for
// every test of the suite.
class GlDifferential : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        scenes_ = new std::vector<DifferentialScene>();
        TestRng rng(91);
        SoftRenderer soft;
        auto add = [&](std::string name, scene::Scene s,
                       const std::vector<scene::Viewpoint>& viewpoints) {
            DifferentialScene d;
            d.name = std::move(name);
            d.scene = std::move(s);
            d.items = std::make_unique<ItemSet>(d.scene);
            d.bvh = std::make_unique<tracer::Bvh>(d.scene);
            std::size_t next_viewpoint = 0;
            for (std::size_t k = 0; k < kSizes.size(); ++k) {
                const int n = kSizes[k];
                for (int v = 0; v < kViewsPerKind[k]; ++v) {
                    const auto& vp = viewpoints[next_viewpoint++ % viewpoints.size()];
                    d.views.push_back({"camera",
                                       n,
                                       rc5d::testing::camera_test_view(d.scene, vp, n, n, "view"),
                                       {}});
                    d.views.push_back({"render", n, render_test_view(d.scene, vp, n, n), {}});
                    d.views.push_back({"point",
                                       n,
                                       rc5d::testing::point_sample_test_view(d.scene, rng, n, n),
                                       {}});
                    d.views.push_back(
                        {"area", n, rc5d::testing::area_sample_test_view(d.scene, rng, n, n), {}});
                }
            }
            for (DifferentialView& v : d.views) {
                // A random cell's view may see nothing (an exit face of the
                // root box looks out of the scene): draw another, a few times.
                soft.render(*d.items, v.view.view, v.soft);
                for (int retry = 0; retry < 8 && v.kind != "camera" && empty(v.soft); ++retry) {
                    v.view =
                        v.kind == "point"
                            ? rc5d::testing::point_sample_test_view(d.scene, rng, v.size, v.size)
                            : rc5d::testing::area_sample_test_view(d.scene, rng, v.size, v.size);
                    soft.render(*d.items, v.view.view, v.soft);
                }
            }
            scenes_->push_back(std::move(d));
        };
        scene::RoomsScene rooms = scene::generate_rooms({});
        add("rooms", std::move(rooms.scene), rooms.views);
        for (const char* name :
             {"oa_dm1", "oa_dm2", "oa_dm5", "islandctf", "stanford-bunny", "teapot"}) {
            const auto path = rc5d::testing::shared_scene(std::string(name) + ".obj");
            if (!path) continue;
            add(name, scene::load_obj(*path),
                scene::load_views(path->parent_path() / (std::string(name) + ".views")));
        }
        if (scenes_->size() == 1) {
            std::printf("shared scenes not found in %s: the rooms scene only\n",
                        rc5d::testing::shared_scenes_dir().c_str());
        }
    }
    static void TearDownTestSuite() {
        delete scenes_;
        scenes_ = nullptr;
    }

    // Runs backend `context` in both depth modes over every view, prints
    // the table, fails on defects and on too few equal pixels with 32f.
    static void run(const std::string& context) {
        std::map<std::string, Tally> summary;  // scene, z
        std::vector<std::string> defects;
        for (const GlDepth depth : {GlDepth::k32f, GlDepth::k24}) {
            const std::string z(gl_depth_name(depth));
            const std::unique_ptr<Renderer> gl = make_renderer(context, {.gl_depth = depth});
            std::printf("%s\n", gl->description().c_str());
            print_header();
            for (const DifferentialScene& s : *scenes_) {
                std::map<std::pair<std::string, int>, Tally> rows;
                for (const DifferentialView& v : s.views) {
                    ItemBuffer got;
                    gl->render(*s.items, v.view.view, got);
                    Tally& t = rows[{v.kind, v.size}];
                    t.views += 1;
                    tally(s, v, got, depth, t, defects);
                }
                Tally scene_total;
                for (const std::string kind : {"camera", "render", "point", "area"}) {
                    for (const int size : kSizes) {
                        const Tally& t = rows[{kind, size}];
                        print_row(s.name, kind, std::to_string(size), z, context, t);
                        scene_total += t;
                    }
                }
                summary[s.name + " " + z] += scene_total;
            }
        }
        std::printf("summary (%s):\n", context.c_str());
        print_header();
        Tally all[2];
        std::vector<std::string> targets;
        for (const GlDepth depth : {GlDepth::k32f, GlDepth::k24}) {
            const std::string z(gl_depth_name(depth));
            for (const DifferentialScene& s : *scenes_) {
                const Tally& t = summary[s.name + " " + z];
                print_row(s.name, "all", "all", z, context, t);
                all[depth == GlDepth::k24] += t;
                // The target, 99.98% equal with 32f, is printed; what depth
                // precision decides (ties between faces that are not
                // coplanar) must stay within its 0.02%.
                if (depth == GlDepth::k32f) {
                    targets.push_back(s.name + (t.equal_share() >= 0.9998 ? ": met" : ": not met") +
                                      " (" + std::to_string(t.covered - t.equal) +
                                      " differing: " + std::to_string(t.coplanar) + " coplanar, " +
                                      std::to_string(t.edge) + " edge, " +
                                      std::to_string(t.tie - t.coplanar) + " other ties)");
                    EXPECT_LE(double(t.tie - t.coplanar), 0.0002 * double(t.covered))
                        << s.name << ": depth ties between faces that are not coplanar";
                }
            }
            print_row("all", "all", "all", z, context, all[depth == GlDepth::k24]);
        }
        std::printf("target, 99.98%% of covered pixels equal with 32f (%s):\n", context.c_str());
        for (const std::string& line : targets) std::printf("  %s\n", line.c_str());
        EXPECT_EQ(all[0].defect + all[1].defect, 0u);
        for (std::size_t k = 0; k < defects.size() && k < 10; ++k) {
            ADD_FAILURE() << "defect: " << defects[k];
        }
    }

    // Windows of backend `context`'s renders (View::window: the frame's
    // viewport offset) against its own render of the whole view, cropped,
    // with 32f depth on the views up to 128^2: the left half, a centre
    // quarter and a random window of each. A pixel that differs is judged
    // as above in the frame's pixel grid: the backend's float viewport
    // transform places the corners a little differently when the viewport
    // moves, which only edge pixels and ties may show.
    static void run_windows(const std::string& context) {
        const std::unique_ptr<Renderer> gl = make_renderer(context, {.gl_depth = GlDepth::k32f});
        TestRng rng(29);
        Tally t;
        std::vector<std::string> defects;
        for (const DifferentialScene& s : *scenes_) {
            for (const DifferentialView& v : s.views) {
                if (v.size > 128) continue;
                const View& view = v.view.view;
                ItemBuffer whole;
                gl->render(*s.items, view, whole);
                const DepthModel model(s.scene, view);
                const rc5d::testing::PixelCheck edges(s.scene, view);
                const int w = view.width, h = view.height;
                const int x0 = int(rng.below(std::uint32_t(w))),
                          y0 = int(rng.below(std::uint32_t(h)));
                const std::array<std::array<int, 4>, 3> boxes = {
                    {{0, 0, w / 2, h},
                     {w / 4, h / 4, w / 2, h / 2},
                     {x0, y0, 1 + int(rng.below(std::uint32_t(w - x0))),
                      1 + int(rng.below(std::uint32_t(h - y0)))}}};
                for (const auto& [bx, by, bw, bh] : boxes) {
                    ItemBuffer got;
                    gl->render(*s.items, view.window(bx, by, bw, bh), got);
                    ++t.views;
                    for (int j = 0; j < bh; ++j) {
                        for (int i = 0; i < bw; ++i) {
                            const std::uint32_t a = whole.id_at(bx + i, by + j),
                                                b = got.id_at(i, j);
                            if (a == kNoItem && b == kNoItem) continue;
                            ++t.covered;
                            if (a == b) {
                                ++t.equal;
                                continue;
                            }
                            const Judgement judgement =
                                classify(model, edges, GlDepth::k32f, a, b, bx + i, by + j);
                            if (judgement.kind == PixelClass::kTie) ++t.tie;
                            if (judgement.kind == PixelClass::kEdge) ++t.edge;
                            if (judgement.kind == PixelClass::kDefect) {
                                ++t.defect;
                                defects.push_back(s.name + " " + v.kind + " " +
                                                  std::to_string(v.size) + ": " + judgement.detail);
                            }
                        }
                    }
                }
            }
        }
        std::printf(
            "%s, windows of the frame: %zu windows, %zu covered pixels, %zu equal to the whole "
            "render's (%.4f%%), %zu edge, %zu tie, %zu defects\n",
            context.c_str(), t.views, t.covered, t.equal, 100.0 * t.equal_share(), t.edge, t.tie,
            t.defect);
        EXPECT_GT(t.covered, 0u);
        EXPECT_EQ(t.defect, 0u);
        // A window drawn from the wrong part of the frame leaves many pixels
        // unequal. (A viewport off by one pixel leaves 99.98% equal, large
        // triangles covering both neighbours, but shows as defects: 3 here
        // when tried.)
        EXPECT_GE(t.equal_share(), 0.999) << context << ": windows against the whole render";
        for (std::size_t k = 0; k < defects.size() && k < 10; ++k) {
            ADD_FAILURE() << "defect: " << defects[k];
        }
    }

private:
    static void tally(const DifferentialScene& s, const DifferentialView& v, const ItemBuffer& gl,
                      GlDepth depth, Tally& t, std::vector<std::string>& defects) {
        const View& view = v.view.view;
        const DepthModel model(s.scene, view);
        const rc5d::testing::PixelCheck edges(s.scene, view);
        for (int j = 0; j < view.height; ++j) {
            for (int i = 0; i < view.width; ++i) {
                const std::uint32_t a = v.soft.id_at(i, j), b = gl.id_at(i, j);
                if (a == kNoItem && b == kNoItem) continue;
                ++t.covered;
                if (a == b) {
                    ++t.equal;
                    continue;
                }
                const std::uint32_t truth = s.bvh->closest_hit(v.view.pixel_ray(i, j)).id;
                ++(truth == a ? t.bvh_soft : truth == b ? t.bvh_gl : t.bvh_other);
                const Judgement judgement = classify(model, edges, depth, a, b, i, j);
                switch (judgement.kind) {
                    case PixelClass::kTie:
                        ++t.tie;
                        t.coplanar += judgement.coplanar ? 1 : 0;
                        break;
                    case PixelClass::kEdge:
                        ++t.edge;
                        break;
                    case PixelClass::kDefect:
                        ++t.defect;
                        defects.push_back(s.name + " " + v.view.name + " " + v.kind + " " +
                                          std::to_string(v.size) + " " +
                                          std::string(gl_depth_name(depth)) + ": " +
                                          judgement.detail);
                        break;
                    case PixelClass::kEqual:
                        break;
                }
            }
        }
    }

    static std::vector<DifferentialScene>* scenes_;
};

std::vector<DifferentialScene>* GlDifferential::scenes_ = nullptr;

// A context the build lacks, or this machine cannot give, skips visibly.
bool available(const std::string& context, std::string& why) {
    try {
        static_cast<void>(make_renderer(context));
        return true;
    } catch (const Error& e) {
        why = e.what();
        return false;
    }
}

TEST_F(GlDifferential, EglMatchesSoftButForTiesAndEdges) {
    std::string why;
    if (!available("egl", why)) GTEST_SKIP() << "no egl backend here: " << why;
    run("egl");
}

TEST_F(GlDifferential, OsmesaMatchesSoftButForTiesAndEdges) {
    std::string why;
    if (!available("osmesa", why)) GTEST_SKIP() << "no osmesa backend here: " << why;
    run("osmesa");
}

TEST_F(GlDifferential, EglWindowsAreTheirFramesPixelsButForTiesAndEdges) {
    std::string why;
    if (!available("egl", why)) GTEST_SKIP() << "no egl backend here: " << why;
    run_windows("egl");
}

TEST_F(GlDifferential, OsmesaWindowsAreTheirFramesPixelsButForTiesAndEdges) {
    std::string why;
    if (!available("osmesa", why)) GTEST_SKIP() << "no osmesa backend here: " << why;
    run_windows("osmesa");
}

// Two walls facing the eye along +X, at x = far_x (ids 0, 1) and near_x
// (ids 2, 3), each two triangles over y, z in [-3, 3].
scene::Scene two_walls(float far_x, float near_x) {
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;
    for (const float x : {far_x, near_x}) {
        const auto base = static_cast<std::uint32_t>(positions.size());
        for (const float y : {-3.0f, 3.0f}) {
            for (const float z : {-3.0f, 3.0f}) positions.emplace_back(x, y, z);
        }
        triangles.push_back({base, base + 1, base + 3});
        triangles.push_back({base, base + 3, base + 2});
    }
    return scene::Scene(positions, triangles, "two walls");
}

// A view from the origin along +X whose near plane is 1e-4 away.
View walls_view() {
    PointSampleView p;
    p.face = DirectionFace{0};
    p.near = 1e-4;
    p.far = 3.0;
    return p.view(64, 64);
}

// The classes themselves: a picture that shows the far wall where the near
// one is 0.5 nearer is all defects but the pixels on the walls' diagonals
// (edges); one that shows nothing is all defects; with walls 4e-5 apart
// (reversed depths 1e-9 apart, the bounds' 2e-10 for float and 6e-8 for 24
// bits) the far wall is a tie for a 24-bit buffer, and still a defect for
// 32f.
TEST_F(GlDifferential, ClassifierNamesPlantedErrors) {
    const View view = walls_view();
    auto count = [&](const scene::Scene& walls, GlDepth depth, std::uint32_t shown) {
        const DepthModel model(walls, view);
        const rc5d::testing::PixelCheck edges(walls, view);
        ItemBuffer soft;
        SoftRenderer().render(ItemSet(walls), view, soft);
        std::map<PixelClass, int> classes;
        for (int j = 0; j < view.height; ++j) {
            for (int i = 0; i < view.width; ++i) {
                // The far wall's triangle on the same side of the diagonal.
                const std::uint32_t a = soft.id_at(i, j);
                const std::uint32_t b = shown == kNoItem ? kNoItem : a - 2;
                ++classes[classify(model, edges, depth, a, b, i, j).kind];
            }
        }
        return classes;
    };
    const int pixels = view.width * view.height;
    const scene::Scene apart = two_walls(2.0f, 1.5f);
    for (const GlDepth depth : {GlDepth::k32f, GlDepth::k24}) {
        auto far = count(apart, depth, 0);
        EXPECT_EQ(far[PixelClass::kDefect] + far[PixelClass::kEdge], pixels);
        EXPECT_LE(far[PixelClass::kEdge], 2 * view.width);
        auto none = count(apart, depth, kNoItem);
        EXPECT_EQ(none[PixelClass::kDefect] + none[PixelClass::kEdge], pixels);
    }
    const scene::Scene close = two_walls(2.0f, 2.0f - 4e-5f);
    auto close_24 = count(close, GlDepth::k24, 0);
    EXPECT_EQ(close_24[PixelClass::kTie] + close_24[PixelClass::kEdge], pixels);
    auto close_32 = count(close, GlDepth::k32f, 0);
    EXPECT_EQ(close_32[PixelClass::kDefect] + close_32[PixelClass::kEdge], pixels);
}

// A triangle edge-on to the line of sight (its plane along the rays: an
// area-sample looking along a wall) has no depth at a pixel, yet every pixel
// it covers lies on its edges: 0.002 pixel from its segment is an edge, as
// for any other triangle (1/256 pixel plus its float position bound).
TEST_F(GlDifferential, ClassifierCallsAnEdgeOnTrianglesPixelsEdges) {
    const float z = (5.5f + 0.002f) / 16;
    const scene::Scene wall({{2, -1, z}, {3, -1, z}, {2, 2, z}}, {{0, 1, 2}}, "edge-on wall");
    AreaSampleView a;  // rays along +X from the face x = 1 of the unit box
    a.face = DirectionFace{0};
    a.far = 10;
    const View view = a.view(16, 16);
    const DepthModel model(wall, view);
    const rc5d::testing::PixelCheck edges(wall, view);
    int row = 0;
    for (int j = 1; j < 16; ++j) {
        if (edges.edge_distance(0, 8, j) < edges.edge_distance(0, 8, row)) row = j;
    }
    EXPECT_NEAR(edges.edge_distance(0, 8, row), 0.002, 1e-4);
    EXPECT_TRUE(std::isnan(model.at(0, 8, row).r));
    EXPECT_EQ(classify(model, edges, GlDepth::k32f, kNoItem, 0, 8, row).kind, PixelClass::kEdge);
    EXPECT_EQ(classify(model, edges, GlDepth::k32f, 0, kNoItem, 8, row).kind, PixelClass::kEdge);
}

// Two walls 2 units away, the nearer 4e-6 nearer, in a view whose near
// plane is 1e-4 away: their classic window depths differ by 1e-10, far
// below 24 bits, their reversed depths by 6e-6 relative, far above float's
// rounding. The farther wall has the smaller ids, so where 24 bits tie, it
// wins.
TEST_F(GlDifferential, ReversedFloatDepthSeparatesWhat24BitsCannot) {
    const scene::Scene walls = two_walls(2.0f, 2.0f - 4e-6f);
    const ItemSet items(walls);
    const View view = walls_view();
    auto near_wall_everywhere = [](const ItemBuffer& b) {
        return std::all_of(b.ids.begin(), b.ids.end(), [](std::uint32_t id) { return id >= 2; });
    };
    ItemBuffer soft;
    SoftRenderer().render(items, view, soft);
    EXPECT_TRUE(near_wall_everywhere(soft));
    int contexts = 0;
    for (const char* context : {"egl", "osmesa"}) {
        std::string why;
        if (!available(context, why)) {
            std::printf("no %s backend here: %s\n", context, why.c_str());
            continue;
        }
        ++contexts;
        ItemBuffer gl32, gl24;
        make_renderer(context, {.gl_depth = GlDepth::k32f})->render(items, view, gl32);
        make_renderer(context, {.gl_depth = GlDepth::k24})->render(items, view, gl24);
        EXPECT_TRUE(near_wall_everywhere(gl32)) << context;
        EXPECT_FALSE(near_wall_everywhere(gl24)) << context << ": 24 bits should not resolve it";
        EXPECT_EQ(gl32.ids, soft.ids) << context;
    }
    if (contexts == 0) GTEST_SKIP() << "no OpenGL backend here";
}

// Four rectangles meeting on a row and a column of pixel centres, each two
// triangles, seen by an orthographic view: which triangle takes the pixels
// on a shared edge is the fill rule alone, and OpenGL must split them as
// SoftRenderer does (the drawer's window y runs down the rows for this).
TEST_F(GlDifferential, SharedEdgesOnPixelCentresSplitAsSoftDoes) {
    constexpr int kSize = 16;
    const float zc = (5 + 0.5f) / kSize, yc = (9 + 0.5f) / kSize;
    std::vector<glm::vec3> positions;
    std::vector<scene::Triangle> triangles;
    auto rectangle = [&](float y0, float y1, float z0, float z1) {
        const auto base = static_cast<std::uint32_t>(positions.size());
        positions.insert(positions.end(), {{2, y0, z0}, {2, y1, z0}, {2, y0, z1}, {2, y1, z1}});
        triangles.push_back({base, base + 1, base + 3});
        triangles.push_back({base, base + 3, base + 2});
    };
    rectangle(-1, yc, -1, zc);
    rectangle(yc, 2, -1, zc);
    rectangle(-1, yc, zc, 2);
    rectangle(yc, 2, zc, 2);
    const scene::Scene quads(positions, triangles, "four rectangles");
    AreaSampleView a;  // rays along +X from the face x = 1 of the unit box
    a.face = DirectionFace{0};
    a.far = 10;
    const View view = a.view(kSize, kSize);
    const ItemSet items(quads);
    ItemBuffer soft;
    SoftRenderer().render(items, view, soft);
    int contexts = 0;
    for (const char* context : {"egl", "osmesa"}) {
        std::string why;
        if (!available(context, why)) continue;
        ++contexts;
        for (const GlDepth depth : {GlDepth::k32f, GlDepth::k24}) {
            ItemBuffer gl;
            make_renderer(context, {.gl_depth = depth})->render(items, view, gl);
            EXPECT_EQ(gl.ids, soft.ids) << context << " " << gl_depth_name(depth);
        }
    }
    if (contexts == 0) GTEST_SKIP() << "no OpenGL backend here";
}

}  // namespace
}  // namespace rc5d::raster
