// The 5D ray-space tree (paper section 3, after Arvo and Kirk 1987): six
// roots over one origin box, one per direction face, each split at
// midpoints of x, y, z, u, v down to leaves that hold a candidate list.
// This header is the in-memory form that the builder fills, the .rc5d file
// stores and classification walks; it knows nothing of how it was built.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/ray.h"
#include "common/ray_space.h"

namespace rc5d::kdtree5d {

// How cells are split (paper 3.2.2).
enum class Strategy : std::uint8_t {
    kNaive = 0,       // each dimension in turn, a complete tree to max_depth
    kSize = 1,        // A, Maximum Candidate Set Size: split until <= max_candidates
    kSeparation = 2,  // B, Most Separated Dimension: the split whose sampled children are smallest
};

// A node of the tree. Inner nodes name their split dimension and their two
// children (lower half first, Cell5D::split's order); leaves name their
// candidate list. Nodes are stored so that a node's children come after it.
struct Node {
    static constexpr std::uint8_t kLeaf = 0xFF;
    std::uint8_t dim = kLeaf;       // 0..4 (Dim) for an inner node, kLeaf for a leaf
    std::uint8_t sample_depth = 0;  // a leaf: the sample depth its set reached
    std::uint32_t child[2] = {0, 0};  // inner: indices into Tree5D::nodes
    std::uint32_t list = 0;           // leaf: index into Tree5D::lists
    [[nodiscard]] bool leaf() const { return dim == kLeaf; }
    friend bool operator==(const Node&, const Node&) = default;
};

// What a build was asked for, echoed in the file (every field is written).
struct BuildParameters {
    Strategy strategy = Strategy::kSize;
    std::uint32_t max_candidates = 0;
    std::uint32_t max_depth = 0;
    // The sampling configuration, field by field (visibility::SamplingConfig).
    std::uint32_t sample_depth = 0, min_sample_depth = 0, sample_depth_fall = 0;
    std::uint32_t resolution = 0, min_resolution = 0, resolution_fall = 0;
    std::uint32_t tiles = 0;
    double error_threshold = 0.0;
    std::uint32_t point_depth = 0, minor_depth_drop = 0;
    std::string backend;  // "soft", "egl" or "osmesa"
    bool balanced = true;
    friend bool operator==(const BuildParameters&, const BuildParameters&) = default;
};

class Tree5D {
public:
    // The scene the tree was built for.
    std::uint64_t scene_hash = 0;
    std::uint32_t triangle_count = 0;
    // The origin box the six roots share (visibility::root_box).
    glm::dvec3 root_lo{0.0}, root_hi{0.0};
    BuildParameters parameters;
    // roots[f]: the node of face f.
    std::array<std::uint32_t, 6> roots{};
    std::vector<Node> nodes;
    // Candidate lists, each sorted ascending, each distinct (leaves with
    // equal sets share one).
    std::vector<std::vector<std::uint32_t>> lists;

    // The root cell of face f.
    [[nodiscard]] Cell5D root_cell(int face) const {
        return Cell5D::root(DirectionFace{face}, root_lo, root_hi);
    }
    friend bool operator==(const Tree5D&, const Tree5D&) = default;
};

}  // namespace rc5d::kdtree5d
