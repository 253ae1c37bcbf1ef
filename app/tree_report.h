// The figures of a 5D tree (the paper's Table 2) that `info` prints and
// `build --report` writes (DESIGN.md, Reports), computed from the tree as
// it is stored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "kdtree5d/tree.h"

namespace rc5d::app {

struct TreeFigures {
    std::size_t cells = 0;  // leaves
    double triangles_avg = 0.0;
    std::size_t triangles_max = 0;
    double cell_depth_avg = 0.0;
    std::uint32_t cell_depth_max = 0;
    double sample_depth_avg = 0.0;
    std::uint32_t sample_depth_max = 0;
};

// Walks the six roots: every leaf counts once per occurrence.
[[nodiscard]] TreeFigures tree_figures(const kdtree5d::Tree5D& tree);

[[nodiscard]] const char* strategy_name(kdtree5d::Strategy strategy);

// Every build parameter the file echoes.
[[nodiscard]] nlohmann::ordered_json parameters_json(const kdtree5d::BuildParameters& p);

// DESIGN.md's info keys, plus the program version and the root box.
[[nodiscard]] nlohmann::ordered_json tree_json(const kdtree5d::Tree5D& tree,
                                               std::uint64_t file_bytes);

// Table 2 as text, a line a figure.
[[nodiscard]] std::string tree_text(const kdtree5d::Tree5D& tree, std::uint64_t file_bytes);

}  // namespace rc5d::app
