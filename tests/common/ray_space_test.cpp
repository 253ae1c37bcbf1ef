// The ray-space conventions (common/ray_space.h) against brute force: exit
// sides against where random rays of a cell really leave its box, splits
// against containment of random rays, direction coordinates against
// DESIGN.md's formulas on the awkward directions (face boundaries, axes,
// zeros of both signs), box entry against points along the ray.
#include "common/ray_space.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "test_support.h"

namespace rc5d {
namespace {

using rc5d::testing::TestRng;

constexpr float kInf = std::numeric_limits<float>::infinity();

// A random cell: a random face, a box inside [-4, 4]^3 and a rectangle
// inside [-1, 1]^2, each interval at least a tenth of its range.
Cell5D random_cell(TestRng& rng) {
    const DirectionFace face{int(rng.below(6))};
    glm::dvec3 lo, hi;
    for (int k = 0; k < 3; ++k) {
        lo[k] = rng.uniform(-4.0, 3.0);
        hi[k] = rng.uniform(lo[k] + 0.5, 4.0);
    }
    Cell5D cell = Cell5D::root(face, lo, hi);
    cell.u0 = rng.uniform(-1.0, 0.8);
    cell.u1 = rng.uniform(cell.u0 + 0.1, 1.0);
    cell.v0 = rng.uniform(-1.0, 0.8);
    cell.v1 = rng.uniform(cell.v0 + 0.1, 1.0);
    return cell;
}

// A random ray of the cell, in double.
void random_ray_of(const Cell5D& cell, TestRng& rng, glm::dvec3& org, glm::dvec3& dir) {
    for (int k = 0; k < 3; ++k) org[k] = rng.uniform(cell.lo[k], cell.hi[k]);
    dir = cell.face.direction(rng.uniform(cell.u0, cell.u1), rng.uniform(cell.v0, cell.v1));
}

// Where the ray leaves the box: the side whose slab it leaves first.
BoxSide exit_side_by_slabs(const Cell5D& cell, const glm::dvec3& org, const glm::dvec3& dir) {
    double best = std::numeric_limits<double>::infinity();
    BoxSide side;
    for (int k = 0; k < 3; ++k) {
        if (dir[k] == 0.0) continue;
        const bool high = dir[k] > 0.0;
        const double t = ((high ? cell.hi[k] : cell.lo[k]) - org[k]) / dir[k];
        if (t < best) {
            best = t;
            side = {k, high};
        }
    }
    return side;
}

std::set<std::pair<int, bool>> as_set(const Cell5D::ExitSides& sides) {
    std::set<std::pair<int, bool>> out;
    for (const BoxSide& s : sides) out.insert({s.axis, s.high});
    return out;
}

// Direction coordinates -------------------------------------------------------------

TEST(DirectionCoordinates, MatchDesignMdOnEveryFace) {
    TestRng rng(1);
    for (int f = 0; f < 6; ++f) {
        const DirectionFace face{f};
        for (int n = 0; n < 1000; ++n) {
            const double u = rng.uniform(-1.0, 1.0), v = rng.uniform(-1.0, 1.0);
            const double scale = rng.uniform(0.01, 100.0);
            const glm::vec3 d = glm::vec3(face.direction(u, v) * scale);
            const DirectionCoordinates c = direction_coordinates(d);
            ASSERT_EQ(c.face.face, f);
            const int a = f / 2, b = (a + 1) % 3, cc = (a + 2) % 3;
            EXPECT_EQ(c.u, double(d[b]) / std::abs(double(d[a])));
            EXPECT_EQ(c.v, double(d[cc]) / std::abs(double(d[a])));
            EXPECT_NEAR(c.u, u, 1e-6);
            EXPECT_NEAR(c.v, v, 1e-6);
        }
    }
}

TEST(DirectionCoordinates, TiesGoToTheLowestAxis) {
    // |x| = |y|: +X or -X, never Y.
    EXPECT_EQ(direction_coordinates({1, 1, 0}).face.face, 0);
    EXPECT_EQ(direction_coordinates({-1, 1, 0}).face.face, 1);
    EXPECT_EQ(direction_coordinates({-2, -2, 1}).face.face, 1);
    // |y| = |z| > |x|: Y.
    EXPECT_EQ(direction_coordinates({0.5f, -3, 3}).face.face, 3);
    // All equal: X.
    EXPECT_EQ(direction_coordinates({1, 1, 1}).face.face, 0);
    EXPECT_EQ(direction_coordinates({-1, -1, -1}).face.face, 1);
    // On the boundary the coordinates are exactly +-1.
    const DirectionCoordinates c = direction_coordinates({-2, 2, -2});
    EXPECT_EQ(c.face.face, 1);
    EXPECT_EQ(c.u, 1.0);
    EXPECT_EQ(c.v, -1.0);
}

TEST(DirectionCoordinates, AxesAndSignedZeros) {
    const float z = 0.0f, nz = -0.0f;
    struct Case {
        glm::vec3 d;
        int face;
    } cases[] = {{{1, z, z}, 0},   {{-1, z, z}, 1},  {{z, 1, z}, 2},   {{z, -1, z}, 3},
                 {{z, z, 1}, 4},   {{z, z, -1}, 5},  {{1, nz, nz}, 0}, {{-1, nz, z}, 1},
                 {{nz, 1, nz}, 2}, {{nz, nz, -1}, 5}};
    for (const Case& c : cases) {
        const DirectionCoordinates dc = direction_coordinates(c.d);
        EXPECT_EQ(dc.face.face, c.face) << c.d.x << " " << c.d.y << " " << c.d.z;
        EXPECT_EQ(dc.u, 0.0);
        EXPECT_EQ(dc.v, 0.0);
    }
    // -0 on the dominant axis is no negative direction; the zero vector
    // has none at all and goes to +X, (0, 0).
    const DirectionCoordinates zero = direction_coordinates({nz, nz, nz});
    EXPECT_EQ(zero.face.face, 0);
    EXPECT_EQ(zero.u, 0.0);
    EXPECT_EQ(zero.v, 0.0);
    // A -0 coordinate is in a cell that starts at 0 (closed lower bound).
    Cell5D cell = Cell5D::root(DirectionFace{4}, glm::dvec3(-1), glm::dvec3(1));
    const auto halves = cell.split(Dim::kU);
    EXPECT_TRUE(halves[1].contains(Ray{{0, 0, 0}, {nz, 0.5f, 1}, 0, kInf}));
    EXPECT_FALSE(halves[0].contains(Ray{{0, 0, 0}, {nz, 0.5f, 1}, 0, kInf}));
}

TEST(DirectionCoordinates, NeverLeaveTheUnitSquare) {
    TestRng rng(2);
    for (int n = 0; n < 100000; ++n) {
        const glm::vec3 d(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)),
                          float(rng.uniform(-1, 1)));
        const DirectionCoordinates c = direction_coordinates(d);
        ASSERT_LE(std::abs(c.u), 1.0);
        ASSERT_LE(std::abs(c.v), 1.0);
        // The face's axis really is dominant.
        const int a = c.face.axis();
        for (int k = 0; k < 3; ++k) ASSERT_GE(std::abs(d[a]), std::abs(d[k]));
        ASSERT_EQ(c.face.negative(), d[a] < 0.0f);
    }
}

// Exit sides ---------------------------------------------------------------------------

TEST(Cell5D, ExitSidesAreWhereRandomRaysLeaveTheBox) {
    TestRng rng(3);
    for (int n = 0; n < 300; ++n) {
        const Cell5D cell = random_cell(rng);
        const auto listed = as_set(cell.exit_sides());
        for (int r = 0; r < 2000; ++r) {
            glm::dvec3 org, dir;
            random_ray_of(cell, rng, org, dir);
            const BoxSide s = exit_side_by_slabs(cell, org, dir);
            ASSERT_TRUE(listed.count({s.axis, s.high}))
                << "cell " << n << ": a ray leaves through axis " << s.axis << " high " << s.high;
        }
        // And each listed side is needed: a ray of the cell starting a hair
        // from that side, as steep towards it as the cell allows, leaves there.
        for (const BoxSide& side : cell.exit_sides()) {
            glm::dvec3 org = 0.5 * (cell.lo + cell.hi);
            const double hair = 1e-6 * (cell.hi[side.axis] - cell.lo[side.axis]);
            org[side.axis] = side.high ? cell.hi[side.axis] - hair : cell.lo[side.axis] + hair;
            double u = 0.5 * (cell.u0 + cell.u1), v = 0.5 * (cell.v0 + cell.v1);
            if (side.axis == cell.face.u_axis()) u = side.high ? cell.u1 : cell.u0;
            if (side.axis == cell.face.v_axis()) v = side.high ? cell.v1 : cell.v0;
            EXPECT_EQ(exit_side_by_slabs(cell, org, cell.face.direction(u, v)), side)
                << "cell " << n << ": axis " << side.axis << " high " << side.high;
        }
    }
}

TEST(Cell5D, ExitSidesOfTheWholeRectangleAreFiveAndNeverTheBackSide) {
    for (int f = 0; f < 6; ++f) {
        const Cell5D cell = Cell5D::root(DirectionFace{f}, glm::dvec3(0), glm::dvec3(1));
        const Cell5D::ExitSides sides = cell.exit_sides();
        ASSERT_EQ(sides.count, 5);
        EXPECT_EQ(sides.sides[0], (BoxSide{f / 2, f % 2 == 0}));
        for (const BoxSide& s : sides) EXPECT_FALSE(s.axis == f / 2 && s.high == (f % 2 != 0));
    }
    // A rectangle on one side of u = 0 and v = 0: its face's side and two more.
    Cell5D cell = Cell5D::root(DirectionFace{3}, glm::dvec3(0), glm::dvec3(1));
    cell.u0 = 0.0;
    cell.v1 = 0.0;
    // -Y: u along z (positive), v along x (negative).
    EXPECT_EQ(as_set(cell.exit_sides()),
              (std::set<std::pair<int, bool>>{{1, false}, {2, true}, {0, false}}));
}

// Splits ---------------------------------------------------------------------------

TEST(Cell5D, EveryRayOfTheParentIsInExactlyOneChild) {
    TestRng rng(4);
    for (int n = 0; n < 200; ++n) {
        Cell5D cell = Cell5D::root(DirectionFace{int(rng.below(6))}, glm::dvec3(-1, -2, -3),
                                   glm::dvec3(3, 2, 1));
        // A few random splits down, then test each dimension's split.
        for (int depth = int(rng.below(6)); depth > 0; --depth) {
            cell = cell.split(Dim(rng.below(5)))[rng.below(2)];
        }
        for (int dim = 0; dim < kDims; ++dim) {
            const auto halves = cell.split(Dim(dim));
            EXPECT_EQ(halves[0].upper(Dim(dim)), halves[1].lower(Dim(dim)));
            EXPECT_EQ(halves[0].lower(Dim(dim)), cell.lower(Dim(dim)));
            EXPECT_EQ(halves[1].upper(Dim(dim)), cell.upper(Dim(dim)));
            for (int r = 0; r < 200; ++r) {
                glm::dvec3 org, dir;
                random_ray_of(cell, rng, org, dir);
                // Rays exactly on the split plane and on the cell's bounds too.
                if (r % 4 == 1) {
                    const double m = halves[0].upper(Dim(dim));
                    if (dim < 3) {
                        org[dim] = m;
                    } else {
                        const int axis = dim == 3 ? cell.face.u_axis() : cell.face.v_axis();
                        dir[axis] = m;  // |dir[face axis]| = 1
                    }
                }
                if (r % 4 == 2 && dim < 3) org[dim] = cell.lo[dim];
                const Ray ray{glm::vec3(org), glm::vec3(dir), 0.0f, kInf};
                if (!cell.contains(ray)) continue;  // rounded to float beyond a bound
                const int in0 = halves[0].contains(ray), in1 = halves[1].contains(ray);
                ASSERT_EQ(in0 + in1, 1) << "cell " << n << " dim " << dim;
            }
        }
    }
}

TEST(Cell5D, TheRootsUpperBoundsAreClosedAndOthersHalfOpen) {
    const Cell5D root = Cell5D::root(DirectionFace{0}, glm::dvec3(0), glm::dvec3(1));
    const Ray corner{{1, 1, 1}, {1, 1, 1}, 0, kInf};  // u = v = 1, on every upper bound
    EXPECT_TRUE(root.contains(corner));
    const auto x = root.split(Dim::kX);
    EXPECT_FALSE(x[0].contains(Ray{{0.5f, 0.2f, 0.2f}, {1, 0, 0}, 0, kInf}));
    EXPECT_TRUE(x[1].contains(Ray{{0.5f, 0.2f, 0.2f}, {1, 0, 0}, 0, kInf}));
    EXPECT_TRUE(x[1].contains(corner));
    const auto u = root.split(Dim::kU);
    EXPECT_TRUE(u[1].contains(corner));
    EXPECT_FALSE(u[0].contains(corner));
    // The wrong face is never contained.
    EXPECT_FALSE(root.contains(Ray{{0.5f, 0.5f, 0.5f}, {-1, 0, 0}, 0, kInf}));
    // Outside the box.
    EXPECT_FALSE(root.contains(Ray{{1.5f, 0.5f, 0.5f}, {1, 0, 0}, 0, kInf}));
}

TEST(Cell5D, DyadicAddressGivesTheBounds) {
    TestRng rng(5);
    const glm::dvec3 lo(-1.5, 0.25, -8), hi(2.5, 1.25, 8);
    for (int n = 0; n < 500; ++n) {
        Cell5D cell = Cell5D::root(DirectionFace{int(rng.below(6))}, lo, hi);
        for (int depth = int(rng.below(40)); depth > 0; --depth) {
            cell = cell.split(Dim(rng.below(5)))[rng.below(2)];
        }
        for (int dim = 0; dim < kDims; ++dim) {
            const DyadicInterval a = cell.address[std::size_t(dim)];
            const double root_lo = dim < 3 ? lo[dim] : -1.0, root_hi = dim < 3 ? hi[dim] : 1.0;
            const double w = (root_hi - root_lo) / std::ldexp(1.0, int(a.level));
            ASSERT_LT(a.index, std::uint64_t{1} << a.level);
            EXPECT_EQ(cell.lower(Dim(dim)), root_lo + double(a.index) * w);
            EXPECT_EQ(cell.upper(Dim(dim)), root_lo + double(a.index + 1) * w);
        }
    }
}

TEST(Cell5D, RandomRaysOfATreeFallInExactlyOneLeaf) {
    // A random tree of cells over one root: every ray in exactly one leaf.
    TestRng rng(6);
    const Cell5D root = Cell5D::root(DirectionFace{2}, glm::dvec3(-1), glm::dvec3(1));
    std::vector<Cell5D> leaves{root};
    for (int n = 0; n < 60; ++n) {
        const std::size_t k = rng.below(std::uint32_t(leaves.size()));
        const auto halves = leaves[k].split(Dim(rng.below(5)));
        leaves[k] = halves[0];
        leaves.push_back(halves[1]);
    }
    for (int r = 0; r < 20000; ++r) {
        glm::dvec3 org, dir;
        random_ray_of(root, rng, org, dir);
        // Some on the leaves' shared bounds.
        if (r % 3 == 0) org = glm::dvec3(leaves[rng.below(std::uint32_t(leaves.size()))].lo);
        const Ray ray{glm::vec3(org), glm::vec3(dir), 0.0f, kInf};
        if (!root.contains(ray)) continue;
        int count = 0;
        for (const Cell5D& leaf : leaves) count += leaf.contains(ray);
        ASSERT_EQ(count, 1);
    }
}

// Box entry ---------------------------------------------------------------------------

TEST(EnterBox, InsideIsUnchangedAndMissesAreNothing) {
    const Aabb box{{0, 0, 0}, {1, 1, 1}};
    const Ray inside{{0.5f, 0.5f, 0.5f}, {1, 2, 3}, 0.25f, 7.0f};
    const auto e = enter_box(inside, box);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->t_offset, 0.0f);
    EXPECT_EQ(e->ray.org, inside.org);
    EXPECT_EQ(e->ray.tmin, inside.tmin);
    EXPECT_EQ(e->ray.tmax, inside.tmax);
    EXPECT_FALSE(enter_box(Ray{{2, 0.5f, 0.5f}, {1, 0, 0}, 0, kInf}, box));      // away
    EXPECT_FALSE(enter_box(Ray{{2, 2, 0.5f}, {-1, 0, 0}, 0, kInf}, box));        // beside
    EXPECT_FALSE(enter_box(Ray{{2, 0.5f, 0.5f}, {-1, 0, 0}, 0, 0.5f}, box));     // too short
    EXPECT_FALSE(enter_box(Ray{{2, 0.5f, 0.5f}, {-1, 0, 0}, 2.5f, kInf}, box));  // starts beyond
    // Parallel to a slab, outside it.
    EXPECT_FALSE(enter_box(Ray{{-1, 2, 0.5f}, {1, 0, 0}, 0, kInf}, box));
    // Grazing a side (closed box).
    EXPECT_TRUE(enter_box(Ray{{-1, 1, 0.5f}, {1, 0, 0}, 0, kInf}, box));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(enter_box(Ray{{nan, 2, 0.5f}, {1, 0, 0}, 0, kInf}, box));
}

TEST(EnterBox, EntryIsInTheBoxOnTheRayAndCoversTheSamePoints) {
    TestRng rng(7);
    const Aabb box{{-1, -2, -3}, {1, 2, 3}};
    int entered = 0;
    for (int n = 0; n < 20000; ++n) {
        Ray ray;
        for (int k = 0; k < 3; ++k) {
            ray.org[k] = float(rng.uniform(-6, 6));
            ray.dir[k] = float(rng.uniform(-1, 1));
        }
        ray.tmin = float(rng.uniform(0, 5));
        ray.tmax = n % 2 ? kInf : ray.tmin + float(rng.uniform(0, 60));
        const auto e = enter_box(ray, box);
        // Brute force: does any of many points of [tmin, tmax] lie in the box?
        bool any = false;
        const double t_end = std::min(double(ray.tmax), 200.0);
        for (int s = 0; s <= 4000 && !any; ++s) {
            const double t = ray.tmin + (t_end - ray.tmin) * s / 4000.0;
            any = box.contains(glm::vec3(glm::dvec3(ray.org) + t * glm::dvec3(ray.dir)));
        }
        if (any) {
            ASSERT_TRUE(e) << n;
        }
        if (!e) continue;
        ++entered;
        ASSERT_TRUE(box.contains(e->ray.org)) << n;
        if (box.contains(ray.org)) continue;
        // The new origin is the original ray's point at t_offset.
        const glm::dvec3 p = glm::dvec3(ray.org) + double(e->t_offset) * glm::dvec3(ray.dir);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(e->ray.org[k], p[k], 1e-4) << n;
        EXPECT_GE(e->t_offset, ray.tmin);
        EXPECT_EQ(e->ray.tmin, 0.0f);
        if (ray.tmax != kInf) {
            EXPECT_NEAR(e->ray.tmax + e->t_offset, ray.tmax, 1e-4);
        }
        EXPECT_EQ(e->ray.dir, ray.dir);
    }
    EXPECT_GT(entered, 1000);
}

}  // namespace
}  // namespace rc5d
