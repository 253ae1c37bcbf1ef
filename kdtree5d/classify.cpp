#include "kdtree5d/classify.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"

namespace rc5d::kdtree5d {

std::optional<RayPoint> ray_point(const Tree5D& tree, const Ray& ray) {
    const glm::vec3& d = ray.dir;
    const glm::vec3& o = ray.org;
    if (!(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z))) return std::nullopt;
    if (!(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z))) return std::nullopt;
    if (d.x == 0.0f && d.y == 0.0f && d.z == 0.0f) return std::nullopt;
    const Aabb box{glm::vec3(tree.root_lo), glm::vec3(tree.root_hi)};
    const std::optional<BoxEntry> entry = enter_box(ray, box);
    if (!entry) return std::nullopt;
    RayPoint p;
    // The float box may be a rounding larger than the double one, whose
    // cells are the tree's.
    for (int k = 0; k < 3; ++k) {
        p.origin[k] = std::clamp(double(entry->ray.org[k]), tree.root_lo[k], tree.root_hi[k]);
    }
    p.direction = direction_coordinates(entry->ray.dir);
    return p;
}

std::optional<Leaf> classify(const Tree5D& tree, const Ray& ray) {
    const std::optional<RayPoint> p = ray_point(tree, ray);
    if (!p) return std::nullopt;
    const glm::dvec3& origin = p->origin;
    const DirectionCoordinates& dc = p->direction;
    Leaf leaf{tree.roots[std::size_t(dc.face.face)], tree.root_cell(dc.face.face)};
    const auto coordinate = [&](Dim dim) {
        return dim == Dim::kU ? dc.u : dim == Dim::kV ? dc.v : origin[int(dim)];
    };
    // A tree is at most nodes.size() deep; bounding the walk guards against a
    // malformed one looping.
    for (std::size_t steps = 0; steps <= tree.nodes.size(); ++steps) {
        RC5D_CHECK(leaf.node < tree.nodes.size());
        const Node& node = tree.nodes[leaf.node];
        if (node.leaf()) return leaf;
        const Dim dim = Dim(node.dim);
        const std::array<Cell5D, 2> halves = leaf.cell.split(dim);
        // Cell5D's rule: the lower half is [lo, mid), so mid itself is upper.
        const int side = coordinate(dim) < halves[0].upper(dim) ? 0 : 1;
        leaf.node = node.child[side];
        leaf.cell = halves[std::size_t(side)];
    }
    RC5D_CHECK(false && "classify: the tree has a cycle");
    return std::nullopt;
}

std::span<const std::uint32_t> candidates(const Tree5D& tree, const Leaf& leaf) {
    const Node& node = tree.nodes[leaf.node];
    RC5D_CHECK(node.leaf() && node.list < tree.lists.size());
    return tree.lists[node.list];
}

}  // namespace rc5d::kdtree5d
