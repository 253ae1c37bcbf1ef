// Shared by the benchmark programs: where the scenes are, and a reporter
// that prints, after the usual table, each case's figure for every
// implementation as a ratio against the baseline measured in the same run.
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace rc5d::bench {

inline std::filesystem::path scenes_dir() {
    if (const char* env = std::getenv("RC5D_SCENES_DIR"); env != nullptr && *env != '\0')
        return env;
    return RC5D_SCENES_DIR;
}

inline std::optional<std::filesystem::path> shared_scene(const std::string& file) {
    const std::filesystem::path path = scenes_dir() / file;
    if (!std::filesystem::exists(path)) return std::nullopt;
    return path;
}

// Benchmarks are named "IMPLEMENTATION/CASE..."; for every case the
// reporter prints `counter` for each implementation and its ratio to
// `baseline`'s.
// RC5D_BENCH_ITERATIONS=n: the cases that take it run exactly n iterations
// (in their fixed cycle), so that an instruction count (callgrind) is the
// same from run to run; Google Benchmark 1.7 has no such flag. 0 when unset.
inline benchmark::IterationCount fixed_iterations_from_env() {
    const char* text = std::getenv("RC5D_BENCH_ITERATIONS");
    return text != nullptr ? std::atoll(text) : 0;
}

class RatioReporter : public benchmark::ConsoleReporter {
public:
    RatioReporter(std::string counter, std::string baseline)
        : counter_(std::move(counter)), baseline_(std::move(baseline)) {}

    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& run : runs) {
            // With --benchmark_repetitions, the median of the repetitions
            // stands for the case (randomly interleaved ones, with
            // --benchmark_enable_random_interleaving, are what keeps a
            // shared machine's slow spells out of the ratios).
            const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
            if (run.error_occurred || !(run.run_type == Run::RT_Iteration || median)) continue;
            const auto it = run.counters.find(counter_);
            if (it == run.counters.end()) continue;
            const std::string name = run.run_name.str();
            const std::size_t slash = name.find('/');
            if (slash == std::string::npos) continue;
            std::string implementation = name.substr(0, slash);
            std::string key = name.substr(slash + 1);
            if (const std::size_t extra = key.find("/real_time"); extra != std::string::npos)
                key.erase(extra);
            if (!figures_.count(key)) order_.push_back(key);
            if (median) {
                medians_.insert(key + "\n" + implementation);
            } else if (medians_.count(key + "\n" + implementation) != 0) {
                continue;
            }
            figures_[key][implementation] = it->second.value;
            if (std::find(implementations_.begin(), implementations_.end(), implementation) ==
                implementations_.end())
                implementations_.push_back(implementation);
        }
    }

    void Finalize() override {
        ConsoleReporter::Finalize();
        if (order_.empty()) return;
        std::printf("\n%s, and the ratio of each to %s in this run:\n", counter_.c_str(),
                    baseline_.c_str());
        std::printf("%-36s", "case");
        for (const std::string& impl : implementations_) std::printf(" %14s", impl.c_str());
        for (const std::string& impl : implementations_) {
            if (impl != baseline_) std::printf(" %10s", (impl + "/" + baseline_).c_str());
        }
        std::printf("\n");
        for (const std::string& key : order_) {
            const auto& row = figures_[key];
            std::printf("%-36s", key.c_str());
            for (const std::string& impl : implementations_) {
                const auto f = row.find(impl);
                if (f == row.end()) {
                    std::printf(" %14s", "-");
                } else {
                    std::printf(" %14.4g", f->second);
                }
            }
            const auto base = row.find(baseline_);
            for (const std::string& impl : implementations_) {
                if (impl == baseline_) continue;
                const auto f = row.find(impl);
                if (f == row.end() || base == row.end() || base->second == 0.0) {
                    std::printf(" %10s", "-");
                } else {
                    std::printf(" %10.3f", f->second / base->second);
                }
            }
            std::printf("\n");
        }
    }

private:
    std::string counter_;
    std::string baseline_;
    std::vector<std::string> order_;
    std::vector<std::string> implementations_;
    std::map<std::string, std::map<std::string, double>> figures_;
    std::set<std::string> medians_;  // "case\nimplementation" with a median
};

}  // namespace rc5d::bench
