// Closed test meshes with shared vertices: an icosphere, optionally with its
// vertices jittered, and a regular grid that rays can hit exactly on
// vertices and edges.
#pragma once

#include <array>
#include <map>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "scene/scene.h"
#include "test_support.h"
#include "tracer/ray_sets.h"

namespace rc5d::testing {

// An icosahedron subdivided `levels` times and pushed onto a sphere of
// `radius` around `centre`; each vertex then moved by up to `jitter` *
// radius in a random direction (the mesh stays closed: vertices are shared).
inline scene::Scene icosphere(int levels, glm::dvec3 centre, double radius, double jitter,
                              std::uint64_t seed) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<glm::dvec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                 {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                 {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<scene::Triangle> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
        auto mid = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            auto [it, inserted] = midpoints.try_emplace(key, std::uint32_t(p.size()));
            if (inserted) p.push_back((p[a] + p[b]) * 0.5);
            return it->second;
        };
        std::vector<scene::Triangle> next;
        for (const auto& tri : f) {
            const std::uint32_t ab = mid(tri[0], tri[1]), bc = mid(tri[1], tri[2]),
                                ca = mid(tri[2], tri[0]);
            next.push_back({tri[0], ab, ca});
            next.push_back({tri[1], bc, ab});
            next.push_back({tri[2], ca, bc});
            next.push_back({ab, bc, ca});
        }
        f = std::move(next);
    }
    TestRng rng(seed);
    std::vector<glm::vec3> positions;
    for (const glm::dvec3& q : p) {
        glm::dvec3 v = centre + radius * glm::normalize(q);
        if (jitter > 0.0) {
            const double length = jitter * radius * rng.uniform();
            v += length * tracer::random_direction(rng);
        }
        positions.emplace_back(v);
    }
    return scene::Scene(std::move(positions), std::move(f), "icosphere");
}

// A closed box [lo, hi] whose six faces are each an n x n grid of quads
// (two triangles each), vertices shared along every face seam.
inline scene::Scene grid_box(int n, glm::vec3 lo, glm::vec3 hi) {
    std::vector<glm::vec3> positions;
    std::map<std::array<int, 3>, std::uint32_t> index;
    auto vertex = [&](int i, int j, int k) {
        auto [it, inserted] = index.try_emplace({i, j, k}, std::uint32_t(positions.size()));
        if (inserted) {
            const glm::vec3 f(float(i) / float(n), float(j) / float(n), float(k) / float(n));
            positions.push_back(lo + f * (hi - lo));
        }
        return it->second;
    };
    std::vector<scene::Triangle> triangles;
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = 0; side <= n; side += n) {
            for (int a = 0; a < n; ++a) {
                for (int b = 0; b < n; ++b) {
                    auto at = [&](int da, int db) {
                        std::array<int, 3> c{};
                        c[axis] = side;
                        c[(axis + 1) % 3] = a + da;
                        c[(axis + 2) % 3] = b + db;
                        return vertex(c[0], c[1], c[2]);
                    };
                    triangles.push_back({at(0, 0), at(1, 0), at(1, 1)});
                    triangles.push_back({at(0, 0), at(1, 1), at(0, 1)});
                }
            }
        }
    }
    return scene::Scene(std::move(positions), std::move(triangles), "grid box");
}

}  // namespace rc5d::testing
