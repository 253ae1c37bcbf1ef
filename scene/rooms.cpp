#include "scene/rooms.h"

#include <algorithm>
#include <cmath>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <iterator>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/check.h"
#include "common/error.h"
#include "common/random.h"

namespace rc5d::scene {

namespace {

// Random draws ----------------------------------------------------------------

// On the shared splitmix64 (scene/random.h), from 24-bit uniforms: exact in
// float as well as double.
double range(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform24(); }
bool chance(Rng& rng, double p) { return rng.uniform24() < p; }
int pick(Rng& rng, int n) { return static_cast<int>(rng.below(static_cast<std::uint32_t>(n))); }

// Dimensions -----------------------------------------------------------------

// Wall, slab and doorway coordinates are multiples of 1/16 m, exact in float,
// so that faces meant to meet meet exactly.
constexpr double kHalfWall = 0.125;  // walls are 0.25 m thick
// A wall runs this far past the centre line of a wall it meets: its end lies
// inside the other wall, never in the plane of one of its faces.
constexpr double kReach = 0.0625;
constexpr double kSlab = 0.25;    // floor and ceiling slab thickness
constexpr double kCeiling = 3.0;  // floor top at z = 0, ceiling underside here
constexpr double kDoorWidth = 1.0;
constexpr double kDoorHeight = 2.125;
constexpr double kDoorMargin = 0.5;  // solid wall at least this wide beside a doorway
// The sill covers the seam of the two floor slabs under a doorway; narrower
// than the wall so that none of its faces shares a plane with a wall face.
constexpr double kSillHalfWidth = 0.09375;
constexpr double kSillHeight = 0.015625;
constexpr double kExtraDoorChance = 0.35;  // for room pairs the spanning tree left closed

constexpr double kEyeHeight = 1.6;
constexpr double kEyeWallGap = 0.8;  // eyes this far from the walls at least
constexpr double kEyeClear = 0.55;   // and this far from any object footprint
constexpr double kEyeSpacing = 1.6;
constexpr double kDoorViewDistance = 2.5;  // eyes look only through doorways this far away

// Parts that stand on, or lean against, another reach into it by these
// amounts: touching faces would be coplanar, and a ray could slip through
// the seam or a rasteriser fight over which face is in front.
constexpr double kSink = 0.01;   // into the floor, a wall or the ceiling
constexpr double kRest = 0.005;  // into the piece of furniture below

constexpr double kGap = 0.05;         // between footprints of furniture
constexpr double kWalkwayHalf = 0.5;  // walkways from each doorway to the room's hub
constexpr int kPlacementTries = 24;

// No part's outer ring has chords shorter than this (its inner rings, a vase's
// neck or a sphere's poles, scale down with it): far from the origin the
// float corners of thinner triangles could round onto one line.
constexpr double kMinChord = 0.01;

// Mesh building --------------------------------------------------------------

// Every part is a closed mesh with its own shared vertices, wound
// counter-clockwise seen from outside, so every edge of the scene is used
// exactly twice, once in each direction.
class MeshBuilder {
public:
    explicit MeshBuilder(int detail) : detail_(detail), slices_(6 + 6 * detail) {}

    [[nodiscard]] int detail() const { return detail_; }

    // Segments around an axis for a ring of this radius.
    [[nodiscard]] int slices(double radius) const {
        const int by_chord = static_cast<int>(2.0 * std::numbers::pi * radius / kMinChord);
        return std::clamp(by_chord, 6, slices_);
    }

    void box(const glm::dvec3& lo, const glm::dvec3& hi) {
        RC5D_CHECK(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z);
        const std::uint32_t v = vertex(lo);
        vertex({hi.x, lo.y, lo.z});
        vertex({hi.x, hi.y, lo.z});
        vertex({lo.x, hi.y, lo.z});
        vertex({lo.x, lo.y, hi.z});
        vertex({hi.x, lo.y, hi.z});
        vertex(hi);
        vertex({lo.x, hi.y, hi.z});
        static constexpr std::uint32_t kFaces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},
                                                        {0, 1, 5}, {0, 5, 4}, {2, 3, 7}, {2, 7, 6},
                                                        {3, 0, 4}, {3, 4, 7}, {1, 2, 6}, {1, 6, 5}};
        for (const auto& f : kFaces) triangles_.push_back({v + f[0], v + f[1], v + f[2]});
    }

    // A surface of revolution about the vertical axis through `base`. The
    // profile is (radius, height) from the bottom pole to the top pole, both
    // on the axis (radius 0), with every point between off the axis.
    void revolution(const glm::dvec3& base, std::span<const glm::dvec2> profile, int slices) {
        RC5D_CHECK_GE(profile.size(), std::size_t{3});
        RC5D_CHECK(profile.front().x == 0.0 && profile.back().x == 0.0);
        const auto n = static_cast<std::uint32_t>(slices);
        const std::vector<glm::dvec2> ring = unit_circle(slices);
        const std::uint32_t bottom = vertex(base + glm::dvec3(0.0, 0.0, profile.front().y));
        const std::uint32_t first_ring = bottom + 1;
        for (std::size_t k = 1; k + 1 < profile.size(); ++k) {
            RC5D_CHECK_GT(profile[k].x, 0.0);
            for (const glm::dvec2& c : ring) {
                vertex(base + glm::dvec3(profile[k].x * c.x, profile[k].x * c.y, profile[k].y));
            }
        }
        const std::uint32_t top = vertex(base + glm::dvec3(0.0, 0.0, profile.back().y));
        const auto rings = static_cast<std::uint32_t>(profile.size() - 2);
        auto at = [&](std::uint32_t r, std::uint32_t s) { return first_ring + r * n + s % n; };
        for (std::uint32_t s = 0; s < n; ++s) {
            triangles_.push_back({bottom, at(0, s + 1), at(0, s)});
            for (std::uint32_t r = 0; r + 1 < rings; ++r) {
                triangles_.push_back({at(r, s), at(r, s + 1), at(r + 1, s + 1)});
                triangles_.push_back({at(r, s), at(r + 1, s + 1), at(r + 1, s)});
            }
            triangles_.push_back({top, at(rings - 1, s), at(rings - 1, s + 1)});
        }
    }

    void cylinder(const glm::dvec3& base, double radius, double height) {
        const glm::dvec2 profile[] = {{0.0, 0.0}, {radius, 0.0}, {radius, height}, {0.0, height}};
        revolution(base, profile, slices(radius));
    }

    void sphere(const glm::dvec3& centre, double radius) {
        const int slices_around = slices(radius);
        const int stacks = std::max(3, slices_around / 2);
        std::vector<glm::dvec2> profile;
        for (int k = 0; k <= stacks; ++k) {
            const double a = std::numbers::pi * k / stacks;
            profile.emplace_back(k == 0 || k == stacks ? 0.0 : radius * std::sin(a),
                                 -radius * std::cos(a));
        }
        revolution(centre, profile, slices_around);
    }

    // Lying flat, around the vertical axis through `centre`.
    void torus(const glm::dvec3& centre, double major, double minor) {
        const auto around = static_cast<std::uint32_t>(slices(major + minor));
        const auto tube =
            static_cast<std::uint32_t>(std::clamp(slices(minor), 6, static_cast<int>(around) / 2));
        const std::vector<glm::dvec2> ring = unit_circle(static_cast<int>(around));
        const std::vector<glm::dvec2> section = unit_circle(static_cast<int>(tube));
        const std::uint32_t first = next_vertex();
        for (const glm::dvec2& c : ring) {
            for (const glm::dvec2& t : section) {
                const double r = major + minor * t.x;
                vertex(centre + glm::dvec3(r * c.x, r * c.y, minor * t.y));
            }
        }
        auto at = [&](std::uint32_t i, std::uint32_t j) {
            return first + (i % around) * tube + j % tube;
        };
        for (std::uint32_t i = 0; i < around; ++i) {
            for (std::uint32_t j = 0; j < tube; ++j) {
                triangles_.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
                triangles_.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
            }
        }
    }

    [[nodiscard]] std::vector<glm::vec3> take_positions() { return std::move(positions_); }
    [[nodiscard]] std::vector<Triangle> take_triangles() { return std::move(triangles_); }

private:
    [[nodiscard]] std::uint32_t next_vertex() const {
        return static_cast<std::uint32_t>(positions_.size());
    }
    std::uint32_t vertex(const glm::dvec3& p) {
        RC5D_CHECK_LT(positions_.size(), std::size_t{kNoItem});
        positions_.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y),
                                static_cast<float>(p.z));
        return static_cast<std::uint32_t>(positions_.size() - 1);
    }
    static std::vector<glm::dvec2> unit_circle(int n) {
        std::vector<glm::dvec2> points;
        for (int s = 0; s < n; ++s) {
            const double a = 2.0 * std::numbers::pi * s / n;
            points.emplace_back(std::cos(a), std::sin(a));
        }
        return points;
    }

    int detail_;
    int slices_;
    std::vector<glm::vec3> positions_;
    std::vector<Triangle> triangles_;
};

// Floor plans ----------------------------------------------------------------

struct Rect {
    double x0, y0, x1, y1;

    [[nodiscard]] bool overlaps(const Rect& o) const {
        return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
    }
    [[nodiscard]] bool within(const Rect& o) const {
        return x0 >= o.x0 && x1 <= o.x1 && y0 >= o.y0 && y1 <= o.y1;
    }
    [[nodiscard]] Rect grown(double m) const { return {x0 - m, y0 - m, x1 + m, y1 + m}; }
    [[nodiscard]] glm::dvec2 centre() const { return {(x0 + x1) / 2, (y0 + y1) / 2}; }
};

Rect span_rect(const glm::dvec2& a, const glm::dvec2& b, double half) {
    return {std::min(a.x, b.x) - half, std::min(a.y, b.y) - half, std::max(a.x, b.x) + half,
            std::max(a.y, b.y) + half};
}

// Where a piece of furniture stands: local u runs across it, v from its back
// to its front, z up. Quarter turns only, so its boxes stay axis-aligned.
struct Frame {
    glm::dvec2 origin;
    glm::dvec2 forward;  // a unit axis vector

    [[nodiscard]] glm::dvec2 right() const { return {forward.y, -forward.x}; }
    [[nodiscard]] glm::dvec2 at(double u, double v) const {
        return origin + u * right() + v * forward;
    }
    [[nodiscard]] glm::dvec3 at(double u, double v, double z) const {
        const glm::dvec2 p = at(u, v);
        return {p.x, p.y, z};
    }
    [[nodiscard]] Rect rect(double u0, double u1, double v0, double v1) const {
        return span_rect(at(u0, v0), at(u1, v1), 0.0);
    }
};

void box(MeshBuilder& mesh, const Frame& f, double u0, double u1, double v0, double v1, double z0,
         double z1) {
    const Rect r = f.rect(u0, u1, v0, v1);
    mesh.box({r.x0, r.y0, z0}, {r.x1, r.y1, z1});
}

// A doorway in a wall, from `lo` to `lo + kDoorWidth` along the wall.
struct Doorway {
    bool open = false;
    double lo = 0.0;
};

// Rooms (i, j) span [xs[i], xs[i+1]] x [ys[j], ys[j+1]] between wall centre
// lines. The wall across X at xs[i] (0 < i < nx) between rooms (i-1, j) and
// (i, j) is across_x[j * (nx-1) + i-1]; the wall across Y at ys[j] between
// (i, j-1) and (i, j) is across_y[(j-1) * nx + i].
struct Layout {
    int nx = 0, ny = 0;
    std::vector<double> xs, ys;
    std::vector<Doorway> across_x, across_y;

    [[nodiscard]] const Doorway& door_x(int i, int j) const {
        return across_x[j * (nx - 1) + i - 1];
    }
    [[nodiscard]] const Doorway& door_y(int i, int j) const { return across_y[(j - 1) * nx + i]; }
};

std::vector<double> wall_lines(Rng& rng, int rooms) {
    std::vector<double> lines{0.0};
    for (int k = 0; k < rooms; ++k) {
        lines.push_back(lines.back() + std::round(range(rng, 6.0, 9.0) * 8.0) / 8.0);
    }
    return lines;
}

// A doorway at a random place, in 1/16 m steps, along a wall between the
// centre lines a and b.
Doorway random_doorway(Rng& rng, double a, double b) {
    const auto lo = static_cast<int>(std::ceil((a + kHalfWall + kDoorMargin) * 16.0));
    const auto hi = static_cast<int>(std::floor((b - kHalfWall - kDoorMargin - kDoorWidth) * 16.0));
    RC5D_CHECK_LE(lo, hi);
    return {true, (lo + pick(rng, hi - lo + 1)) / 16.0};
}

// Every room reachable: doorways along a random spanning tree of the grid
// (Kruskal over shuffled walls), then a few more so there are loops.
Layout plan_layout(const RoomsConfig& config, Rng& rng) {
    Layout layout;
    layout.nx = config.rooms_x;
    layout.ny = config.rooms_y;
    layout.xs = wall_lines(rng, layout.nx);
    layout.ys = wall_lines(rng, layout.ny);
    const int nx = layout.nx, ny = layout.ny;
    layout.across_x.resize((nx - 1) * ny);
    layout.across_y.resize(nx * (ny - 1));

    struct Wall {
        bool across_x;
        int i, j;
    };
    std::vector<Wall> walls;
    for (int j = 0; j < ny; ++j)
        for (int i = 1; i < nx; ++i) walls.push_back({true, i, j});
    for (int j = 1; j < ny; ++j)
        for (int i = 0; i < nx; ++i) walls.push_back({false, i, j});
    for (int k = static_cast<int>(walls.size()); k > 1; --k)
        std::swap(walls[k - 1], walls[pick(rng, k)]);

    std::vector<int> parent(nx * ny);
    for (int k = 0; k < nx * ny; ++k) parent[k] = k;
    auto find = [&](int a) {
        while (parent[a] != a) {
            int& p = parent[a];
            p = parent[p];
            a = p;
        }
        return a;
    };
    for (const Wall& w : walls) {
        const int a = find(w.j * nx + w.i);
        const int b = w.across_x ? find(w.j * nx + w.i - 1) : find((w.j - 1) * nx + w.i);
        const bool tree = a != b;
        if (tree) parent[a] = b;
        if (!tree && !chance(rng, kExtraDoorChance)) continue;
        if (w.across_x) {
            layout.across_x[w.j * (nx - 1) + w.i - 1] =
                random_doorway(rng, layout.ys[w.j], layout.ys[w.j + 1]);
        } else {
            layout.across_y[(w.j - 1) * nx + w.i] =
                random_doorway(rng, layout.xs[w.i], layout.xs[w.i + 1]);
        }
    }
    return layout;
}

// The building shell ---------------------------------------------------------

// A wall at `at` across one axis, running from `from` to `to` along the
// other, floor slab to ceiling slab. Outer walls have no doorway; the solid
// overlap of every wall with the slabs and with the walls it meets keeps the
// shell closed against float rounding at the seams.
void add_wall(MeshBuilder& mesh, bool across_x, double at, double from, double to,
              const Doorway& door) {
    auto piece = [&](double a0, double a1, double half, double z0, double z1) {
        if (across_x) {
            mesh.box({at - half, a0, z0}, {at + half, a1, z1});
        } else {
            mesh.box({a0, at - half, z0}, {a1, at + half, z1});
        }
    };
    const double bottom = -kHalfWall, top = kCeiling + kHalfWall;
    if (!door.open) {
        piece(from, to, kHalfWall, bottom, top);
        return;
    }
    const double d0 = door.lo, d1 = door.lo + kDoorWidth;
    piece(from, d0, kHalfWall, bottom, top);
    piece(d1, to, kHalfWall, bottom, top);
    piece(d0, d1, kHalfWall, kDoorHeight, top);  // lintel
    piece(d0 - kReach, d1 + kReach, kSillHalfWidth, bottom, kSillHeight);
}

void add_shell(MeshBuilder& mesh, const Layout& layout) {
    const auto& xs = layout.xs;
    const auto& ys = layout.ys;
    const int nx = layout.nx, ny = layout.ny;
    // One slab per room, not one for the building, so no triangle spans the
    // whole scene; the seams lie under walls and sills.
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            mesh.box({xs[i], ys[j], -kSlab}, {xs[i + 1], ys[j + 1], 0.0});
            mesh.box({xs[i], ys[j], kCeiling}, {xs[i + 1], ys[j + 1], kCeiling + kSlab});
        }
    }
    const Doorway solid;
    add_wall(mesh, true, xs[0], ys[0] - kHalfWall, ys[ny] + kHalfWall, solid);
    add_wall(mesh, true, xs[nx], ys[0] - kHalfWall, ys[ny] + kHalfWall, solid);
    add_wall(mesh, false, ys[0], xs[0], xs[nx], solid);
    add_wall(mesh, false, ys[ny], xs[0], xs[nx], solid);
    for (int j = 0; j < ny; ++j) {
        for (int i = 1; i < nx; ++i) {
            add_wall(mesh, true, xs[i], ys[j] - kReach, ys[j + 1] + kReach, layout.door_x(i, j));
        }
    }
    for (int j = 1; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            add_wall(mesh, false, ys[j], xs[i] - kReach, xs[i + 1] + kReach, layout.door_y(i, j));
        }
    }
}

// Curved objects ---------------------------------------------------------------

// Outer radius of a vase at height fraction t, as a fraction of its widest:
// foot, belly, neck, lip, joined by cosine easing.
double vase_radius(double t) {
    static constexpr double kT[] = {0.0, 0.35, 0.8, 1.0};
    static constexpr double kR[] = {0.55, 1.0, 0.42, 0.6};
    std::size_t k = 0;
    while (k + 2 < std::size(kT) && t > kT[k + 1]) ++k;
    const double s = (t - kT[k]) / (kT[k + 1] - kT[k]);
    return kR[k] + (kR[k + 1] - kR[k]) * (1.0 - std::cos(std::numbers::pi * s)) / 2.0;
}

// Hollow: the profile climbs the outside, crosses the lip and goes down the
// inside at the same heights, an exact wall thickness in, to an inner floor.
void add_vase(MeshBuilder& mesh, const glm::dvec3& base, double height, double radius) {
    const int steps = 2 + 2 * mesh.detail();
    const int floor_step = std::max(1, steps / 6);
    const double wall = 0.08 * radius;
    std::vector<glm::dvec2> profile{{0.0, 0.0}};
    for (int k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) / steps;
        profile.emplace_back(radius * vase_radius(t), t * height);
    }
    for (int k = steps; k >= floor_step; --k) {
        const double t = static_cast<double>(k) / steps;
        profile.emplace_back(radius * vase_radius(t) - wall, t * height);
    }
    profile.emplace_back(0.0, static_cast<double>(floor_step) / steps * height);
    mesh.revolution(base, profile, mesh.slices(radius));
}

void add_column(MeshBuilder& mesh, Rng& rng, const glm::dvec2& at) {
    const double shaft = range(rng, 0.17, 0.22);
    const double plinth = shaft + 0.09;
    const double foot = 0.15, head = kCeiling - 0.15;
    mesh.box({at.x - plinth, at.y - plinth, -kSink}, {at.x + plinth, at.y + plinth, foot});
    mesh.box({at.x - plinth, at.y - plinth, head},
             {at.x + plinth, at.y + plinth, kCeiling + kSink});

    const int arc = 2 + mesh.detail();
    const int shaft_steps = 2 + 2 * mesh.detail();
    const double z0 = foot - kRest, z1 = head + kRest;
    const double torus = 0.06;  // the rounded moulding at the foot
    const double shaft_top = z1 - 0.16;
    std::vector<glm::dvec2> profile{{0.0, z0}};
    for (int k = 0; k <= arc; ++k) {
        const double a = std::numbers::pi * (static_cast<double>(k) / arc - 0.5);
        profile.emplace_back(shaft + torus * std::cos(a), z0 + torus + torus * std::sin(a));
    }
    // Entasis: the shaft narrows a little towards the top.
    const double shaft_bottom = z0 + 2 * torus;
    for (int k = 1; k <= shaft_steps; ++k) {
        const double t = static_cast<double>(k) / shaft_steps;
        profile.emplace_back(shaft * (1.0 - 0.12 * t * t),
                             shaft_bottom + t * (shaft_top - shaft_bottom));
    }
    // Capital: a quarter-round flare out to the abacus.
    const double neck = shaft * 0.88;
    for (int k = 1; k <= arc; ++k) {
        const double a = 0.5 * std::numbers::pi * k / arc;
        profile.emplace_back(neck + 0.09 * (1.0 - std::cos(a)), shaft_top + 0.16 * std::sin(a));
    }
    profile.emplace_back(0.0, z1);
    mesh.revolution({at.x, at.y, 0.0}, profile, mesh.slices(plinth));
}

void add_floor_lamp(MeshBuilder& mesh, const glm::dvec2& at) {
    mesh.cylinder({at.x, at.y, -kSink}, 0.16, 0.03 + kSink);
    mesh.cylinder({at.x, at.y, 0.03 - kRest}, 0.016, 1.4);
    const glm::dvec2 shade[] = {{0.0, 0.0}, {0.22, 0.0}, {0.13, 0.25}, {0.0, 0.25}};
    mesh.revolution({at.x, at.y, 1.33}, shade, mesh.slices(0.22));
}

void add_hanging_lamp(MeshBuilder& mesh, const glm::dvec2& at, double radius) {
    const double centre = kCeiling - 0.5 - radius;
    mesh.sphere({at.x, at.y, centre}, radius);
    mesh.cylinder({at.x, at.y, centre + radius - 0.02}, 0.016,
                  kCeiling + kSink - (centre + radius - 0.02));
}

void add_sculpture(MeshBuilder& mesh, Rng& rng, const Frame& f) {
    const double top = range(rng, 0.85, 1.1);
    box(mesh, f, -0.22, 0.22, -0.22, 0.22, -kSink, top);
    const glm::dvec2 c = f.origin;
    const double minor = 0.05;
    mesh.torus({c.x, c.y, top + minor - kRest}, 0.16, minor);
    mesh.sphere({c.x, c.y, top + 0.09}, 0.11);
}

// Furniture made of boxes ------------------------------------------------------

void add_chair(MeshBuilder& mesh, const Frame& f) {
    constexpr double kHalf = 0.21, kSeat = 0.43, kLeg = 0.04;
    box(mesh, f, -kHalf, kHalf, -kHalf, kHalf, kSeat, kSeat + 0.04);
    for (const double u : {-kHalf + 0.02, kHalf - 0.02 - kLeg}) {
        for (const double v : {-kHalf + 0.02, kHalf - 0.02 - kLeg}) {
            box(mesh, f, u, u + kLeg, v, v + kLeg, -kSink, kSeat + kRest);
        }
    }
    box(mesh, f, -kHalf + 0.01, kHalf - 0.01, -kHalf + 0.01, -kHalf + 0.04, kSeat + 0.04 - kRest,
        0.92);
}

// A rectangular table with chairs round it; returns its top, for a lamp.
Rect add_dining_table(MeshBuilder& mesh, Rng& rng, const Frame& f, double w, double d,
                      bool end_chairs) {
    constexpr double kTop = 0.76, kLeg = 0.05;
    box(mesh, f, -w / 2, w / 2, -d / 2, d / 2, kTop - 0.04, kTop);
    for (const double u : {-w / 2 + 0.04, w / 2 - 0.04 - kLeg}) {
        for (const double v : {-d / 2 + 0.04, d / 2 - 0.04 - kLeg}) {
            box(mesh, f, u, u + kLeg, v, v + kLeg, -kSink, kTop - 0.04 + kRest);
        }
    }
    const double chair_v = d / 2 + 0.11;
    std::vector<double> along{0.0};
    if (w >= 1.5) along = {-w / 4, w / 4};
    for (const double u : along) {
        add_chair(mesh, Frame{f.at(u, chair_v), -f.forward});
        add_chair(mesh, Frame{f.at(u, -chair_v), f.forward});
    }
    if (end_chairs) {
        add_chair(mesh, Frame{f.at(w / 2 + 0.11, 0.0), -f.right()});
        add_chair(mesh, Frame{f.at(-w / 2 - 0.11, 0.0), f.right()});
    }
    if (chance(rng, 0.5)) {
        const double h = range(rng, 0.2, 0.35);
        const double r = range(rng, 0.06, 0.1);
        // One draw per statement: the order in which a call's arguments are
        // evaluated is unspecified (GCC goes right to left, Clang left to
        // right), and the scene must not depend on the compiler. This is
        // the order GCC used, so its scenes stay as they were.
        const double sideways = range(rng, -0.1, 0.1);
        const double lengthwise = range(rng, -w / 2 + 0.15, w / 2 - 0.15);
        const glm::dvec2 p = f.at(lengthwise, sideways);
        add_vase(mesh, {p.x, p.y, kTop - kRest}, h, r);
    }
    return f.rect(-w / 2, w / 2, -d / 2, d / 2);
}

void add_round_table(MeshBuilder& mesh, Rng& rng, const glm::dvec2& at, double radius) {
    constexpr double kTop = 0.76;
    mesh.cylinder({at.x, at.y, kTop - 0.04}, radius, 0.04);
    const glm::dvec2 pedestal[] = {{0.0, -kSink}, {0.26, -kSink}, {0.26, 0.03},
                                   {0.07, 0.09},  {0.045, 0.2},   {0.045, 0.62},
                                   {0.14, 0.7},   {0.14, 0.725},  {0.0, 0.725}};
    mesh.revolution({at.x, at.y, 0.0}, pedestal, mesh.slices(0.26));
    if (chance(rng, 0.7)) {
        // (In GCC's order, as for add_dining_table's vase.)
        const double r = range(rng, 0.07, 0.11);
        const double h = range(rng, 0.2, 0.4);
        add_vase(mesh, {at.x, at.y, kTop - kRest}, h, r);
    }
}

// Shelves of books, with now and then a vase instead.
void add_bookcase(MeshBuilder& mesh, Rng& rng, const Frame& f, double w, double d, double h) {
    constexpr double kBoard = 0.02;
    const double inner = w / 2 - kBoard;
    box(mesh, f, -w / 2, -inner, -kSink, d, -kSink, h - 0.02);
    box(mesh, f, inner, w / 2, -kSink, d, -kSink, h - 0.02);
    box(mesh, f, -w / 2 - 0.01, w / 2 + 0.01, -kSink, d + 0.01, h - 0.025, h);
    box(mesh, f, -inner - kRest, inner + kRest, -kSink, 0.01, -kSink, h - 0.02);
    const int shelves = 3 + pick(rng, 3);
    const double plinth = 0.08, top = h - 0.025;
    const double pitch = (top - plinth) / (shelves + 1);
    box(mesh, f, -inner - kRest, inner + kRest, 0.005, d - 0.02, -kSink, plinth);
    for (int k = 0; k <= shelves; ++k) {
        const double board_top = k == 0 ? plinth : plinth + k * pitch + kBoard;
        if (k > 0) {
            box(mesh, f, -inner - kRest, inner + kRest, 0.005, d - 0.02, board_top - kBoard,
                board_top);
        }
        const double gap = plinth + (k + 1) * pitch - board_top;
        const double kind = rng.uniform24();
        if (kind < 0.4) {
            double u = -inner + 0.01;
            const double end = inner - 0.01 - range(rng, 0.2, 0.7) * (2 * inner);
            while (true) {
                const double thick = range(rng, 0.02, 0.055);
                if (u + thick > end) break;
                const double tall = gap * range(rng, 0.55, 0.85);
                const double deep = range(rng, 0.6, 0.9) * (d - 0.04);
                box(mesh, f, u, u + thick, 0.012, 0.012 + deep, board_top - kRest,
                    board_top + tall);
                u += thick + range(rng, 0.002, 0.012);
            }
        } else if (kind < 0.55) {
            const double r = std::min(0.08, (d - 0.04) / 2);
            const double height = std::min(gap - 0.04, range(rng, 0.18, 0.3));
            const glm::dvec2 p = f.at(range(rng, -inner + r + 0.02, inner - r - 0.02), d / 2);
            add_vase(mesh, {p.x, p.y, board_top - kRest}, height, r);
        }
    }
}

void add_cabinet(MeshBuilder& mesh, Rng& rng, const Frame& f, double w, double d, double h) {
    box(mesh, f, -w / 2, w / 2, -kSink, d, -kSink, h);
    box(mesh, f, -w / 2 - 0.015, w / 2 + 0.015, -kSink, d + 0.02, h - kRest, h + 0.03);
    for (const double side : {-1.0, 1.0}) {
        const double u0 = side < 0 ? -w / 2 + 0.02 : 0.004;
        const double u1 = side < 0 ? -0.004 : w / 2 - 0.02;
        box(mesh, f, u0, u1, d - kRest, d + 0.018, 0.06, h - 0.04);
        mesh.cylinder(f.at(side * 0.05, d + 0.024, h * 0.72 - 0.03), 0.012, 0.06);
    }
    if (h < 1.2 && chance(rng, 0.35)) {
        const double r = range(rng, 0.07, 0.12);
        const glm::dvec2 p = f.at(range(rng, -w / 2 + r + 0.03, w / 2 - r - 0.03), d / 2);
        add_vase(mesh, {p.x, p.y, h + 0.03 - kRest}, range(rng, 0.25, 0.45), r);
    }
}

// Against the wall, with a chair pulled up and a lamp.
void add_desk(MeshBuilder& mesh, Rng& rng, const Frame& f, double w, double d) {
    constexpr double kTop = 0.75, kLeg = 0.05;
    box(mesh, f, -w / 2, w / 2, 0.02, d, kTop - 0.035, kTop);
    for (const double u : {-w / 2 + 0.03, w / 2 - 0.03 - kLeg}) {
        for (const double v : {0.05, d - 0.03 - kLeg}) {
            box(mesh, f, u, u + kLeg, v, v + kLeg, -kSink, kTop - 0.035 + kRest);
        }
    }
    box(mesh, f, w / 2 - 0.5, w / 2 - 0.1, 0.1, d - 0.04, 0.56, kTop - 0.035 + kRest);
    add_chair(mesh, Frame{f.at(range(rng, -0.15, 0.0) * w, d + 0.11), -f.forward});
    const glm::dvec3 lamp = f.at(-w / 2 + 0.15, 0.2, kTop - kRest);
    mesh.cylinder(lamp, 0.07, 0.025 + kRest);
    mesh.cylinder(lamp + glm::dvec3(0.0, 0.0, 0.02), 0.012, 0.33);
    const glm::dvec2 shade[] = {{0.0, 0.0}, {0.1, 0.0}, {0.05, 0.12}, {0.0, 0.12}};
    mesh.revolution(lamp + glm::dvec3(0.0, 0.0, 0.28), shade, mesh.slices(0.1));
}

// Head against the wall.
void add_bed(MeshBuilder& mesh, Rng& rng, const Frame& f, double w, double length) {
    box(mesh, f, -w / 2, w / 2, -kSink, 0.06, -kSink, range(rng, 0.9, 1.1));
    box(mesh, f, -w / 2 + 0.02, w / 2 - 0.02, 0.05, length, -kSink, 0.3);
    const double mw = w / 2 - 0.05;
    box(mesh, f, -mw, mw, 0.07, length - 0.05, 0.3 - kRest, 0.5);
    box(mesh, f, -mw - 0.01, mw + 0.01, 0.75, length - 0.04, 0.45, 0.53);
    const int pillows = w > 1.3 ? 2 : 1;
    const double pw = (2 * mw - 0.1) / pillows;
    for (int k = 0; k < pillows; ++k) {
        const double u0 = -mw + 0.05 + k * pw + 0.02;
        box(mesh, f, u0, u0 + pw - 0.04, 0.12, 0.5, 0.5 - kRest, 0.62);
    }
}

// Back against the wall.
void add_sofa(MeshBuilder& mesh, const Frame& f, double w, double depth) {
    constexpr double kArm = 0.16;
    box(mesh, f, -w / 2, w / 2, -kSink, 0.22, -kSink, 0.85);
    box(mesh, f, -w / 2 + kRest, -w / 2 + kArm, 0.2, depth, -kSink, 0.62);
    box(mesh, f, w / 2 - kArm, w / 2 - kRest, 0.2, depth, -kSink, 0.62);
    const double seat = w / 2 - kArm + 0.01;
    box(mesh, f, -seat, seat, 0.2, depth - 0.03, -kSink, 0.45);
}

// Up to three crates, each smaller than and resting on the one below.
void add_crates(MeshBuilder& mesh, Rng& rng, const Frame& f, double size) {
    double half_u = size / 2, half_v = size / 2, u = 0.0, v = 0.0, z = -kSink;
    const int count = 1 + pick(rng, 3);
    for (int k = 0; k < count; ++k) {
        const double height = range(rng, 0.3, 0.6);
        box(mesh, f, u - half_u, u + half_u, v - half_v, v + half_v, z, z + height);
        z += height - kRest;
        const double next_u = half_u * range(rng, 0.6, 0.85);
        const double next_v = half_v * range(rng, 0.6, 0.85);
        u += range(rng, -0.8, 0.8) * (half_u - next_u);
        v += range(rng, -0.8, 0.8) * (half_v - next_v);
        half_u = next_u;
        half_v = next_v;
    }
}

// Rooms ----------------------------------------------------------------------

struct RoomPlan {
    Rect inner;  // inside the wall faces
    struct Door {
        glm::dvec2 centre;  // on the room's face of the wall
        glm::dvec2 inward;
    };
    std::vector<Door> doors;
    std::vector<glm::dvec2> eyes;
    std::vector<Rect> eye_zones;  // nothing at all may stand here
    std::vector<Rect> blocked;    // furniture footprints, walkways and eye zones

    // Takes the footprint when it is inside the room and clear of the rest.
    bool claim(const Rect& footprint) {
        if (!footprint.within(inner)) return false;
        const Rect grown = footprint.grown(kGap);
        for (const Rect& b : blocked) {
            if (grown.overlaps(b)) return false;
        }
        blocked.push_back(footprint);
        return true;
    }
};

RoomPlan plan_room(const Layout& layout, int i, int j) {
    RoomPlan room;
    room.inner = {layout.xs[i] + kHalfWall, layout.ys[j] + kHalfWall, layout.xs[i + 1] - kHalfWall,
                  layout.ys[j + 1] - kHalfWall};
    const Rect& r = room.inner;
    auto along_y = [&](const Doorway& d, double x, double inward) {
        if (d.open) room.doors.push_back({{x, d.lo + kDoorWidth / 2}, {inward, 0.0}});
    };
    auto along_x = [&](const Doorway& d, double y, double inward) {
        if (d.open) room.doors.push_back({{d.lo + kDoorWidth / 2, y}, {0.0, inward}});
    };
    if (i > 0) along_y(layout.door_x(i, j), r.x0, 1.0);
    if (i + 1 < layout.nx) along_y(layout.door_x(i + 1, j), r.x1, -1.0);
    if (j > 0) along_x(layout.door_y(i, j), r.y0, 1.0);
    if (j + 1 < layout.ny) along_x(layout.door_y(i, j + 1), r.y1, -1.0);
    return room;
}

// Two to four eyes, spread out, each looking through a doorway or down the
// room; their zones are reserved before any furniture goes in.
void plan_views(RoomPlan& room, Rng& rng, std::vector<Viewpoint>& views) {
    const Rect area = room.inner.grown(-kEyeWallGap);
    const int wanted = 2 + pick(rng, 3);
    for (int attempt = 0; attempt < 64 && static_cast<int>(room.eyes.size()) < wanted; ++attempt) {
        const glm::dvec2 p{range(rng, area.x0, area.x1), range(rng, area.y0, area.y1)};
        const bool spaced = std::all_of(room.eyes.begin(), room.eyes.end(), [&](const auto& e) {
            const glm::dvec2 d = e - p;
            return d.x * d.x + d.y * d.y >= kEyeSpacing * kEyeSpacing;
        });
        if (!spaced) continue;
        room.eyes.push_back(p);
        room.eye_zones.push_back(span_rect(p, p, kEyeClear));
        room.blocked.push_back(room.eye_zones.back());
    }
    const Rect& r = room.inner;
    const glm::dvec2 middle = r.centre();
    for (std::size_t k = 0; k < room.eyes.size(); ++k) {
        const glm::dvec2 eye = room.eyes[k];
        // A doorway right in front of the eye would fill the picture.
        std::vector<glm::dvec2> far_doors;
        for (const RoomPlan::Door& door : room.doors) {
            const glm::dvec2 d = door.centre - eye;
            if (d.x * d.x + d.y * d.y >= kDoorViewDistance * kDoorViewDistance) {
                far_doors.push_back(door.centre);
            }
        }
        glm::dvec2 target;
        if (k % 2 == 0 && !far_doors.empty()) {
            target = far_doors[pick(rng, static_cast<int>(far_doors.size()))];
        } else if (r.x1 - r.x0 >= r.y1 - r.y0) {
            target = {eye.x < middle.x ? r.x1 : r.x0, range(rng, r.y0 + 1.0, r.y1 - 1.0)};
        } else {
            target = {range(rng, r.x0 + 1.0, r.x1 - 1.0), eye.y < middle.y ? r.y1 : r.y0};
        }
        const glm::dvec2 flat = target - eye;
        const double pitch = range(rng, -0.08, 0.05);
        Viewpoint view;
        view.position = {eye.x, eye.y, kEyeHeight};
        view.direction = {flat.x, flat.y, std::tan(pitch) * std::hypot(flat.x, flat.y)};
        view.up = {0.0, 0.0, 1.0};
        view.fovy_degrees = 60.0;
        views.push_back(view);
    }
}

// A clear zone inside each doorway, and an L-shaped walkway from it to a hub
// near the middle of the room, so furniture never cuts a room in two.
glm::dvec2 plan_walkways(RoomPlan& room, Rng& rng) {
    const Rect hub_area = room.inner.grown(-1.5);
    const glm::dvec2 hub{range(rng, hub_area.x0, hub_area.x1),
                         range(rng, hub_area.y0, hub_area.y1)};
    room.blocked.push_back(span_rect(hub, hub, kWalkwayHalf));
    for (const RoomPlan::Door& door : room.doors) {
        const Frame at_door{door.centre, door.inward};
        room.blocked.push_back(at_door.rect(-kDoorWidth / 2 - 0.4, kDoorWidth / 2 + 0.4, 0.0, 1.4));
        const glm::dvec2 turn = door.inward.x != 0.0 ? glm::dvec2(hub.x, door.centre.y)
                                                     : glm::dvec2(door.centre.x, hub.y);
        room.blocked.push_back(span_rect(door.centre, turn, kWalkwayHalf));
        room.blocked.push_back(span_rect(turn, hub, kWalkwayHalf));
    }
    return hub;
}

// Back against a random wall; the footprint starts at the wall's face.
std::optional<Frame> place_against_wall(RoomPlan& room, Rng& rng, double w, double depth) {
    const Rect& r = room.inner;
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
        const int side = pick(rng, 4);
        const bool along_y = side < 2;
        const double lo = along_y ? r.y0 : r.x0, hi = along_y ? r.y1 : r.x1;
        if (hi - lo < w) continue;
        const double t = range(rng, lo + w / 2, hi - w / 2);
        static constexpr glm::dvec2 kInward[] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        const glm::dvec2 origin = side == 0   ? glm::dvec2(r.x0, t)
                                  : side == 1 ? glm::dvec2(r.x1, t)
                                  : side == 2 ? glm::dvec2(t, r.y0)
                                              : glm::dvec2(t, r.y1);
        const Frame f{origin, kInward[side]};
        if (room.claim(f.rect(-w / 2, w / 2, 0.0, depth))) return f;
    }
    return std::nullopt;
}

// Anywhere at least `wall_gap` from the walls, turned a random quarter.
std::optional<Frame> place_free(RoomPlan& room, Rng& rng, double w, double d, double wall_gap) {
    static constexpr glm::dvec2 kFacing[] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
        const Frame f{{0.0, 0.0}, kFacing[pick(rng, 4)]};
        const Rect local = f.rect(-w / 2, w / 2, -d / 2, d / 2);
        const Rect area = room.inner.grown(-wall_gap);
        const double hx = (local.x1 - local.x0) / 2, hy = (local.y1 - local.y0) / 2;
        if (area.x1 - area.x0 < 2 * hx || area.y1 - area.y0 < 2 * hy) return std::nullopt;
        const Frame placed{
            {range(rng, area.x0 + hx, area.x1 - hx), range(rng, area.y0 + hy, area.y1 - hy)},
            f.forward};
        if (room.claim(placed.rect(-w / 2, w / 2, -d / 2, d / 2))) return placed;
    }
    return std::nullopt;
}

void furnish_room(MeshBuilder& mesh, Rng& rng, RoomPlan& room, const glm::dvec2& hub) {
    const Rect& r = room.inner;
    const double area = (r.x1 - r.x0) * (r.y1 - r.y0);

    // Against the walls: at most one bed or sofa, then cases and cabinets.
    if (chance(rng, 0.6)) {
        if (chance(rng, 0.5)) {
            const double w = range(rng, 1.0, 1.8), length = range(rng, 2.0, 2.15);
            if (auto f = place_against_wall(room, rng, w, length))
                add_bed(mesh, rng, *f, w, length);
        } else {
            const double w = range(rng, 1.6, 2.4), depth = range(rng, 0.85, 0.95);
            if (auto f = place_against_wall(room, rng, w, depth)) add_sofa(mesh, *f, w, depth);
        }
    }
    const int cases = 2 + pick(rng, 4);
    for (int k = 0; k < cases; ++k) {
        const double kind = rng.uniform24();
        if (kind < 0.4) {
            const double w = range(rng, 0.8, 1.6), d = range(rng, 0.3, 0.4);
            const double h = range(rng, 1.8, 2.2);
            // The footprint includes the top board's overhang.
            if (auto f = place_against_wall(room, rng, w + 0.02, d + 0.01)) {
                add_bookcase(mesh, rng, *f, w, d, h);
            }
        } else if (kind < 0.8) {
            const bool wardrobe = kind >= 0.65;
            const double w = range(rng, 0.8, 1.6), d = range(rng, 0.45, 0.6);
            const double h = wardrobe ? range(rng, 1.8, 2.1) : range(rng, 0.8, 1.0);
            // The footprint includes the top's overhang and the handles.
            if (auto f = place_against_wall(room, rng, w + 0.03, d + 0.05)) {
                add_cabinet(mesh, rng, *f, w, d, h);
            }
        } else {
            const double w = range(rng, 1.0, 1.6), d = range(rng, 0.6, 0.75);
            if (auto f = place_against_wall(room, rng, w, d + 0.32)) add_desk(mesh, rng, *f, w, d);
        }
    }

    // Standing free.
    std::optional<Rect> table_top;
    if (chance(rng, 0.65)) {
        const double w = range(rng, 1.2, 2.0), d = range(rng, 0.8, 1.0);
        const bool ends = chance(rng, 0.4);
        const double reach_u = w / 2 + (ends ? 0.32 : 0.0), reach_v = d / 2 + 0.32;
        if (auto f = place_free(room, rng, 2 * reach_u, 2 * reach_v, 0.3)) {
            table_top = add_dining_table(mesh, rng, *f, w, d, ends);
        }
    } else if (chance(rng, 0.7)) {
        const double radius = range(rng, 0.4, 0.55);
        if (auto f = place_free(room, rng, 2 * radius, 2 * radius, 0.3)) {
            add_round_table(mesh, rng, f->origin, radius);
            table_top = span_rect(f->origin, f->origin, radius);
        }
    }
    if (area > 55.0 && chance(rng, 0.6)) {
        const int columns = 1 + pick(rng, 2);
        for (int k = 0; k < columns; ++k) {
            if (auto f = place_free(room, rng, 0.62, 0.62, 1.0)) add_column(mesh, rng, f->origin);
        }
    }
    if (chance(rng, 0.6)) {
        if (auto f = place_free(room, rng, 0.44, 0.44, 0.2)) add_floor_lamp(mesh, f->origin);
    }
    const int vases = pick(rng, 2);
    for (int k = 0; k < vases; ++k) {
        const double radius = range(rng, 0.14, 0.24);
        if (auto f = place_free(room, rng, 2 * radius, 2 * radius, 0.1)) {
            add_vase(mesh, {f->origin.x, f->origin.y, -kSink}, range(rng, 0.45, 0.9), radius);
        }
    }
    const int crates = pick(rng, 3);
    for (int k = 0; k < crates; ++k) {
        const double size = range(rng, 0.45, 0.8);
        if (auto f = place_free(room, rng, size, size, 0.05)) add_crates(mesh, rng, *f, size);
    }
    if (chance(rng, 0.4)) {
        if (auto f = place_free(room, rng, 0.44, 0.44, 0.5)) add_sculpture(mesh, rng, *f);
    }

    // Overhead, over the table or the hub, where nothing tall stands; of the
    // rest only the eyes must keep clear of it, people walk under it.
    const double radius = range(rng, 0.16, 0.25);
    auto clear_of = [&](const glm::dvec2& p, const std::vector<Rect>& zones) {
        const Rect lamp = span_rect(p, p, radius + kGap);
        return lamp.within(room.inner) &&
               std::none_of(zones.begin(), zones.end(),
                            [&](const Rect& e) { return e.overlaps(lamp); });
    };
    std::optional<glm::dvec2> lamp;
    if (table_top && clear_of(table_top->centre(), room.eye_zones)) lamp = table_top->centre();
    if (!lamp && clear_of(hub, room.eye_zones)) lamp = hub;
    for (int attempt = 0; !lamp && attempt < kPlacementTries; ++attempt) {
        const glm::dvec2 p{range(rng, r.x0, r.x1), range(rng, r.y0, r.y1)};
        if (clear_of(p, room.blocked)) lamp = p;
    }
    if (lamp) add_hanging_lamp(mesh, *lamp, radius);
}

void check_config(const RoomsConfig& config) {
    auto check_rooms = [](int n, const char* axis) {
        if (n < 1 || n > kMaxRoomsPerSide) {
            throw_bad_input("--rooms",
                            std::string("rooms along ") + axis + " must be between 1 and " +
                                std::to_string(kMaxRoomsPerSide) + ", not " + std::to_string(n));
        }
    };
    check_rooms(config.rooms_x, "X");
    check_rooms(config.rooms_y, "Y");
    if (config.detail < kMinDetail || config.detail > kMaxDetail) {
        throw_bad_input("--detail", "must be between " + std::to_string(kMinDetail) + " and " +
                                        std::to_string(kMaxDetail) + ", not " +
                                        std::to_string(config.detail));
    }
}

}  // namespace

RoomsScene generate_rooms(const RoomsConfig& config) {
    check_config(config);
    Rng layout_rng = Rng::stream(config.seed, 0);
    const Layout layout = plan_layout(config, layout_rng);

    MeshBuilder mesh(config.detail);
    add_shell(mesh, layout);
    std::vector<Viewpoint> views;
    for (int j = 0; j < layout.ny; ++j) {
        for (int i = 0; i < layout.nx; ++i) {
            Rng rng = Rng::stream(config.seed, 1 + static_cast<std::uint64_t>(j * layout.nx + i));
            RoomPlan room = plan_room(layout, i, j);
            plan_views(room, rng, views);
            const glm::dvec2 hub = plan_walkways(room, rng);
            furnish_room(mesh, rng, room, hub);
        }
    }

    const std::string source =
        "rooms(" + std::to_string(config.rooms_x) + "x" + std::to_string(config.rooms_y) +
        ",seed=" + std::to_string(config.seed) + ",detail=" + std::to_string(config.detail) + ")";
    Scene scene(mesh.take_positions(), mesh.take_triangles(), source);
    // Minimum sizes and chords keep every triangle's corners apart in float.
    RC5D_CHECK_EQ(scene.degenerate_count(), 0u);
    return {std::move(scene), std::move(views)};
}

}  // namespace rc5d::scene
