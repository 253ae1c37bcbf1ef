// The opt-in long measurement (-DRC5D_LONG_TESTS=ON) behind SamplingConfig's
// defaults: false exclusion of fresh candidate sets over 100 cells per scene
// at depths 0..10 with 10,000 rays each, and a table of false exclusion
// against sampling time for settings around the defaults.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "candidate_check.h"

namespace rc5d::visibility {
namespace {

using testing::measure;
using testing::Measurement;

TEST(CandidateSetLong, FalseExclusionOfAHundredCellsByTenThousandRays) {
    const Measurement m = measure({}, 100, 10000, 501);
    m.print("default config, 100 cells x 10000 rays per scene");
    EXPECT_LT(m.mean(), 0.005);
}

TEST(CandidateSetLong, FalseExclusionAgainstTimeTable) {
    struct Row {
        std::string name;
        SamplingConfig config;
    };
    std::vector<Row> rows;
    const auto with = [&](std::string name, auto change) {
        SamplingConfig c;
        change(c);
        rows.push_back({std::move(name), c});
    };
    with("default", [](SamplingConfig&) {});
    with("S 0", [](SamplingConfig& c) { c.sample_depth = 0; });
    with("S 1", [](SamplingConfig& c) { c.sample_depth = 1; });
    with("S 3", [](SamplingConfig& c) { c.sample_depth = 3; });
    with("W 16", [](SamplingConfig& c) { c.resolution = 16; });
    with("W 32", [](SamplingConfig& c) { c.resolution = 32; });
    with("W 128", [](SamplingConfig& c) { c.resolution = 128; });
    with("E 0.05", [](SamplingConfig& c) { c.error_threshold = 0.05; });
    with("E 0.2", [](SamplingConfig& c) { c.error_threshold = 0.2; });
    with("E 0.4", [](SamplingConfig& c) { c.error_threshold = 0.4; });
    with("point-samples dominate from depth 6", [](SamplingConfig& c) { c.point_depth = 6; });
    with("point-samples dominate from depth 0", [](SamplingConfig& c) { c.point_depth = 0; });
    with("area-samples dominate at every depth", [](SamplingConfig& c) { c.point_depth = 1000; });
    with("no minor drop", [](SamplingConfig& c) { c.minor_depth_drop = 0; });
    with("fall every 3 levels", [](SamplingConfig& c) {
        c.sample_depth_fall = 3;
        c.resolution_fall = 3;
    });
    const auto add_combo = [&](int s, int w, int fall, double e, int point_depth) {
        with("S " + std::to_string(s) + ", W " + std::to_string(w) + ", fall " +
                 std::to_string(fall) + ", E " + std::to_string(e).substr(0, 4) + ", points from " +
                 std::to_string(point_depth),
             [=](SamplingConfig& c) {
                 c.sample_depth = s;
                 c.resolution = w;
                 c.sample_depth_fall = c.resolution_fall = fall;
                 c.error_threshold = e;
                 c.point_depth = point_depth;
             });
    };
    for (const int s : {2, 3}) {
        for (const int w : {64, 128}) {
            for (const int fall : {6, 12}) add_combo(s, w, fall, 0.1, 12);
        }
    }
    add_combo(3, 128, 12, 0.05, 12);
    add_combo(3, 128, 12, 0.2, 12);
    add_combo(4, 64, 12, 0.1, 12);
    std::printf("%-50s %12s %12s %10s %10s %12s\n", "config", "mean FE %", "max FE %", "seconds",
                "renders", "candidates");
    for (const Row& row : rows) {
        const Measurement m = measure(row.config, 40, 2000, 502);
        double worst = 0.0;
        for (const double s : m.shares) worst = std::max(worst, s);
        std::printf("%-50s %12.4f %12.4f %10.2f %10zu %12.1f\n", row.name.c_str(), 100 * m.mean(),
                    100 * worst, m.seconds, m.renders,
                    double(m.candidates) / double(m.shares.size()));
    }
}

}  // namespace
}  // namespace rc5d::visibility
