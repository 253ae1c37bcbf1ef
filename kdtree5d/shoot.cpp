#include "kdtree5d/shoot.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <memory>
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
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    for (int face = 0; face < 6; ++face) {
        struct Pending {
            std::uint32_t index;
            Cell5D cell;
            LeafCell bounds;  // the walk's decisions on the way here
        };
        LeafCell unbounded{};
        std::fill(std::begin(unbounded.lo), std::end(unbounded.lo), -kInfinity);
        std::fill(std::begin(unbounded.hi), std::end(unbounded.hi), kInfinity);
        unbounded.face = face;
        std::vector<Pending> stack{
            {tree_.roots[std::size_t(face)], tree_.root_cell(face), unbounded}};
        while (!stack.empty()) {
            Pending at = stack.back();
            stack.pop_back();
            const std::uint32_t index = at.index;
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
                walk_[index].child[1] = std::uint32_t(cells_.size());
                at.bounds.node = index;
                cells_.push_back(at.bounds);
                continue;
            }
            const Dim dim = Dim(node.dim);
            const std::array<Cell5D, 2> halves = at.cell.split(dim);
            const double split = halves[0].upper(dim);
            walk_[index] = WalkNode{split, {node.child[0], node.child[1]}, node.dim};
            Pending lower{node.child[0], halves[0], at.bounds};
            Pending upper{node.child[1], halves[1], at.bounds};
            lower.bounds.hi[node.dim] = std::min(lower.bounds.hi[node.dim], split);
            upper.bounds.lo[node.dim] = std::max(upper.bounds.lo[node.dim], split);
            stack.push_back(upper);
            stack.push_back(lower);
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
    // thread builds it), then moved side by side in block order.
    by_id_ = tracer::Bvh::triangles_by_id(scene);
    std::vector<std::unique_ptr<tracer::Bvh>> built(blocks.size());
    tbb::parallel_for(std::size_t{0}, blocks.size(), [&](std::size_t b) {
        if (!with_bvh[b]) return;
        built[b] =
            std::make_unique<tracer::Bvh>(scene, tree_.lists[blocks[b].second], config_.leaf_bvh);
        built[b]->share_triangles(by_id_.data());
    });
    block_bvh_.assign(blocks.size(), kNoBvh);
    bvhs_.reserve(std::size_t(std::count(with_bvh.begin(), with_bvh.end(), 1)));
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        if (built[b] == nullptr) continue;
        block_bvh_[b] = std::uint32_t(bvhs_.size());
        bvhs_.push_back(std::move(*built[b]));
    }
}

std::size_t VisibilityTree::bvh_block_count() const { return bvhs_.size(); }

VisibilityTree VisibilityTree::load(const scene::Scene& scene, const std::string& path,
                                    const ShootConfig& config) {
    return VisibilityTree(scene, load_rc5d(path, scene.hash()), path, config);
}

// point_of and walk are forced inline, filling the coordinates in place: a
// std::optional<RayPoint> returned by value and copied into the walk's
// array cost store-forwarding stalls that halved the walk's speed
// (shoot_bench walk/: 11 against 26 Mrays/s).
[[gnu::always_inline]] inline bool VisibilityTree::point_of(const Ray& ray, Point& out) const {
    // The common case, an origin in the box, without the entry point's
    // arithmetic; the same point as ray_point() gives.
    const glm::vec3& o = ray.org;
    const glm::vec3& d = ray.dir;
    if (float_box_.contains(o) && std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z) &&
        !(d.x == 0.0f && d.y == 0.0f && d.z == 0.0f)) {
        for (int k = 0; k < 3; ++k) {
            out.c[k] = std::clamp(double(o[k]), tree_.root_lo[k], tree_.root_hi[k]);
        }
        const DirectionCoordinates dc = direction_coordinates(d);
        out.c[3] = dc.u;
        out.c[4] = dc.v;
        out.face = dc.face.face;
        return true;
    }
    const std::optional<RayPoint> p = ray_point(tree_, ray);
    if (!p) return false;
    out = Point{{p->origin.x, p->origin.y, p->origin.z, p->direction.u, p->direction.v},
                p->direction.face.face};
    return true;
}

[[gnu::always_inline]] inline VisibilityTree::Walk VisibilityTree::walk(const Point& p) const {
    std::uint32_t index = tree_.roots[std::size_t(p.face)];
    std::uint32_t steps = 0;
    for (const WalkNode* node = &walk_[index]; node->dim != Node::kLeaf; node = &walk_[index]) {
        // Cell5D's half-open rule, as classify: the midpoint is upper.
        index = node->child[p.c[node->dim] < node->split ? 0 : 1];
        ++steps;
    }
    return Walk{index, steps, p.face};
}

bool VisibilityTree::LeafCell::contains(const Point& p) const {
    bool inside = p.face == face;
    for (int k = 0; k < kDims; ++k) inside &= lo[k] <= p.c[k] && p.c[k] < hi[k];
    return inside;
}

std::optional<std::uint32_t> VisibilityTree::leaf_of(const Ray& ray) const {
    Point p;
    if (!point_of(ray, p)) return std::nullopt;
    return walk(p).node;
}

tracer::Hit VisibilityTree::intersect(const Ray& ray, ShootStats* stats) const {
    if (stats != nullptr) ++stats->rays;
    Point p;
    if (!point_of(ray, p)) return tracer::Hit{};
    return shoot_leaf(ray, walk(p), stats);
}

VisibilityTree::Walk VisibilityTree::locate(const Point& p, Cursor& cursor) const {
    if (cursor.tree_ == this) {
        const LeafCell& last = cells_[cursor.cell_];
        if (last.contains(p)) return Walk{last.node, 0, last.face};
    }
    const Walk w = walk(p);
    cursor.tree_ = this;
    cursor.cell_ = walk_[w.node].child[1];
    return w;
}

tracer::Hit VisibilityTree::intersect(const Ray& ray, Cursor& cursor, ShootStats* stats) const {
    if (stats != nullptr) ++stats->rays;
    Point p;
    if (!point_of(ray, p)) return tracer::Hit{};
    // locate() written out, with a call of shoot_leaf on each path: through
    // locate() and one call, eval's 5D rate on trial 1 was 5% lower (6.05
    // against 6.4 Mrays/s, two runs each).
    if (cursor.tree_ == this) {
        const LeafCell& last = cells_[cursor.cell_];
        if (last.contains(p)) return shoot_leaf(ray, Walk{last.node, 0, last.face}, stats);
    }
    const Walk w = walk(p);
    cursor.tree_ = this;
    cursor.cell_ = walk_[w.node].child[1];
    return shoot_leaf(ray, w, stats);
}

tracer::Hit VisibilityTree::shoot_leaf(const Ray& ray, const Walk& w, ShootStats* stats) const {
    tracer::Hit best;
    const std::uint32_t block = walk_[w.node].child[0];
    if (const std::uint32_t b = block_bvh_[block]; b != kNoBvh) {
        tracer::RayStats bvh_stats;
        best = bvhs_[b].closest_hit(ray, stats != nullptr ? &bvh_stats : nullptr);
        if (stats != nullptr) {
            ++stats->classified;
            stats->classification_steps += w.steps;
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
        const int face = w.face;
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
        stats->classification_steps += w.steps;
        stats->triangle_tests += std::min(k, begin + size) - begin;
    }
    return best;
}

namespace {

// fn(begin, end, stats) over [0, count) in runs of 256, in parallel, each
// run's counters added to `totals`. The simple partitioner cuts the range at
// the same places on any number of threads, so a cursor per run skips the
// same steps whatever the scheduling.
template <typename Fn>
void for_each_run(std::size_t count, tbb::combinable<ShootStats>& totals, Fn&& fn) {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, 256),
        [&](const tbb::blocked_range<std::size_t>& range) {
            ShootStats local;
            fn(range.begin(), range.end(), local);
            totals.local() += local;
        },
        tbb::simple_partitioner());
}

}  // namespace

void VisibilityTree::intersect(std::span<const Ray> rays, std::span<tracer::Hit> hits,
                               ShootStats* stats) const {
    RC5D_CHECK_EQ(rays.size(), hits.size());
    tbb::combinable<ShootStats> totals;
    if (!config_.group_batches || rays.size() >= kNoCell) {
        for_each_run(rays.size(), totals, [&](std::size_t begin, std::size_t end, ShootStats& local) {
            Cursor cursor;
            for (std::size_t i = begin; i != end; ++i) hits[i] = intersect(rays[i], cursor, &local);
        });
    } else {
        // Each ray's leaf cell first (through a cursor per run), then the
        // rays leaf by leaf (a stable counting sort: in their order within a
        // leaf), so that a leaf's structures are fetched once for all its
        // rays of the batch rather than once for each.
        std::vector<std::uint32_t> cell(rays.size());
        for_each_run(rays.size(), totals, [&](std::size_t begin, std::size_t end, ShootStats& local) {
            Cursor cursor;
            for (std::size_t i = begin; i != end; ++i) {
                ++local.rays;
                Point p;
                if (!point_of(rays[i], p)) {
                    cell[i] = kNoCell;
                    hits[i] = tracer::Hit{};
                    continue;
                }
                local.classification_steps += locate(p, cursor).steps;
                cell[i] = cursor.cell_;
            }
        });
        std::vector<std::uint32_t> start(cells_.size() + 1, 0);
        for (const std::uint32_t c : cell) {
            if (c != kNoCell) ++start[c + 1];
        }
        std::partial_sum(start.begin(), start.end(), start.begin());
        std::vector<std::uint32_t> order(start.back());
        for (std::size_t i = 0; i < rays.size(); ++i) {
            if (cell[i] != kNoCell) order[start[cell[i]]++] = std::uint32_t(i);
        }
        for_each_run(order.size(), totals, [&](std::size_t begin, std::size_t end, ShootStats& local) {
            for (std::size_t k = begin; k != end; ++k) {
                const std::uint32_t i = order[k];
                const LeafCell& leaf = cells_[cell[i]];
                hits[i] = shoot_leaf(rays[i], Walk{leaf.node, 0, leaf.face}, &local);
            }
        });
    }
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
           cells_.capacity() * sizeof(LeafCell) + block_bvh_.capacity() * sizeof(std::uint32_t) +
           std::accumulate(bvhs_.begin(), bvhs_.end(), std::size_t{0},
                           [](std::size_t sum, const tracer::Bvh& b) {
                               return sum + sizeof b + b.memory_bytes();
                           });
}

}  // namespace rc5d::kdtree5d
