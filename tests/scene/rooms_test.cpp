// The procedural rooms scene: deterministic, closed, clean triangles, and
// viewpoints that stand in free space at eye height.
#include "scene/rooms.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/error.h"
#include "scene/obj.h"
#include "test_support.h"

namespace rc5d::scene {
namespace {

// Generating the default scene takes a moment; most tests share one.
const RoomsScene& default_rooms() {
    static const RoomsScene rooms = generate_rooms(RoomsConfig{});
    return rooms;
}

bool same_views(const std::vector<Viewpoint>& a, const std::vector<Viewpoint>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k) {
        if (a[k].position != b[k].position || a[k].direction != b[k].direction ||
            a[k].up != b[k].up || a[k].fovy_degrees != b[k].fovy_degrees)
            return false;
    }
    return true;
}

// Brute-force ray casting, in double, over every triangle ---------------------

// Moller-Trumbore; the distance along a unit direction, or nothing.
std::optional<double> hit_distance(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a,
                                   const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e1 = b - a, e2 = c - a;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-18) return std::nullopt;
    const glm::dvec3 s = o - a;
    const double u = glm::dot(s, p) / det;
    if (u < 0.0 || u > 1.0) return std::nullopt;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) / det;
    if (v < 0.0 || u + v > 1.0) return std::nullopt;
    const double t = glm::dot(e2, q) / det;
    if (t <= 0.0) return std::nullopt;
    return t;
}

class RayCaster {
public:
    explicit RayCaster(const Scene& scene) {
        for (std::uint32_t id = 0; id < scene.triangle_count(); ++id) {
            const auto v = scene.vertices(id);
            corners_.push_back({glm::dvec3(v[0]), glm::dvec3(v[1]), glm::dvec3(v[2])});
        }
    }
    // Distance to the nearest hit along the unit direction `d`.
    [[nodiscard]] std::optional<double> nearest(const glm::dvec3& o, const glm::dvec3& d) const {
        std::optional<double> best;
        for (const auto& t : corners_) {
            const std::optional<double> hit = hit_distance(o, d, t[0], t[1], t[2]);
            if (hit && (!best || *hit < *best)) best = hit;
        }
        return best;
    }

private:
    std::vector<std::array<glm::dvec3, 3>> corners_;
};

// Evenly spread unit directions (a Fibonacci lattice).
std::vector<glm::dvec3> sphere_directions(int n) {
    std::vector<glm::dvec3> directions;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < n; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / n;
        const double r = std::sqrt(1.0 - z * z);
        directions.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
    }
    return directions;
}

// Determinism -------------------------------------------------------------------

TEST(Rooms, SameConfigGivesTheSameSceneAndViews) {
    const RoomsConfig config{3, 2, 42, 3};
    const RoomsScene a = generate_rooms(config);
    const RoomsScene b = generate_rooms(config);
    EXPECT_EQ(a.scene.hash(), b.scene.hash());
    EXPECT_TRUE(std::equal(a.scene.positions().begin(), a.scene.positions().end(),
                           b.scene.positions().begin(), b.scene.positions().end()));
    EXPECT_TRUE(std::equal(a.scene.triangles().begin(), a.scene.triangles().end(),
                           b.scene.triangles().begin(), b.scene.triangles().end()));
    EXPECT_TRUE(same_views(a.views, b.views));
}

// The default scene's hash as GCC 12 and Clang 14 builds both give it. A
// generator that let the compiler pick the order of two draws from the
// random stream (the arguments of one call are evaluated in an unspecified
// order) gave Clang another scene; this pins the scene across compilers and
// machines, as DESIGN.md's determinism asks of everything made from it.
TEST(Rooms, DefaultSceneIsTheSameOnEveryCompiler) {
    EXPECT_EQ(hash_hex(default_rooms().scene.hash()), "1f5235703619666e");
}

TEST(Rooms, DifferentSeedsGiveDifferentScenes) {
    const RoomsScene a = generate_rooms({4, 4, 1, 2});
    const RoomsScene b = generate_rooms({4, 4, 2, 2});
    EXPECT_NE(a.scene.hash(), b.scene.hash());
    EXPECT_FALSE(same_views(a.views, b.views));
}

TEST(Rooms, SourceNamesTheConfig) {
    EXPECT_EQ(default_rooms().scene.source(), "rooms(4x4,seed=1,detail=2)");
    EXPECT_EQ(generate_rooms({2, 5, 77, 1}).scene.source(), "rooms(2x5,seed=77,detail=1)");
}

// Size and triangle quality ----------------------------------------------------

TEST(Rooms, DefaultSceneHasTensOfThousandsOfTriangles) {
    const Scene& scene = default_rooms().scene;
    std::printf("default rooms scene: %u triangles, %zu vertices, %zu views, hash %s\n",
                scene.triangle_count(), scene.positions().size(), default_rooms().views.size(),
                hash_hex(scene.hash()).c_str());
    EXPECT_GE(scene.triangle_count(), 30000u);
    EXPECT_LE(scene.triangle_count(), 60000u);
}

TEST(Rooms, NoTriangleIsDegenerate) {
    EXPECT_EQ(default_rooms().scene.degenerate_count(), 0u);
    for (const RoomsConfig& config :
         {RoomsConfig{1, 1, 5, 1}, RoomsConfig{2, 3, 9, 8}, RoomsConfig{5, 1, 123, 4}}) {
        const Scene scene = generate_rooms(config).scene;
        EXPECT_EQ(scene.degenerate_count(), 0u) << scene.source();
    }
}

// Far from the origin float corners are coarse; the finest tessellation must
// still keep every triangle's corners apart.
TEST(Rooms, FineDetailFarFromTheOriginHasNoDegenerateTriangles) {
    const RoomsScene rooms = generate_rooms({64, 1, 3, 8});
    EXPECT_GT(rooms.scene.bounds().hi.x, 380.0f);
    EXPECT_EQ(rooms.scene.degenerate_count(), 0u);
}

TEST(Rooms, MoreDetailGivesMoreTriangles) {
    std::uint32_t previous = 0;
    for (int detail = 1; detail <= 8; ++detail) {
        const RoomsScene rooms = generate_rooms({2, 2, 11, detail});
        EXPECT_GT(rooms.scene.triangle_count(), previous) << "detail " << detail;
        previous = rooms.scene.triangle_count();
    }
}

// Every part is a closed, consistently wound mesh with shared vertices: each
// directed edge appears once, and its reverse once.
TEST(Rooms, EveryEdgeIsSharedByTwoOppositelyWoundTriangles) {
    const RoomsScene other = generate_rooms({3, 2, 42, 5});
    for (const Scene* scene : {&default_rooms().scene, &other.scene}) {
        std::unordered_map<std::uint64_t, int> directed;
        for (const Triangle& t : scene->triangles()) {
            for (std::size_t k = 0; k < 3; ++k) {
                const std::uint64_t a = t[k], b = t[(k + 1) % 3];
                ++directed[a << 32 | b];
            }
        }
        std::size_t bad = 0;
        for (const auto& [edge, count] : directed) {
            const auto reverse = directed.find((edge << 32) | (edge >> 32));
            if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
        }
        EXPECT_EQ(bad, 0u) << "of " << directed.size() << " directed edges in " << scene->source();
    }
}

// Views ------------------------------------------------------------------------

TEST(Rooms, EveryRoomHasTwoToFourLevelViews) {
    for (const RoomsConfig& config : {RoomsConfig{}, RoomsConfig{3, 5, 8, 1}}) {
        const RoomsScene rooms = generate_rooms(config);
        const auto count = static_cast<int>(rooms.views.size());
        EXPECT_GE(count, 2 * config.rooms_x * config.rooms_y);
        EXPECT_LE(count, 4 * config.rooms_x * config.rooms_y);
        for (const Viewpoint& view : rooms.views) {
            EXPECT_EQ(viewpoint_problem(view), "");
            EXPECT_EQ(view.up, glm::dvec3(0.0, 0.0, 1.0));
            EXPECT_EQ(view.fovy_degrees, 60.0);
            EXPECT_DOUBLE_EQ(view.position.z, 1.6);
            // Roughly horizontal: within 6 degrees of level.
            const double slope = view.direction.z / std::hypot(view.direction.x, view.direction.y);
            EXPECT_LT(std::abs(slope), std::tan(6.0 * std::numbers::pi / 180.0));
        }
    }
}

TEST(Rooms, ViewsStandAtEyeHeightAboveTheFloor) {
    const RoomsScene& rooms = default_rooms();
    const RayCaster caster(rooms.scene);
    for (const Viewpoint& view : rooms.views) {
        const std::optional<double> down = caster.nearest(view.position, {0.0, 0.0, -1.0});
        ASSERT_TRUE(down.has_value());
        EXPECT_GE(*down, 1.2);
        EXPECT_LE(*down, 2.0);
    }
}

// From every view every ray hits something (no ray escapes the building),
// and nothing is within 0.3 m (the eye is in free space, not inside an object).
TEST(Rooms, ViewsAreInFreeSpaceInsideAClosedBuilding) {
    const RoomsScene& rooms = default_rooms();
    const RayCaster caster(rooms.scene);
    const std::vector<glm::dvec3> directions = sphere_directions(64);
    for (std::size_t k = 0; k < rooms.views.size(); ++k) {
        for (const glm::dvec3& d : directions) {
            const std::optional<double> hit = caster.nearest(rooms.views[k].position, d);
            ASSERT_TRUE(hit.has_value())
                << "view " << k << " direction " << d.x << ' ' << d.y << ' ' << d.z;
            EXPECT_GT(*hit, 0.3) << "view " << k;
        }
    }
}

// A walkability map at 0.1 m: a cell is blocked when any triangle reaching
// between ankle and head height covers it (by its bounding box, which only
// blocks more). A person 0.4 m wide must be able to walk from the first view
// to every other, so no room is closed off and no doorway blocked.
TEST(Rooms, EveryViewCanBeWalkedTo) {
    const RoomsScene& rooms = default_rooms();
    const Scene& scene = rooms.scene;
    constexpr double kCell = 0.1;
    constexpr int kBody = 2;  // cells of clearance each side
    const double x0 = scene.bounds().lo.x, y0 = scene.bounds().lo.y;
    const int nx = static_cast<int>((scene.bounds().hi.x - x0) / kCell) + 1;
    const int ny = static_cast<int>((scene.bounds().hi.y - y0) / kCell) + 1;
    auto cell_x = [&](double x) {
        return std::clamp(static_cast<int>((x - x0) / kCell), 0, nx - 1);
    };
    auto cell_y = [&](double y) {
        return std::clamp(static_cast<int>((y - y0) / kCell), 0, ny - 1);
    };
    std::vector<char> blocked(static_cast<std::size_t>(nx * ny), 0);
    for (std::uint32_t id = 0; id < scene.triangle_count(); ++id) {
        const auto v = scene.vertices(id);
        const float z_lo = std::min({v[0].z, v[1].z, v[2].z});
        const float z_hi = std::max({v[0].z, v[1].z, v[2].z});
        if (z_hi < 0.05f || z_lo > 1.9f) continue;
        const int i0 = cell_x(std::min({v[0].x, v[1].x, v[2].x})) - kBody;
        const int i1 = cell_x(std::max({v[0].x, v[1].x, v[2].x})) + kBody;
        const int j0 = cell_y(std::min({v[0].y, v[1].y, v[2].y})) - kBody;
        const int j1 = cell_y(std::max({v[0].y, v[1].y, v[2].y})) + kBody;
        for (int j = std::max(j0, 0); j <= std::min(j1, ny - 1); ++j)
            for (int i = std::max(i0, 0); i <= std::min(i1, nx - 1); ++i)
                blocked[static_cast<std::size_t>(j * nx + i)] = 1;
    }
    std::vector<char> reached(blocked.size(), 0);
    std::vector<int> todo;
    const glm::dvec3 start = rooms.views.front().position;
    const int first = cell_y(start.y) * nx + cell_x(start.x);
    ASSERT_EQ(blocked[static_cast<std::size_t>(first)], 0);
    reached[static_cast<std::size_t>(first)] = 1;
    todo.push_back(first);
    while (!todo.empty()) {
        const int c = todo.back();
        todo.pop_back();
        const int i = c % nx, j = c / nx;
        for (const auto& [di, dj] :
             {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
            if (i + di < 0 || i + di >= nx || j + dj < 0 || j + dj >= ny) continue;
            const auto n = static_cast<std::size_t>((j + dj) * nx + i + di);
            if (blocked[n] || reached[n]) continue;
            reached[n] = 1;
            todo.push_back(static_cast<int>(n));
        }
    }
    for (std::size_t k = 0; k < rooms.views.size(); ++k) {
        const glm::dvec3 p = rooms.views[k].position;
        EXPECT_TRUE(reached[static_cast<std::size_t>(cell_y(p.y) * nx + cell_x(p.x))])
            << "view " << k << " at " << p.x << ' ' << p.y;
    }
}

// Bad configs ----------------------------------------------------------------------

// The message starts with the option, as the command line prints it.
void expect_bad_config(const RoomsConfig& config, const std::string& option,
                       const std::string& problem) {
    const std::string message = testing::expect_error([&] { (void)generate_rooms(config); },
                                                      ErrorKind::kBadInput, {problem});
    EXPECT_EQ(message.rfind(option + ": ", 0), 0u) << message;
}

TEST(Rooms, RejectsRoomCountsOutsideOneToSixtyFour) {
    expect_bad_config({0, 4, 1, 2}, "--rooms", "rooms along X must be between 1 and 64, not 0");
    expect_bad_config({4, 65, 1, 2}, "--rooms", "rooms along Y must be between 1 and 64, not 65");
    expect_bad_config({-3, 4, 1, 2}, "--rooms", "not -3");
    EXPECT_NO_THROW((void)generate_rooms({1, 1, 1, 1}));
    EXPECT_NO_THROW((void)generate_rooms({64, 1, 1, 1}));
}

TEST(Rooms, RejectsDetailOutsideOneToEight) {
    expect_bad_config({4, 4, 1, 0}, "--detail", "must be between 1 and 8, not 0");
    expect_bad_config({4, 4, 1, 9}, "--detail", "must be between 1 and 8, not 9");
}

// Files --------------------------------------------------------------------------

TEST(Rooms, DefaultSceneRoundTripsThroughObj) {
    const Scene& scene = default_rooms().scene;
    const Scene back = parse_obj(format_obj(scene, "rooms"), "rooms.obj");
    EXPECT_EQ(back.triangle_count(), scene.triangle_count());
    EXPECT_EQ(back.hash(), scene.hash());
}

TEST(Rooms, ViewsRoundTripThroughAViewsFile) {
    const std::vector<Viewpoint>& views = default_rooms().views;
    EXPECT_TRUE(same_views(parse_views(format_views(views, "rooms"), "rooms.views"), views));
}

}  // namespace
}  // namespace rc5d::scene
