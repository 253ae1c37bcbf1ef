#include "app/tree_report.h"

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace rc5d::app {

TreeFigures tree_figures(const kdtree5d::Tree5D& tree) {
    TreeFigures f;
    double triangles = 0.0, depth = 0.0, sample_depth = 0.0;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> stack;  // node, depth
    for (const std::uint32_t root : tree.roots) stack.emplace_back(root, 0u);
    while (!stack.empty()) {
        const auto [index, d] = stack.back();
        stack.pop_back();
        const kdtree5d::Node& node = tree.nodes.at(index);
        if (!node.leaf()) {
            stack.emplace_back(node.child[1], d + 1);
            stack.emplace_back(node.child[0], d + 1);
            continue;
        }
        const std::size_t size = tree.lists.at(node.list).size();
        ++f.cells;
        triangles += double(size);
        f.triangles_max = std::max(f.triangles_max, size);
        depth += d;
        f.cell_depth_max = std::max(f.cell_depth_max, d);
        sample_depth += node.sample_depth;
        f.sample_depth_max = std::max<std::uint32_t>(f.sample_depth_max, node.sample_depth);
    }
    if (f.cells > 0) {
        f.triangles_avg = triangles / double(f.cells);
        f.cell_depth_avg = depth / double(f.cells);
        f.sample_depth_avg = sample_depth / double(f.cells);
    }
    return f;
}

const char* strategy_name(kdtree5d::Strategy strategy) {
    switch (strategy) {
        case kdtree5d::Strategy::kNaive:
            return "naive";
        case kdtree5d::Strategy::kSize:
            return "size";
        case kdtree5d::Strategy::kSeparation:
            return "separation";
    }
    return "unknown";
}

nlohmann::ordered_json parameters_json(const kdtree5d::BuildParameters& p) {
    return {{"strategy", strategy_name(p.strategy)},
            {"max_candidates", p.max_candidates},
            {"max_depth", p.max_depth},
            {"sample_depth", p.sample_depth},
            {"min_sample_depth", p.min_sample_depth},
            {"sample_depth_fall", p.sample_depth_fall},
            {"resolution", p.resolution},
            {"min_resolution", p.min_resolution},
            {"resolution_fall", p.resolution_fall},
            {"tiles", p.tiles},
            {"error_threshold", p.error_threshold},
            {"point_depth", p.point_depth},
            {"minor_depth_drop", p.minor_depth_drop},
            {"backend", p.backend},
            {"balance", p.balanced}};
}

nlohmann::ordered_json tree_json(const kdtree5d::Tree5D& tree, std::uint64_t file_bytes) {
    const TreeFigures f = tree_figures(tree);
    return {{"scene_hash", scene::hash_hex(tree.scene_hash)},
            {"triangles", tree.triangle_count},
            {"cells", f.cells},
            {"triangles_per_cell", {{"avg", f.triangles_avg}, {"max", f.triangles_max}}},
            {"cell_depth", {{"avg", f.cell_depth_avg}, {"max", f.cell_depth_max}}},
            {"sample_depth", {{"avg", f.sample_depth_avg}, {"max", f.sample_depth_max}}},
            {"file_bytes", file_bytes},
            {"nodes", tree.nodes.size()},
            {"lists", tree.lists.size()},
            {"root_box",
             {{"lo", {tree.root_lo.x, tree.root_lo.y, tree.root_lo.z}},
              {"hi", {tree.root_hi.x, tree.root_hi.y, tree.root_hi.z}}}},
            {"parameters", parameters_json(tree.parameters)}};
}

std::string tree_text(const kdtree5d::Tree5D& tree, std::uint64_t file_bytes) {
    const TreeFigures f = tree_figures(tree);
    const kdtree5d::BuildParameters& p = tree.parameters;
    char line[512];
    std::string out;
    const auto add = [&](int n) { out.append(line, std::size_t(std::max(n, 0))); };
    add(std::snprintf(line, sizeof line, "scene: hash %s, %u triangles\n",
                      scene::hash_hex(tree.scene_hash).c_str(), tree.triangle_count));
    add(std::snprintf(line, sizeof line, "cells: %zu (%zu nodes, %zu distinct lists)\n", f.cells,
                      tree.nodes.size(), tree.lists.size()));
    add(std::snprintf(line, sizeof line, "triangles per cell: avg %.2f, max %zu\n", f.triangles_avg,
                      f.triangles_max));
    add(std::snprintf(line, sizeof line, "cell depth: avg %.2f, max %u\n", f.cell_depth_avg,
                      f.cell_depth_max));
    add(std::snprintf(line, sizeof line, "sample depth: avg %.2f, max %u\n", f.sample_depth_avg,
                      f.sample_depth_max));
    add(std::snprintf(line, sizeof line, "file size: %llu bytes\n",
                      static_cast<unsigned long long>(file_bytes)));
    add(std::snprintf(
        line, sizeof line,
        "parameters: --strategy %s --max-candidates %u --max-depth %u --sample-depth %u "
        "--min-sample-depth %u --sample-depth-fall %u --resolution %u --min-resolution %u "
        "--resolution-fall %u --tiles %u --error-threshold %g --point-depth %u "
        "--minor-depth-drop %u --backend %s%s\n",
        strategy_name(p.strategy), p.max_candidates, p.max_depth, p.sample_depth,
        p.min_sample_depth, p.sample_depth_fall, p.resolution, p.min_resolution, p.resolution_fall,
        p.tiles, p.error_threshold, p.point_depth, p.minor_depth_drop, p.backend.c_str(),
        p.balanced ? "" : " --no-balance"));
    return out;
}

}  // namespace rc5d::app
