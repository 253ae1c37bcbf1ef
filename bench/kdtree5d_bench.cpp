// Whole builds of the 5D ray-space tree (paper section 3, Table 1's trial 1)
// with their Table 2 figures as counters, two threads, SoftRenderer:
//   trial1/oa_dm5  paper Table 1 trial 1 on the stand-in: oa_dm5, strategy
//                  size, cell depth 10, sample depth 6, error threshold 0.3
//                  as scripts/reproduce-paper.sh builds it (when
//                  ../shared/scenes/oa_dm5.obj is there; one iteration);
//   depth4/oa_dm5  the same build at cell depth 4: the baseline of the
//                  ratio printed at the end, cheap enough to run often;
//   depth12/rooms  BuildConfig's defaults but cell depth 12 (the default 24
//                  takes many minutes) on a 2 x 2 rooms scene
//                  (scene::generate_rooms), always there.
// Counters: s/build (wall time), cells, tri_avg and tri_max (triangles per
// leaf), depth_avg and depth_max (cell depth), sample_avg and sample_max
// (sample depth), file_MB (the .rc5d's bytes / 10^6), file_obj (its size
// over the OBJ's, 0 for the generated scene), samples (rendered).
// Each case checks what it built (untimed, manual time): no leaf below
// max_depth, lists ascending, for the cheap cases the same file bytes with
// one thread, and every build the first build's bytes.
//
//   build/release/bench/kdtree5d_bench [--benchmark_filter=depth4]
//   RC5D_BENCH_ITERATIONS=n fixes every case's iterations (bench_support.h).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench_support.h"
#include "kdtree5d/build.h"
#include "kdtree5d/file.h"
#include "scene/obj.h"
#include "scene/rooms.h"

namespace rc5d::bench {
namespace {

struct BuildCase {
    const scene::Scene* scene = nullptr;
    std::uintmax_t obj_bytes = 0;  // 0: generated, no file
    kdtree5d::BuildConfig config;
    bool check_threads = false;  // also build with one thread and compare the bytes
};

// No leaf below the maximum depth, lists ascending. (Balancing merges
// sibling leaves with equal lists, so a leaf above max_candidates may sit
// above max_depth: the bound itself is build_test.cpp's.)
bool obeys_strategy(const kdtree5d::Tree5D& tree, const kdtree5d::BuildConfig& config) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> stack;  // node, depth
    for (const std::uint32_t r : tree.roots) stack.push_back({r, 0});
    while (!stack.empty()) {
        const auto [index, depth] = stack.back();
        stack.pop_back();
        const kdtree5d::Node& n = tree.nodes[index];
        if (!n.leaf()) {
            stack.push_back({n.child[0], depth + 1});
            stack.push_back({n.child[1], depth + 1});
            continue;
        }
        const std::vector<std::uint32_t>& list = tree.lists[n.list];
        if (!std::is_sorted(list.begin(), list.end()) || depth > config.max_depth) return false;
    }
    return true;
}

void build_case(benchmark::State& state, BuildCase c) {
    kdtree5d::BuildStats stats;
    std::string first;  // the first build's bytes, which the others must equal
    for (auto _ : state) {
        const auto start = std::chrono::steady_clock::now();
        const kdtree5d::Tree5D tree = kdtree5d::build_tree(*c.scene, c.config, &stats);
        // Manual time: the checks below are not timed.
        state.SetIterationTime(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        const std::string bytes = kdtree5d::encode_rc5d(tree);
        if (!first.empty()) {
            if (bytes != first) {
                state.SkipWithError("a build gave other bytes than the first");
                return;
            }
            continue;
        }
        first = bytes;
        if (!obeys_strategy(tree, c.config) || stats.leaves == 0) {
            state.SkipWithError("the tree has a leaf below max_depth, an unsorted list or no leaves");
            return;
        }
        if (c.check_threads) {
            kdtree5d::BuildConfig one = c.config;
            one.threads = 1;
            if (kdtree5d::encode_rc5d(kdtree5d::build_tree(*c.scene, one)) != first) {
                state.SkipWithError("one thread built other bytes than two");
                return;
            }
        }
    }
    state.counters["s/build"] = benchmark::Counter(
        1.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["cells"] = double(stats.leaves);
    state.counters["tri_avg"] = stats.leaf_set_avg;
    state.counters["tri_max"] = double(stats.leaf_set_max);
    state.counters["depth_avg"] = stats.cell_depth.avg;
    state.counters["depth_max"] = double(stats.cell_depth.max);
    state.counters["sample_avg"] = stats.sample_depth.avg;
    state.counters["sample_max"] = double(stats.sample_depth.max);
    state.counters["file_MB"] = double(first.size()) / 1e6;
    state.counters["file_obj"] = c.obj_bytes == 0 ? 0.0 : double(first.size()) / double(c.obj_bytes);
    state.counters["samples"] = double(stats.samples_rendered);
}

kdtree5d::BuildConfig trial1_config(std::uint32_t max_depth) {
    kdtree5d::BuildConfig c;
    c.strategy = kdtree5d::Strategy::kSize;
    c.max_depth = max_depth;
    c.sampling.sample_depth = 6;
    // The trials' threshold (SamplingConfig::error_threshold says why).
    c.sampling.error_threshold = 0.3;
    c.threads = 2;
    return c;
}

}  // namespace
}  // namespace rc5d::bench

int main(int argc, char** argv) {
    using namespace rc5d;
    using namespace rc5d::bench;
    benchmark::Initialize(&argc, argv);
    const benchmark::IterationCount fixed = fixed_iterations_from_env();
    const auto add = [&](const std::string& name, const BuildCase& c,
                         benchmark::IterationCount iterations) {
        auto* b = benchmark::RegisterBenchmark(name.c_str(), build_case, c);
        b->Unit(benchmark::kSecond)->UseManualTime()->Iterations(fixed > 0 ? fixed : iterations);
    };

    std::optional<scene::Scene> dm5;
    std::uintmax_t dm5_bytes = 0;
    if (const auto path = shared_scene("oa_dm5.obj")) {
        dm5 = scene::load_obj(path->string());
        dm5_bytes = std::filesystem::file_size(*path);
    } else {
        std::fprintf(stderr, "kdtree5d_bench: %s/oa_dm5.obj is missing: no trial-1 cases\n",
                     scenes_dir().string().c_str());
    }
    scene::RoomsConfig rooms_config;
    rooms_config.rooms_x = rooms_config.rooms_y = 2;
    const scene::Scene rooms = scene::generate_rooms(rooms_config).scene;

    if (dm5) {
        add("depth4/oa_dm5", {&*dm5, dm5_bytes, trial1_config(4), true}, 1);
        add("trial1/oa_dm5", {&*dm5, dm5_bytes, trial1_config(10), false}, 1);
    }
    kdtree5d::BuildConfig defaults;
    defaults.max_depth = 12;
    defaults.threads = 2;
    add("depth12/rooms", {&rooms, 0, defaults, true}, 1);

    RatioReporter reporter("s/build", "depth4");
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
