#include "tracer/bvh.h"

#include <tbb/parallel_invoke.h>
#include <xxhash.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "common/check.h"
#include "tracer/conservative.h"
#include "tracer/nearest_hit.h"
#include "tracer/simd4.h"
#include "tracer/watertight.h"

namespace rc5d::tracer {

namespace {

constexpr std::uint32_t kLeafFlag = 0x80000000u;
constexpr int kCountBits = 4;
constexpr std::uint32_t kMaxLeafSize = (1u << kCountBits) - 1;
constexpr std::uint32_t kMaxTriangles = 1u << (31 - kCountBits);

bool is_leaf(Bvh::NodeRef ref) { return (ref & kLeafFlag) != 0; }
std::uint32_t leaf_first(Bvh::NodeRef ref) { return (ref & ~kLeafFlag) >> kCountBits; }
std::uint32_t leaf_count(Bvh::NodeRef ref) { return ref & kMaxLeafSize; }
Bvh::NodeRef make_leaf(std::uint32_t first, std::uint32_t count) {
    return kLeafFlag | (first << kCountBits) | count;
}

// Build ------------------------------------------------------------------------

struct PrimRef {
    Aabb box;
    glm::vec3 centroid;
    std::uint32_t id;
};

struct BuildNode {
    Aabb box;
    std::uint32_t begin = 0, end = 0;  // the primitives, for a leaf
    std::unique_ptr<BuildNode> child[2];
    [[nodiscard]] bool leaf() const { return child[0] == nullptr; }
};

// SAH trees are shallow in practice, but pathological inputs (sizes in a
// geometric series) can make them deep; below this depth object-median
// splits take over, which bounds the depth by this plus log2 of the count.
constexpr int kSahDepthLimit = 48;
// The binary tree is at most kSahDepthLimit + 27 levels deep (median
// splits of 2^27 triangles); collapsing it keeps that bound, and a 4-wide
// node pushes at most 3 children.
constexpr int kMaxDepth = kSahDepthLimit + 28;
constexpr int kStackSize = 3 * kMaxDepth + 1;

constexpr int kMaxBins = 64;

struct Bin {
    Aabb box;
    std::uint32_t count = 0;
};

class Builder {
public:
    Builder(std::vector<PrimRef>& prims, const BvhConfig& config)
        : prims_(prims), config_(config) {}

    std::unique_ptr<BuildNode> build(std::uint32_t begin, std::uint32_t end, int depth) {
        auto node = std::make_unique<BuildNode>();
        Aabb centroids;
        for (std::uint32_t i = begin; i < end; ++i) {
            node->box.extend(prims_[i].box);
            centroids.extend(prims_[i].centroid);
        }
        node->begin = begin;
        node->end = end;
        const std::uint32_t n = end - begin;
        if (n == 1) return node;

        const std::uint32_t mid = depth < kSahDepthLimit ? split(begin, end, node->box, centroids)
                                                         : median_split(begin, end, centroids);
        if (mid == begin) return node;  // a leaf is cheaper

        auto build_left = [&] { node->child[0] = build(begin, mid, depth + 1); };
        auto build_right = [&] { node->child[1] = build(mid, end, depth + 1); };
        if (n >= static_cast<std::uint32_t>(config_.parallel_grain)) {
            tbb::parallel_invoke(build_left, build_right);
        } else {
            build_left();
            build_right();
        }
        return node;
    }

private:
    // Partitions [begin, end) by the best SAH split and returns its middle,
    // or `begin` when the range should stay a leaf. Ties between candidate
    // splits go to the lowest axis, then the lowest bin, so the result
    // depends on the input alone.
    std::uint32_t split(std::uint32_t begin, std::uint32_t end, const Aabb& box,
                        const Aabb& centroids) {
        const std::uint32_t n = end - begin;
        const int bins = config_.bins;
        const glm::vec3 extent = centroids.extent();

        float best_cost = std::numeric_limits<float>::infinity();
        int best_axis = -1;
        int best_bin = 0;
        std::array<Bin, kMaxBins> bin;
        std::array<float, kMaxBins> right_area;
        std::array<std::uint32_t, kMaxBins> right_count;
        for (int axis = 0; axis < 3; ++axis) {
            const float scale = float(bins) / extent[axis];
            // A zero or denormal extent (all centroids in one plane) has no
            // cut, nor has an infinite one (a NaN or infinite centroid).
            if (!(extent[axis] > 0.0f) || !std::isfinite(extent[axis]) || !std::isfinite(scale)) {
                continue;
            }
            std::fill(bin.begin(), bin.begin() + bins, Bin{});
            for (std::uint32_t i = begin; i < end; ++i) {
                const int b = bin_index(prims_[i].centroid[axis], centroids.lo[axis], scale);
                bin[b].box.extend(prims_[i].box);
                ++bin[b].count;
            }
            // Sweep from the right, then from the left, pricing each cut.
            Aabb acc;
            std::uint32_t count = 0;
            for (int b = bins - 1; b > 0; --b) {
                acc.extend(bin[b].box);
                count += bin[b].count;
                right_area[b] = acc.half_area();
                right_count[b] = count;
            }
            acc = Aabb{};
            count = 0;
            for (int b = 1; b < bins; ++b) {
                acc.extend(bin[b - 1].box);
                count += bin[b - 1].count;
                if (count == 0 || right_count[b] == 0) continue;
                const float cost =
                    float(count) * acc.half_area() + float(right_count[b]) * right_area[b];
                if (cost < best_cost) {
                    best_cost = cost;
                    best_axis = axis;
                    best_bin = b;
                }
            }
        }

        const float area = box.half_area();
        const float leaf_cost = float(n) * area;
        const float split_cost = config_.traversal_cost * area + best_cost;
        const bool may_be_leaf = n <= static_cast<std::uint32_t>(config_.max_leaf_size);
        if (best_axis < 0) {
            // Every centroid in one point: no cut separates them. Halve the
            // range if it is too large for a leaf.
            return may_be_leaf ? begin : begin + n / 2;
        }
        if (may_be_leaf && leaf_cost <= split_cost) return begin;

        const float lo = centroids.lo[best_axis];
        const float scale = float(bins) / extent[best_axis];
        const auto middle =
            std::partition(prims_.begin() + begin, prims_.begin() + end, [&](const PrimRef& p) {
                return bin_index(p.centroid[best_axis], lo, scale) < best_bin;
            });
        const auto mid = static_cast<std::uint32_t>(middle - prims_.begin());
        RC5D_CHECK(mid > begin && mid < end);
        return mid;
    }

    // Halves the range at the median centroid along the widest axis (ties by
    // id), or returns `begin` when it fits a leaf. Used below kSahDepthLimit,
    // where it bounds the depth whatever the geometry.
    std::uint32_t median_split(std::uint32_t begin, std::uint32_t end, const Aabb& centroids) {
        if (end - begin <= static_cast<std::uint32_t>(config_.max_leaf_size)) return begin;
        const int axis = centroids.largest_axis();
        const std::uint32_t mid = begin + (end - begin) / 2;
        // A NaN centroid (a scene built with NaN corners) counts as +inf, so
        // that the order stays a strict weak one.
        const auto key = [axis](const PrimRef& p) {
            const float c = p.centroid[axis];
            return std::isnan(c) ? std::numeric_limits<float>::infinity() : c;
        };
        std::nth_element(prims_.begin() + begin, prims_.begin() + mid, prims_.begin() + end,
                         [&key](const PrimRef& a, const PrimRef& b) {
                             return key(a) < key(b) || (key(a) == key(b) && a.id < b.id);
                         });
        return mid;
    }

    // Clamped in float, before the cast, which NaN or a value past the int
    // range would make undefined; the same bins as clamping after it.
    int bin_index(float value, float lo, float scale) const {
        const float t = (value - lo) * scale;
        if (!(t > 0.0f)) return 0;
        if (!(t < float(config_.bins - 1))) return config_.bins - 1;
        return static_cast<int>(t);
    }

    std::vector<PrimRef>& prims_;
    const BvhConfig& config_;
};


class Flattener {
public:
    Flattener(const std::vector<PrimRef>& prims, const scene::Scene& scene, float padding,
              std::vector<Bvh::Node>& nodes, std::vector<Bvh::LeafTriangle>& triangles)
        : prims_(prims), scene_(scene), padding_(padding), nodes_(nodes), triangles_(triangles) {}

    Bvh::NodeRef flatten(const BuildNode& node, int depth) {
        max_depth_ = std::max(max_depth_, depth);
        if (node.leaf()) return leaf(node);

        // Open the largest inner grandchild until four children are in
        // hand (ties to the first, so the result is a function of the tree).
        const BuildNode* children[4] = {node.child[0].get(), node.child[1].get()};
        int count = 2;
        while (count < 4) {
            int open = -1;
            float largest = -1.0f;
            for (int c = 0; c < count; ++c) {
                if (!children[c]->leaf() && children[c]->box.half_area() > largest) {
                    largest = children[c]->box.half_area();
                    open = c;
                }
            }
            if (open < 0) break;
            const BuildNode* opened = children[open];
            for (int c = count; c > open + 1; --c) children[c] = children[c - 1];
            children[open] = opened->child[0].get();
            children[open + 1] = opened->child[1].get();
            ++count;
        }

        const auto index = static_cast<std::uint32_t>(nodes_.size());
        nodes_.emplace_back();
        for (int c = 0; c < 4; ++c) {
            const Aabb box = c < count ? children[c]->box : Aabb{};
            for (int axis = 0; axis < 3; ++axis) {
                const float pad = c < count ? padding_ : 0.0f;
                nodes_[index].bounds[(2 * axis) * 4 + c] = box.lo[axis] - pad;
                nodes_[index].bounds[(2 * axis + 1) * 4 + c] = box.hi[axis] + pad;
            }
        }
        for (int c = 0; c < 4; ++c) {
            const Bvh::NodeRef ref = c < count ? flatten(*children[c], depth + 1) : make_leaf(0, 0);
            nodes_[index].child[c] = ref;
        }
        return index;
    }

    [[nodiscard]] int max_depth() const { return max_depth_; }
    [[nodiscard]] std::size_t leaves() const { return leaves_; }

private:
    Bvh::NodeRef leaf(const BuildNode& node) {
        ++leaves_;
        const auto first = static_cast<std::uint32_t>(triangles_.size());
        for (std::uint32_t i = node.begin; i < node.end; ++i) {
            const std::uint32_t id = prims_[i].id;
            const auto v = scene_.vertices(id);
            triangles_.push_back({v[0], v[1], v[2], id});
        }
        return make_leaf(first, node.end - node.begin);
    }

    const std::vector<PrimRef>& prims_;
    const scene::Scene& scene_;
    float padding_;
    std::vector<Bvh::Node>& nodes_;
    std::vector<Bvh::LeafTriangle>& triangles_;
    int max_depth_ = 0;
    std::size_t leaves_ = 0;
};

// Traversal --------------------------------------------------------------------


struct SlabRay {
    float inv[3];
    int near[3];  // 1 where the ray runs towards -axis: its near side is hi
    // The origin for near sides and for far sides: moved apart by the extra
    // padding a ray from beyond the scene needs (zero for rays from inside).
    float org_near[3], org_far[3];
    float tmin;
    // The same, laid out for Node::bounds: offsets of the near and far
    // sides' four floats, and the values in every lane.
    int near_offset[3], far_offset[3];
    simd::vfloat4 org_near4[3], org_far4[3], inv4[3];

    SlabRay(const Ray& ray, float magnitude) : tmin(ray.tmin) {
        // The boxes are padded for rays whose origin is within the scene's
        // magnitude (box_padding); a ray from farther out makes errors in
        // proportion to its own coordinates, so widen each box for it.
        const float extra = extra_padding(ray, magnitude);
        for (int k = 0; k < 3; ++k) {
            // A zero (or denormal) component gives a huge finite inverse,
            // never infinity: (bound - org) * inv is then never NaN.
            const float inverse = 1.0f / ray.dir[k];
            inv[k] = std::isfinite(inverse)
                         ? inverse
                         : std::copysign(std::numeric_limits<float>::max(), ray.dir[k]);
            near[k] = inv[k] < 0.0f ? 1 : 0;
            // lo - extra - org = lo - (org + extra), hi + extra - org = hi - (org - extra).
            const float toward = near[k] ? -extra : extra;
            org_near[k] = ray.org[k] + toward;
            org_far[k] = ray.org[k] - toward;
            near_offset[k] = (2 * k + near[k]) * 4;
            far_offset[k] = (2 * k + 1 - near[k]) * 4;
            org_near4[k] = simd::vfloat4::broadcast(org_near[k]);
            org_far4[k] = simd::vfloat4::broadcast(org_far[k]);
            inv4[k] = simd::vfloat4::broadcast(inv[k]);
        }
    }
};

// Tests the four children's boxes at once; returns a bit per child hit in
// [tmin, tmax], and their entry distances.
inline int intersect_children(const Bvh::Node& node, const SlabRay& r, float tmax,
                              float tnear_out[4]) {
    using simd::vfloat4;
    const float* b = node.bounds;
    const vfloat4 nx = (vfloat4::load(b + r.near_offset[0]) - r.org_near4[0]) * r.inv4[0];
    const vfloat4 ny = (vfloat4::load(b + r.near_offset[1]) - r.org_near4[1]) * r.inv4[1];
    const vfloat4 nz = (vfloat4::load(b + r.near_offset[2]) - r.org_near4[2]) * r.inv4[2];
    const vfloat4 fx = (vfloat4::load(b + r.far_offset[0]) - r.org_far4[0]) * r.inv4[0];
    const vfloat4 fy = (vfloat4::load(b + r.far_offset[1]) - r.org_far4[1]) * r.inv4[1];
    const vfloat4 fz = (vfloat4::load(b + r.far_offset[2]) - r.org_far4[2]) * r.inv4[2];
    const vfloat4 tnear = max(max(nx, ny), max(nz, vfloat4::broadcast(r.tmin)));
    const vfloat4 tfar =
        min(min(min(fx, fy), fz) * vfloat4::broadcast(kRobustFar), vfloat4::broadcast(tmax));
    tnear.store(tnear_out);
    return less_equal_mask(tnear, tfar);
}

inline bool intersect_box(const Aabb& box, const SlabRay& r, float tmax) {
    float tnear = r.tmin, tfar = std::numeric_limits<float>::infinity();
    for (int k = 0; k < 3; ++k) {
        const float lo = (r.near[k] ? box.hi[k] : box.lo[k]);
        const float hi = (r.near[k] ? box.lo[k] : box.hi[k]);
        tnear = std::max(tnear, (lo - r.org_near[k]) * r.inv[k]);
        tfar = std::min(tfar, (hi - r.org_far[k]) * r.inv[k]);
    }
    return tnear <= std::min(tfar * kRobustFar, tmax);
}

}  // namespace

// Bvh ----------------------------------------------------------------------------

namespace {

std::vector<std::uint32_t> all_ids(const scene::Scene& scene) {
    std::vector<std::uint32_t> ids(scene.triangle_count());
    for (std::uint32_t id = 0; id < scene.triangle_count(); ++id) ids[id] = id;
    return ids;
}

}  // namespace

Bvh::Bvh(const scene::Scene& scene, const BvhConfig& config) : Bvh(scene, all_ids(scene), config) {}

Bvh::Bvh(const scene::Scene& scene, std::span<const std::uint32_t> ids, const BvhConfig& config) {
    RC5D_CHECK(config.bins >= 2 && config.bins <= kMaxBins);
    RC5D_CHECK(config.max_leaf_size >= 1 && config.max_leaf_size <= static_cast<int>(kMaxLeafSize));
    RC5D_CHECK_LT(scene.triangle_count(), kMaxTriangles);

    std::vector<PrimRef> prims;
    prims.reserve(ids.size());
    for (const std::uint32_t id : ids) {
        RC5D_CHECK_LT(id, scene.triangle_count());
        if (scene.is_degenerate(id)) continue;
        PrimRef p;
        for (const glm::vec3& v : scene.vertices(id)) p.box.extend(v);
        p.centroid = p.box.centre();
        p.id = id;
        prims.push_back(p);
    }

    magnitude_ = magnitude_of(scene.bounds());
    const float padding = box_padding(magnitude_);
    if (prims.empty()) {
        root_ = make_leaf(0, 0);
        return;
    }
    Builder builder(prims, config);
    const std::unique_ptr<BuildNode> root =
        builder.build(0, static_cast<std::uint32_t>(prims.size()), 0);

    nodes_.reserve(2 * prims.size() / std::max(1, config.max_leaf_size / 2) + 1);
    triangles_.reserve(prims.size());
    Flattener flattener(prims, scene, padding, nodes_, triangles_);
    root_ = flattener.flatten(*root, 0);
    depth_ = flattener.max_depth();
    RC5D_CHECK_LT(depth_, kMaxDepth);
    leaf_count_ = flattener.leaves();
    root_bounds_.lo = root->box.lo - glm::vec3(padding);
    root_bounds_.hi = root->box.hi + glm::vec3(padding);
    nodes_.shrink_to_fit();
}

std::size_t Bvh::memory_bytes() const {
    return nodes_.size() * sizeof(Node) + triangles_.size() * sizeof(LeafTriangle) +
           leaf_ids_.size() * sizeof(std::uint32_t);
}

std::vector<Bvh::LeafTriangle> Bvh::triangles_by_id(const scene::Scene& scene) {
    std::vector<LeafTriangle> out(scene.triangle_count());
    for (std::uint32_t id = 0; id < scene.triangle_count(); ++id) {
        const auto v = scene.vertices(id);
        out[id] = LeafTriangle{v[0], v[1], v[2], id};
    }
    return out;
}

void Bvh::share_triangles(const LeafTriangle* by_id) {
    RC5D_CHECK(by_id != nullptr && shared_ == nullptr);
    leaf_ids_.reserve(triangles_.size());
    for (const LeafTriangle& t : triangles_) leaf_ids_.push_back(t.id);
    triangles_.clear();
    triangles_.shrink_to_fit();
    shared_ = by_id;
}

std::uint64_t Bvh::structure_hash() const {
    XXH64_state_t* state = XXH64_createState();
    XXH64_reset(state, 0);
    XXH64_update(state, &root_, sizeof root_);
    XXH64_update(state, nodes_.data(), nodes_.size() * sizeof(Node));
    XXH64_update(state, triangles_.data(), triangles_.size() * sizeof(LeafTriangle));
    XXH64_update(state, leaf_ids_.data(), leaf_ids_.size() * sizeof(std::uint32_t));
    const std::uint64_t hash = XXH64_digest(state);
    XXH64_freeState(state);
    return hash;
}

namespace {

// The traversal shared by both queries. `visit_leaf(first, count, tmax)`
// tests a leaf, may lower tmax, and returns true to end the walk.
template <typename VisitLeaf>
inline void traverse(const std::vector<Bvh::Node>& nodes, Bvh::NodeRef root,
                     const Aabb& root_bounds, float magnitude, const Ray& ray, float& tmax,
                     std::uint64_t& visits, VisitLeaf&& visit_leaf) {
    RC5D_DCHECK(ray.tmin >= 0.0f);
    const SlabRay slab(ray, magnitude);
    if (!intersect_box(root_bounds, slab, tmax)) return;
    Bvh::NodeRef stack_ref[kStackSize];
    float stack_t[kStackSize];
    int sp = 0;
    Bvh::NodeRef ref = root;
    while (true) {
        if (is_leaf(ref)) {
            if (visit_leaf(leaf_first(ref), leaf_count(ref), tmax)) return;
        } else {
            ++visits;
            const Bvh::Node& node = nodes[ref];
            float tnear[4];
            int mask = intersect_children(node, slab, tmax, tnear);
            if (mask != 0) {
                // Visit the nearest child next and postpone the others,
                // farthest deepest in the stack (ties: lower slot first).
                int order[4];
                int n = 0;
                for (; mask != 0; mask &= mask - 1) {
                    const int c = __builtin_ctz(static_cast<unsigned>(mask));
                    int k = n++;
                    while (k > 0 && tnear[order[k - 1]] > tnear[c]) {
                        order[k] = order[k - 1];
                        --k;
                    }
                    order[k] = c;
                }
                for (int k = n - 1; k > 0; --k) {
                    stack_ref[sp] = node.child[order[k]];
                    stack_t[sp] = tnear[order[k]];
                    ++sp;
                }
                RC5D_DCHECK_LT(sp, kStackSize);
                ref = node.child[order[0]];
                continue;
            }
        }
        // Pop the nearest postponed child that can still hold a hit; equal
        // distance still can (a hit there may win on id).
        while (true) {
            if (sp == 0) return;
            --sp;
            if (stack_t[sp] <= tmax) {
                ref = stack_ref[sp];
                break;
            }
        }
    }
}

}  // namespace

template <bool kRefuseEdgeOn, bool kShared>
Hit Bvh::closest_hit_impl(const Ray& ray, RayStats* stats) const {
    const WatertightRay wray(ray);
    Hit best;
    float tmax = ray.tmax;
    std::uint64_t tests = 0, visits = 0;
    traverse(nodes_, root_, root_bounds_, magnitude_, ray, tmax, visits,
             [&](std::uint32_t first, std::uint32_t count, float& limit) {
                 tests += count;
                 for (std::uint32_t k = first; k < first + count; ++k) {
                     const LeafTriangle& tri = kShared ? shared_[leaf_ids_[k]] : triangles_[k];
                     nearest_hit_step<kRefuseEdgeOn>(wray, tri.a, tri.b, tri.c, tri.id, best,
                                                     limit);
                 }
                 return false;
             });
    if (stats != nullptr) {
        stats->triangle_tests += tests;
        stats->node_visits += visits;
    }
    return best;
}

Hit Bvh::closest_hit(const Ray& ray, RayStats* stats) const {
    return shared_ != nullptr ? closest_hit_impl<true, true>(ray, stats)
                              : closest_hit_impl<true, false>(ray, stats);
}

Hit Bvh::closest_hit_accepting_edge_on(const Ray& ray, RayStats* stats) const {
    return shared_ != nullptr ? closest_hit_impl<false, true>(ray, stats)
                              : closest_hit_impl<false, false>(ray, stats);
}

bool Bvh::any_hit(const Ray& ray, RayStats* stats) const {
    const WatertightRay wray(ray);
    float tmax = ray.tmax;
    std::uint64_t tests = 0, visits = 0;
    bool hit = false;
    traverse(nodes_, root_, root_bounds_, magnitude_, ray, tmax, visits,
             [&](std::uint32_t first, std::uint32_t count, float& limit) {
                 for (std::uint32_t k = first; k < first + count; ++k) {
                     ++tests;
                     const LeafTriangle& tri =
                         shared_ != nullptr ? shared_[leaf_ids_[k]] : triangles_[k];
                     float t, u, v;
                     if (intersect_watertight(wray, tri.a, tri.b, tri.c, limit, t, u, v)) {
                         hit = true;
                         return true;
                     }
                 }
                 return false;
             });
    if (stats != nullptr) {
        stats->triangle_tests += tests;
        stats->node_visits += visits;
    }
    return hit;
}

}  // namespace rc5d::tracer
