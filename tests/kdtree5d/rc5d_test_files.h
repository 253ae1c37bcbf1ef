// Hand-built Tree5D values and byte surgery on .rc5d files, for the file's
// tests (and the fuzz target's seed corpus, which file_test writes).
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

#include <xxhash.h>

#include "common/random.h"
#include "kdtree5d/tree.h"

namespace rc5d::testing {

// A random but valid tree: six roots (in a shuffled face order), random
// splits with children after their parents, random sorted distinct lists.
// Fields a node does not use are 0, as a decoded file gives them.
inline kdtree5d::Tree5D random_tree(std::uint64_t seed, std::uint32_t max_nodes = 200,
                                    std::uint32_t list_count = 20) {
    Rng rng(seed);
    kdtree5d::Tree5D tree;
    tree.scene_hash = rng.next();
    tree.triangle_count = 1 + rng.below(rng.below(2) ? 100 : 5'000'000);
    for (int i = 0; i < 3; ++i) {
        tree.root_lo[i] = rng.uniform(-100.0, 0.0);
        tree.root_hi[i] = tree.root_lo[i] + rng.uniform(0.0, 50.0);
    }
    kdtree5d::BuildParameters& p = tree.parameters;
    p.strategy = static_cast<kdtree5d::Strategy>(rng.below(3));
    p.max_candidates = rng.below(1000);
    p.max_depth = rng.below(40);
    p.sample_depth = rng.below(8);
    p.min_sample_depth = rng.below(8);
    p.sample_depth_fall = rng.below(4);
    p.resolution = rng.below(512);
    p.min_resolution = rng.below(64);
    p.resolution_fall = rng.below(4);
    p.tiles = rng.below(16);
    p.error_threshold = rng.uniform();
    p.point_depth = rng.below(8);
    p.minor_depth_drop = rng.below(4);
    p.backend = std::vector<std::string>{"soft", "egl", "osmesa"}[rng.below(3)];
    p.balanced = rng.below(2) == 1;

    // Lists: sorted, distinct ids below the triangle count; equal lists
    // (an empty one is likely) stored once.
    std::vector<std::vector<std::uint32_t>> lists;
    for (std::uint32_t l = 0; l < std::max<std::uint32_t>(list_count, 1); ++l) {
        std::vector<std::uint32_t> list;
        const std::uint32_t size = rng.below(std::min<std::uint32_t>(tree.triangle_count, 40) + 1);
        for (std::uint32_t k = 0; k < size; ++k) list.push_back(rng.below(tree.triangle_count));
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
        lists.push_back(std::move(list));
    }
    std::sort(lists.begin(), lists.end());
    lists.erase(std::unique(lists.begin(), lists.end()), lists.end());
    // A shuffled order: the file keeps the order it is given.
    for (std::size_t i = lists.size(); i > 1; --i)
        std::swap(lists[i - 1], lists[rng.below(static_cast<std::uint32_t>(i))]);
    tree.lists = std::move(lists);

    std::array<std::uint32_t, 6> faces{0, 1, 2, 3, 4, 5};
    for (std::uint32_t i = 6; i > 1; --i) std::swap(faces[i - 1], faces[rng.below(i)]);
    for (std::uint32_t f = 0; f < 6; ++f) tree.roots[faces[f]] = f;
    tree.nodes.resize(6);
    for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
        kdtree5d::Node node;
        if (tree.nodes.size() + 2 <= max_nodes && rng.below(3) != 0) {
            node.dim = static_cast<std::uint8_t>(rng.below(5));
            node.child[0] = static_cast<std::uint32_t>(tree.nodes.size());
            node.child[1] = node.child[0] + 1;
            tree.nodes.resize(tree.nodes.size() + 2);
        } else {
            node.list = rng.below(static_cast<std::uint32_t>(tree.lists.size()));
            node.sample_depth = static_cast<std::uint8_t>(rng.below(256));
        }
        tree.nodes[i] = node;
    }
    return tree;
}

// Where a section's payload lies in a file.
struct SectionSpan {
    std::size_t header_at = 0;  // its tag
    std::size_t payload_at = 0;
    std::size_t size = 0;
};

inline std::uint64_t read_le64(std::string_view bytes, std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
        v |= std::uint64_t{static_cast<std::uint8_t>(bytes[at + i])} << (8 * i);
    return v;
}
inline void write_le64(std::string& bytes, std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes[at + i] = static_cast<char>(v >> (8 * i));
}
inline void write_le32(std::string& bytes, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>(v >> (8 * i));
}

// The sections of a well-framed file, in order (magic 9 bytes, version 4).
inline std::vector<SectionSpan> sections(std::string_view bytes) {
    std::vector<SectionSpan> out;
    std::size_t at = 13;
    while (at + 20 <= bytes.size()) {
        const std::size_t size = read_le64(bytes, at + 4);
        out.push_back({at, at + 20, size});
        at += 20 + size;
    }
    return out;
}

// The file with section `index`'s payload replaced, its length and checksum
// made to match, so that only validation can object.
inline std::string replace_payload(std::string_view bytes, std::size_t index,
                                   std::string_view payload) {
    const SectionSpan s = sections(bytes).at(index);
    std::string out(bytes.substr(0, s.payload_at));
    out.append(payload);
    out.append(bytes.substr(s.payload_at + s.size));
    write_le64(out, s.header_at + 4, payload.size());
    write_le64(out, s.header_at + 12, XXH64(payload.data(), payload.size(), 0));
    return out;
}

// Section `index`'s payload of `bytes`.
inline std::string payload(std::string_view bytes, std::size_t index) {
    const SectionSpan s = sections(bytes).at(index);
    return std::string(bytes.substr(s.payload_at, s.size));
}

}  // namespace rc5d::testing
