// 5D ray shooting (paper section 3, the query): classify the ray into its
// leaf of the 5D tree, then test only that leaf's candidates, through the
// exact reference's nearest-hit step (tracer/nearest_hit.h), so that the
// answer is the nearest (t, id) among the candidates with the BVH's tie
// rule. The only way it can differ from the exact reference is a triangle
// the preprocess falsely excluded from the leaf (aggressive visibility,
// paper 3.3); eval/ measures how often.
//
// The paper tests the candidates in no order (its Table 4: 595 tests per
// ray). Here a leaf with many candidates searches them through a BVH of
// its own (tracer::Bvh over the list, reading the scene's triangles from
// one shared array), and a smaller leaf's triangles are laid out
// contiguously at load time, in groups of four tested at once
// (tracer/watertight4.h, the scalar test's bits), sorted by a lower bound
// of t that holds for every ray of the leaf's direction face: with dominant
// axis a and d[a] > 0, a triangle's points have coordinate a at least lo_a
// (its box's lower side), so a ray from o reaches it no earlier than
// (lo_a - o[a]) / d[a]; the order of lo_a is that bound's order for every
// ray of the face. The walk stops as soon as the next group's bound exceeds
// the hit found. Bounds are padded and compared as conservatively as the
// BVH's slab tests (tracer/conservative.h), so stopping never changes the
// answer; tests hold every search to brute force over the leaf's
// candidates on every ray of real scenes.
//
// Finding the leaf is a walk of one comparison per level (ten on a trial-1
// tree, a fifth of a ray's time). Coherent rays skip it: a Cursor keeps the
// last ray's leaf cell, and a ray inside it is that leaf's. The batch form
// classifies every ray so, then shoots the rays leaf by leaf, so that an
// incoherent batch fetches each leaf's structures once.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/aabb.h"
#include "common/ray.h"
#include "kdtree5d/tree.h"
#include "scene/scene.h"
#include "tracer/accelerator.h"
#include "tracer/bvh.h"
#include "tracer/hit.h"
#include "tracer/watertight4.h"

namespace rc5d::kdtree5d {

// What shooting cost, summed over rays.
struct ShootStats {
    std::uint64_t rays = 0;
    std::uint64_t classified = 0;            // rays that fell in a leaf
    std::uint64_t classification_steps = 0;  // inner nodes walked (one comparison each)
    std::uint64_t triangle_tests = 0;
    std::uint64_t bvh_node_visits = 0;  // in the leaves' BVHs

    ShootStats& operator+=(const ShootStats& o) {
        rays += o.rays;
        classified += o.classified;
        classification_steps += o.classification_steps;
        triangle_tests += o.triangle_tests;
        bvh_node_visits += o.bvh_node_visits;
        return *this;
    }
};

// How a leaf's candidates are searched (bench/shoot_bench.cpp measures the
// choices against each other and against the BVH).
enum class CandidateOrder : std::uint8_t {
    kNearestFirst,  // by the lower bound of t, stopping early (the default)
    kListOrder,     // every candidate, no early stop (the paper's way)
};
struct ShootConfig {
    CandidateOrder order = CandidateOrder::kNearestFirst;
    // Leaves with at least this many candidates search them through a small
    // BVH of their own (tracer::Bvh over the list) instead of the ordered
    // walk; kNever turns that off. Measured on oa_dm5's trial-1 file and
    // the rooms scene (bench/shoot_bench.cpp, 5d-bvh-from-N): 16 to 128
    // are alike within the noise, 512 is slower (0.53x and 0.75x the BVH
    // against 0.87x and 0.80x).
    static constexpr std::uint32_t kNever = ~std::uint32_t{0};
    std::uint32_t bvh_min_candidates = 48;
    // How the leaves' BVHs are built (tracer::BvhConfig's defaults, the
    // whole scene's BVH's).
    tracer::BvhConfig leaf_bvh{};
    // The ordered walk tests four triangles at once (tracer/watertight4.h,
    // the same bits as the scalar test); false: one at a time.
    bool simd = true;
    // The batch form classifies every ray first and then shoots the rays
    // leaf by leaf, so that a leaf's structures come into the cache once per
    // batch (the same hits; bench/shoot_bench's 5d-batch against
    // 5d-batch-in-order); false: each run of rays in its order.
    bool group_batches = true;
};

// A loaded .rc5d tree over its scene, ready to shoot. Immutable once built:
// any number of threads may shoot through one VisibilityTree at once.
class VisibilityTree final : public tracer::Accelerator {
public:
    // Throws rc5d::Error(kBadInput) naming `source` (the file) when the
    // tree was built for another scene (hash or triangle count differ).
    VisibilityTree(const scene::Scene& scene, Tree5D tree, const std::string& source = "the tree",
                   const ShootConfig& config = {});
    // load_rc5d, checked against the scene, then the above.
    [[nodiscard]] static VisibilityTree load(const scene::Scene& scene, const std::string& path,
                                             const ShootConfig& config = {});

    // The nearest hit among the candidates of the ray's leaf in
    // [ray.tmin, ray.tmax] (tmin >= 0); no hit when the ray falls in no
    // leaf (it misses the root box, or has a zero or non-finite direction).
    [[nodiscard]] tracer::Hit intersect(const Ray& ray, ShootStats* stats = nullptr) const;

    // What one thread's queries remember between rays: the leaf the last
    // ray fell in. A ray in that leaf's cell skips the walk down the tree
    // (ten dependent steps on a trial-1 tree, a fifth of a ray's time):
    // five comparisons with the cell's bounds give the same leaf, exactly.
    // Coherent rays (a picture's pixels in order, a bounce pass over them)
    // mostly stay in one leaf. A cursor belongs to one thread at a time; it
    // may go to another tree, which then starts it afresh.
    class Cursor {
    public:
        Cursor() = default;

    private:
        friend class VisibilityTree;
        const VisibilityTree* tree_ = nullptr;
        std::uint32_t cell_ = 0;  // into the tree's leaf cells
    };
    // The same answer as intersect(ray, stats), bit for bit.
    [[nodiscard]] tracer::Hit intersect(const Ray& ray, Cursor& cursor,
                                        ShootStats* stats = nullptr) const;
    // The same for every ray, in parallel (TBB); hits[i] answers rays[i].
    // The rays are classified through a cursor per run and then shot leaf
    // by leaf (ShootConfig::group_batches). The counters are the same on any
    // number of threads.
    void intersect(std::span<const Ray> rays, std::span<tracer::Hit> hits,
                   ShootStats* stats = nullptr) const;

    // tracer::Accelerator: node_visits counts classification steps.
    [[nodiscard]] std::string_view name() const override { return "5d"; }
    [[nodiscard]] tracer::Hit closest_hit(const Ray& ray, tracer::RayStats* stats) const override;

    // The leaf node (an index into tree().nodes) that the ray falls in, the
    // one classify() returns; nothing where classify gives nothing.
    [[nodiscard]] std::optional<std::uint32_t> leaf_of(const Ray& ray) const;

    [[nodiscard]] const Tree5D& tree() const { return tree_; }
    [[nodiscard]] const ShootConfig& config() const { return config_; }
    // Leaves' blocks (one per distinct face and list) and those with a BVH.
    [[nodiscard]] std::size_t block_count() const { return block_begin_.size() - 1; }
    [[nodiscard]] std::size_t bvh_block_count() const;
    // The shooting structures (not the Tree5D itself).
    [[nodiscard]] std::size_t memory_bytes() const;

    // A triangle as the leaves store it: corners copied, id kept.
    using LeafTriangle = tracer::Bvh::LeafTriangle;

private:
    // The ray as a point of ray space, as ray_point() gives it: its
    // coordinates in Dim order (x, y, z, u, v) and its direction's face.
    // False where classify gives nothing.
    struct Point {
        double c[kDims];
        int face;
    };
    [[nodiscard]] bool point_of(const Ray& ray, Point& out) const;
    // The leaf the point falls in, with the steps taken.
    struct Walk {
        std::uint32_t node;
        std::uint32_t steps;
        int face;
    };
    [[nodiscard]] Walk walk(const Point& p) const;
    // The point's leaf through the cursor: the cursor's own when the point
    // lies in its cell (no steps), else by the walk, which the cursor then
    // keeps.
    [[nodiscard]] Walk locate(const Point& p, Cursor& cursor) const;
    // The leaf's candidates searched for the ray's nearest hit.
    [[nodiscard]] tracer::Hit shoot_leaf(const Ray& ray, const Walk& w, ShootStats* stats) const;

    Tree5D tree_;
    ShootConfig config_;
    float padding_ = 0.0f;    // as the BVH pads its boxes
    float magnitude_ = 0.0f;  // the scene's largest coordinate
    Aabb float_box_;          // the root box in float, as classify's entry test uses
    // The tree as the walk reads it: one 24-byte record a node, so that a
    // step is one load. An inner node's split coordinate (its cell's
    // midpoint along dim, the value classify compares with) and children;
    // a leaf's block of triangles (dim = kLeaf).
    struct WalkNode {
        double split = 0.0;
        std::uint32_t child[2] = {0, 0};  // a leaf: child[0] is its block
        std::uint8_t dim = Node::kLeaf;
    };
    std::vector<WalkNode> walk_;
    // Per leaf (a leaf node's child[1]): its cell as the walk decides it,
    // lo <= c < hi per coordinate in Dim order, where lo is the largest split
    // the path went up from (-infinity if none) and hi the least it went down
    // from (+infinity if none): a point is inside exactly when the walk
    // would reach this leaf.
    struct LeafCell {
        double lo[kDims], hi[kDims];
        std::uint32_t node;
        int face;
        [[nodiscard]] bool contains(const Point& p) const;
    };
    std::vector<LeafCell> cells_;
    static constexpr std::uint32_t kNoCell = ~std::uint32_t{0};  // a ray in no leaf
    // Blocks are per (face, list): [block_begin_[b], block_begin_[b + 1]).
    std::vector<std::uint32_t> block_begin_;
    // Ordered blocks: per slot (four a group) the padded lower side of the
    // triangle's box along the face's axis, signed (+infinity for a spare
    // lane), and the triangles in groups of four lanes.
    std::vector<float> keys_;
    std::vector<tracer::Triangle4> groups_;
    std::vector<std::uint32_t> block_size_;  // per block: its triangles (0: it has a BVH)
    // Per block: the index of its BVH in bvhs_, or kNoBvh where the ordered
    // walk searches it. The BVHs lie side by side (one load fewer between a
    // leaf and its first node) and read their triangles from by_id_ (every
    // triangle by id).
    static constexpr std::uint32_t kNoBvh = ~std::uint32_t{0};
    std::vector<std::uint32_t> block_bvh_;
    std::vector<tracer::Bvh> bvhs_;
    std::vector<LeafTriangle> by_id_;
};

}  // namespace rc5d::kdtree5d
