// The exact reference: a bounding volume hierarchy over the scene's
// triangles, built with the binned surface area heuristic, traversed in
// order (nearer child first) with early exit, using the watertight test.
//
// It gives the same answer as testing every triangle (naive.h), to the bit,
// for every ray with tmin >= 0: the nearest (t, id) in lexicographic order
// does not depend on the order triangles are tested in, and the traversal
// never culls a box that could hold a hit. Boxes are padded by 2^-18 of the
// scene's largest coordinate for the rounding of the triangle test and the
// slab test (conservative after Ize 2013, "Robust BVH Ray Traversal"), and
// by as much again of how far a ray's origin lies beyond that, for rays
// from far away.
//
// Rays in, or within rounding of, a triangle's plane are no exception: the
// triangle test refuses edge-on hits (watertight.h), so every hit it reports
// lies on its triangle, inside the triangle's padded box.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "common/aabb.h"
#include "common/ray.h"
#include "scene/scene.h"
#include "tracer/hit.h"

namespace rc5d::tracer {

struct BvhConfig {
    // Bins per axis for the surface area heuristic, 2..64.
    int bins = 16;
    // Triangles per leaf at most; the SAH stops earlier when splitting
    // costs more than it saves. 1..15.
    int max_leaf_size = 8;
    // SAH cost of visiting a node, relative to one triangle test.
    float traversal_cost = 1.0f;
    // Subtrees with fewer triangles than this are built by one task.
    int parallel_grain = 4096;
};

class Bvh {
public:
    // Degenerate triangles are left out: nothing reports them as hit.
    // The same tree results for any number of threads.
    explicit Bvh(const scene::Scene& scene, const BvhConfig& config = {});
    // Over the triangles `ids` of the scene only (any order, each once; the
    // 5D tree's leaves use this for their candidates). Boxes are padded as
    // for the whole scene.
    Bvh(const scene::Scene& scene, std::span<const std::uint32_t> ids,
        const BvhConfig& config = {});

    // The nearest hit in [ray.tmin, ray.tmax] (tmin >= 0), or no hit.
    // `stats` counts the triangle tests and node visits when given.
    [[nodiscard]] Hit closest_hit(const Ray& ray, RayStats* stats = nullptr) const;
    // The same without the refusal of edge-on hits (watertight.h): not
    // exact, and not for use but by bench/bvh_bench, which measures what the
    // refusal costs against it in one run.
    [[nodiscard]] Hit closest_hit_accepting_edge_on(const Ray& ray,
                                                    RayStats* stats = nullptr) const;
    // Whether anything is hit in [ray.tmin, ray.tmax]: stops at the first.
    [[nodiscard]] bool any_hit(const Ray& ray, RayStats* stats = nullptr) const;

    [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
    [[nodiscard]] std::size_t leaf_count() const { return leaf_count_; }
    [[nodiscard]] int depth() const { return depth_; }
    [[nodiscard]] std::size_t triangle_count() const { return triangles_.size(); }
    [[nodiscard]] std::size_t memory_bytes() const;
    [[nodiscard]] const Aabb& bounds() const { return root_bounds_; }
    // A hash of the whole structure: equal hashes mean equal trees.
    [[nodiscard]] std::uint64_t structure_hash() const;

    // A child reference: an inner node's index, or a leaf (the top bit set,
    // then 27 bits of first triangle and 4 bits of count; count 0 is an
    // empty slot).
    using NodeRef = std::uint32_t;

    // Four children per node: the binary SAH tree collapsed, so that one
    // visit tests four boxes at once (simd4.h). Unused slots have empty
    // boxes, which no ray hits. (Layout details, public for the size only.)
    struct Node {
        // bounds[(2 * axis + side) * 4 + child], side 0: lo, 1: hi.
        float bounds[24];
        NodeRef child[4];
    };
    // A triangle as the leaves store it: corners copied, id kept.
    struct LeafTriangle {
        glm::vec3 a, b, c;
        std::uint32_t id;
    };

    // Every triangle of the scene by id, as the leaves store them.
    [[nodiscard]] static std::vector<LeafTriangle> triangles_by_id(const scene::Scene& scene);
    // Lets the leaves read their triangles from `by_id` (triangles_by_id of
    // the same scene, which must outlive this BVH) through 4-byte ids
    // instead of copies of their own: many small BVHs over subsets of one
    // scene (the 5D tree's leaves) then share one hot copy of the
    // geometry. The answers stay the same bits.
    void share_triangles(const LeafTriangle* by_id);

private:
    template <bool kRefuseEdgeOn, bool kShared>
    [[nodiscard]] Hit closest_hit_impl(const Ray& ray, RayStats* stats) const;

    std::vector<Node> nodes_;
    std::vector<LeafTriangle> triangles_;   // empty once shared
    std::vector<std::uint32_t> leaf_ids_;   // with shared triangles: the leaves' ids
    const LeafTriangle* shared_ = nullptr;  // share_triangles()
    NodeRef root_ = 0;
    Aabb root_bounds_;
    float magnitude_ = 0.0f;  // the scene's largest coordinate (padding)
    std::size_t leaf_count_ = 0;
    int depth_ = 0;
};

}  // namespace rc5d::tracer
