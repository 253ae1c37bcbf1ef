#include "kdtree5d/shoot.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include "common/check.h"
#include "common/error.h"
#include "kdtree5d/classify.h"
#include "kdtree5d/file.h"
#include "tracer/conservative.h"
#include "tracer/nearest_hit.h"
#include "tracer/watertight.h"
#include "tracer/watertight4.h"

namespace rc5d::kdtree5d {

VisibilityTree::VisibilityTree(const scene::Scene& scene, Tree5D tree, const std::string& source,
                               const ShootConfig& config)
    : tree_(std::move(tree)), config_(config) {
    if (tree_.scene_hash != scene.hash() || tree_.triangle_count != scene.triangle_count()) {
        throw_bad_input(source, "built for another scene (its scene hash " +
                                    scene::hash_hex(tree_.scene_hash) + ", " +
                                    std::to_string(tree_.triangle_count) + " triangles; " +
                                    scene.source() + " has " + scene::hash_hex(scene.hash()) +
                                    ", " + std::to_string(scene.triangle_count()) + ")");
    }
    magnitude_ = tracer::magnitude_of(scene.bounds());
    float_box_ = Aabb{glm::vec3(tree_.root_lo), glm::vec3(tree_.root_hi)};
    // The BVH's padding (tracer/conservative.h): the hit point the
    // watertight test reports lies within it of the triangle's box.
    padding_ = tracer::box_padding(magnitude_);

    const std::size_t node_count = tree_.nodes.size();
    walk_.assign(node_count, WalkNode{});
    // Per leaf, in depth-first pre-order from face 0: the split values of the
    // inner nodes (the midpoint classify compares with), and one block of
    // triangles per distinct (face, list), numbered in first-occurrence order.
    std::unordered_map<std::uint64_t, std::uint32_t> block_of;
    std::vector<std::pair<int, std::uint32_t>> blocks;  // (face, list)
    std::vector<std::uint8_t> reached(node_count, 0);
    for (int face = 0; face < 6; ++face) {
        std::vector<std::pair<std::uint32_t, Cell5D>> stack{
            {tree_.roots[std::size_t(face)], tree_.root_cell(face)}};
        while (!stack.empty()) {
            auto [index, cell] = stack.back();
            stack.pop_back();
            // A decoded file is validated (no node reachable twice); a tree
            // made in memory is held to the same.
            RC5D_CHECK(index < node_count && !reached[index]);
            reached[index] = 1;
            const Node& node = tree_.nodes[index];
            if (node.leaf()) {
                RC5D_CHECK(node.list < tree_.lists.size());
                const std::uint64_t key = (std::uint64_t(face) << 32) | node.list;
                const auto [it, fresh] = block_of.emplace(key, std::uint32_t(blocks.size()));
                if (fresh) blocks.emplace_back(face, node.list);
                walk_[index].child[0] = it->second;
                continue;
            }
            const Dim dim = Dim(node.dim);
            const std::array<Cell5D, 2> halves = cell.split(dim);
            walk_[index] = WalkNode{halves[0].upper(dim), {node.child[0], node.child[1]}, node.dim};
            stack.emplace_back(node.child[1], halves[1]);
            stack.emplace_back(node.child[0], halves[0]);
        }
    }

    // The blocks: each list's non-degenerate triangles, ordered by the
    // lower bound of t along the face's axis (ties by id).
    block_begin_.reserve(blocks.size() + 1);
    block_begin_.push_back(0);
    std::vector<std::pair<float, std::uint32_t>> sorted;
    // Blocks that get a BVH keep no copy of their own: their BVH's leaves
    // read the scene's triangles from one shared array (by_id_).
    const auto big = [&](std::uint32_t list) {
        std::size_t count = 0;
        for (const std::uint32_t id : tree_.lists[list]) {
            count += id < scene.triangle_count() && !scene.is_degenerate(id) ? 1 : 0;
        }
        return count >= config_.bvh_min_candidates;
    };
    std::vector<std::uint8_t> with_bvh(blocks.size(), 0);
    for (const auto& [face, list] : blocks) {
        const std::size_t b = block_begin_.size() - 1;
        with_bvh[b] = big(list) ? 1 : 0;
        if (with_bvh[b]) {
            block_begin_.push_back(std::uint32_t(keys_.size()));
            block_size_.push_back(0);
            continue;
        }
        const int axis = face / 2;
        const bool negative = (face & 1) != 0;
        sorted.clear();
        for (const std::uint32_t id : tree_.lists[list]) {
            if (id >= scene.triangle_count() || scene.is_degenerate(id)) continue;
            const auto v = scene.vertices(id);
            const float lo = std::min({v[0][axis], v[1][axis], v[2][axis]});
            const float hi = std::max({v[0][axis], v[1][axis], v[2][axis]});
            // Signed so that ascending keys are ascending bounds: -(hi + pad)
            // for faces looking down the axis.
            sorted.emplace_back(negative ? -(hi + padding_) : lo - padding_, id);
        }
        std::sort(sorted.begin(), sorted.end());
        // Groups of four in lanes; the last group's spare lanes are zeros
        // (never read as hits) with keys of +infinity.
        for (std::size_t k = 0; k < sorted.size(); k += 4) {
            tracer::Triangle4& group = groups_.emplace_back();
            std::memset(&group, 0, sizeof group);
            for (std::size_t lane = 0; lane < 4; ++lane) {
                if (k + lane >= sorted.size()) {
                    keys_.push_back(std::numeric_limits<float>::infinity());
                    group.id[lane] = kNoItem;
                    continue;
                }
                const auto [key, id] = sorted[k + lane];
                const auto v = scene.vertices(id);
                for (int a = 0; a < 3; ++a) {
                    group.a[a][lane] = v[0][a];
                    group.b[a][lane] = v[1][a];
                    group.c[a][lane] = v[2][a];
                }
                group.id[lane] = id;
                keys_.push_back(key);
            }
        }
        RC5D_CHECK_LT(keys_.size(), std::size_t{std::numeric_limits<std::uint32_t>::max()});
        block_begin_.push_back(std::uint32_t(keys_.size()));
        block_size_.push_back(std::uint32_t(sorted.size()));
    }

    // The large blocks' BVHs, each over its list (the same tree whichever
    // thread builds it).
    by_id_ = tracer::Bvh::triangles_by_id(scene);
    bvh_.resize(blocks.size());
    tbb::parallel_for(std::size_t{0}, blocks.size(), [&](std::size_t b) {
        if (!with_bvh[b]) return;
        bvh_[b] =
            std::make_unique<tracer::Bvh>(scene, tree_.lists[blocks[b].second], config_.leaf_bvh);
        bvh_[b]->share_triangles(by_id_.data());
    });
}

std::size_t VisibilityTree::bvh_block_count() const {
    return std::size_t(std::count_if(bvh_.begin(), bvh_.end(), [](const auto& b) { return b != nullptr; }));
}

VisibilityTree VisibilityTree::load(const scene::Scene& scene, const std::string& path,
                                    const ShootConfig& config) {
    return VisibilityTree(scene, load_rc5d(path, scene.hash()), path, config);
}

std::optional<VisibilityTree::Walk> VisibilityTree::walk(const Ray& ray) const {
    // The ray as a point of ray space, as ray_point() gives it; the common
    // case, an origin in the box, without the entry point's arithmetic.
    const glm::vec3& o = ray.org;
    const glm::vec3& d = ray.dir;
    RayPoint p;
    if (float_box_.contains(o) && std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z) &&
        !(d.x == 0.0f && d.y == 0.0f && d.z == 0.0f)) {
        for (int k = 0; k < 3; ++k) {
            p.origin[k] = std::clamp(double(o[k]), tree_.root_lo[k], tree_.root_hi[k]);
        }
        p.direction = direction_coordinates(d);
    } else {
        const std::optional<RayPoint> entered = ray_point(tree_, ray);
        if (!entered) return std::nullopt;
        p = *entered;
    }
    const DirectionCoordinates& dc = p.direction;
    // The point's coordinates in Dim order: x, y, z, u, v.
    const double coordinate[kDims] = {p.origin.x, p.origin.y, p.origin.z, dc.u, dc.v};
    std::uint32_t index = tree_.roots[std::size_t(dc.face.face)];
    std::uint32_t steps = 0;
    for (const WalkNode* node = &walk_[index]; node->dim != Node::kLeaf; node = &walk_[index]) {
        // Cell5D's half-open rule, as classify: the midpoint is upper.
        index = node->child[coordinate[node->dim] < node->split ? 0 : 1];
        ++steps;
    }
    return Walk{index, steps, dc.face.face};
}

std::optional<std::uint32_t> VisibilityTree::leaf_of(const Ray& ray) const {
    const std::optional<Walk> w = walk(ray);
    if (!w) return std::nullopt;
    return w->node;
}

tracer::Hit VisibilityTree::intersect(const Ray& ray, ShootStats* stats) const {
    tracer::Hit best;
    const std::optional<Walk> w = walk(ray);
    if (stats != nullptr) ++stats->rays;
    if (!w) return best;

    const std::uint32_t block = walk_[w->node].child[0];
    if (const tracer::Bvh* bvh = bvh_[block].get(); bvh != nullptr) {
        tracer::RayStats bvh_stats;
        best = bvh->closest_hit(ray, stats != nullptr ? &bvh_stats : nullptr);
        if (stats != nullptr) {
            ++stats->classified;
            stats->classification_steps += w->steps;
            stats->triangle_tests += bvh_stats.triangle_tests;
            stats->bvh_node_visits += bvh_stats.node_visits;
        }
        return best;
    }
    // Slots [begin, begin + size) of keys_, groups_[slot / 4] lane slot % 4.
    const std::uint32_t begin = block_begin_[block];
    const std::uint32_t size = block_size_[block];
    const tracer::WatertightRay wray(ray);
    float tmax = ray.tmax;
    const bool simd = config_.simd;
    // Tests group `g` of the block (the lanes that hold triangles).
    const auto test_group = [&](std::uint32_t slot) {
        const tracer::Triangle4& group = groups_[slot / 4];
        const int count = int(std::min<std::uint32_t>(4, begin + size - slot));
        if (simd) {
            tracer::nearest_hit_step4(wray, group, count, best, tmax);
            return;
        }
        for (int lane = 0; lane < count; ++lane) {
            const glm::vec3 a(group.a[0][lane], group.a[1][lane], group.a[2][lane]);
            const glm::vec3 b(group.b[0][lane], group.b[1][lane], group.b[2][lane]);
            const glm::vec3 c(group.c[0][lane], group.c[1][lane], group.c[2][lane]);
            tracer::nearest_hit_step(wray, a, b, c, group.id[lane], best, tmax);
        }
    };
    std::uint32_t k = begin;
    if (config_.order == CandidateOrder::kListOrder) {
        for (; k < begin + size; k += 4) test_group(k);
    } else {
        // The ray's face is the one its leaf belongs to (its dominant axis,
        // d[axis] of the face's sign), so the bound below is increasing in
        // k. Rays from beyond the scene's magnitude round in proportion to
        // their own coordinates: move the origin back as the BVH widens its
        // boxes for them.
        const int face = w->face;
        const int axis = face / 2;
        const float sign = (face & 1) != 0 ? -1.0f : 1.0f;
        const float extra = tracer::extra_padding(ray, magnitude_);
        const float org = sign * ray.org[axis] + extra;
        const float inv = 1.0f / (sign * ray.dir[axis]);
        // A group's first key is its least: the walk stops at the first
        // group whose bound lies beyond the hit. Equal distance can still
        // win on id: only a bound beyond the hit (scaled for rounding) ends
        // the walk.
        for (; k < begin + size; k += 4) {
            if ((keys_[k] - org) * inv > tmax * tracer::kRobustFar) break;
            test_group(k);
        }
    }
    if (stats != nullptr) {
        ++stats->classified;
        stats->classification_steps += w->steps;
        stats->triangle_tests += std::min(k, begin + size) - begin;
    }
    return best;
}

void VisibilityTree::intersect(std::span<const Ray> rays, std::span<tracer::Hit> hits,
                               ShootStats* stats) const {
    RC5D_CHECK_EQ(rays.size(), hits.size());
    tbb::combinable<ShootStats> totals;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          ShootStats local;
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              hits[i] = intersect(rays[i], &local);
                          }
                          totals.local() += local;
                      });
    if (stats != nullptr) {
        totals.combine_each([&](const ShootStats& s) { *stats += s; });
    }
}

tracer::Hit VisibilityTree::closest_hit(const Ray& ray, tracer::RayStats* stats) const {
    if (stats == nullptr) return intersect(ray, nullptr);
    ShootStats s;
    const tracer::Hit hit = intersect(ray, &s);
    stats->triangle_tests += s.triangle_tests;
    stats->node_visits += s.classification_steps;
    return hit;
}

std::size_t VisibilityTree::memory_bytes() const {
    return walk_.capacity() * sizeof(WalkNode) +
           (block_begin_.capacity() + block_size_.capacity()) * sizeof(std::uint32_t) +
           keys_.capacity() * sizeof(float) + groups_.capacity() * sizeof(tracer::Triangle4) +
           by_id_.capacity() * sizeof(tracer::Bvh::LeafTriangle) +
           std::accumulate(bvh_.begin(), bvh_.end(), std::size_t{0},
                           [](std::size_t sum, const std::unique_ptr<tracer::Bvh>& b) {
                               return sum + (b != nullptr ? b->memory_bytes() : 0);
                           });
}

}  // namespace rc5d::kdtree5d
