// Shared pieces of the kdtree5d tests: a small scene, light sampling, and
// walks over a tree's leaves.
#pragma once

#include <cstdint>
#include <functional>

#include "kdtree5d/build.h"
#include "kdtree5d/tree.h"
#include "scene/rooms.h"

namespace rc5d::kdtree5d::testing {

// Two rooms, coarse furniture: 5,716 triangles.
inline const scene::Scene& small_scene() {
    static const scene::Scene scene =
        scene::generate_rooms(
            scene::RoomsConfig{.rooms_x = 1, .rooms_y = 2, .seed = 3, .detail = 1})
            .scene;
    return scene;
}

// Light sampling, so that a build of a few hundred cells takes a second.
inline visibility::SamplingConfig light_sampling() {
    visibility::SamplingConfig s;
    s.sample_depth = 1;
    s.resolution = 16;
    s.min_resolution = 8;
    return s;
}

inline BuildConfig small_config(Strategy strategy, std::uint32_t max_depth) {
    BuildConfig c;
    c.strategy = strategy;
    c.max_depth = max_depth;
    c.max_candidates = 48;
    c.sampling = light_sampling();
    c.balance = false;
    return c;
}

// Calls visit(node index, parent index or -1, depth) in pre-order.
inline void walk(const Tree5D& tree,
                 const std::function<void(std::uint32_t, std::int64_t, int)>& visit) {
    const std::function<void(std::uint32_t, std::int64_t, int)> go =
        [&](std::uint32_t n, std::int64_t parent, int depth) {
            visit(n, parent, depth);
            const Node& node = tree.nodes[n];
            if (node.leaf()) return;
            go(node.child[0], n, depth + 1);
            go(node.child[1], n, depth + 1);
        };
    for (std::uint32_t root : tree.roots) go(root, -1, 0);
}

}  // namespace rc5d::kdtree5d::testing
