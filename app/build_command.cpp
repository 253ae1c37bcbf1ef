// rc5d-cpu build: the 5D ray-space tree of a scene (paper section 3), written
// as a .rc5d file, with an optional JSON report (DESIGN.md, Reports).
//
// SIGINT and SIGTERM during the build set the flag BuildConfig::cancel
// points to; the build stops before its next cell and the process then ends
// by that signal. While the outputs are written the handlers are back at
// their default actions, so that write_files_atomic's own cleanup (which
// removes its temporaries and re-raises) takes over: no file and no
// temporary is left either way.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "app/sampling_options.h"
#include "app/tree_report.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/ray_space.h"
#include "kdtree5d/build.h"
#include "kdtree5d/file.h"
#include "scene/obj.h"

namespace rc5d::app {

namespace {

struct BuildOptions {
    std::string scene;
    std::string output;
    std::string report;
    std::string strategy = "size";
    kdtree5d::BuildConfig config;
    std::string gl_depth = "32f";
    bool no_balance = false;
    bool quiet = false;
};

// Signals ------------------------------------------------------------------------

std::atomic<bool> g_cancel{false};
volatile std::sig_atomic_t g_stop_signal = 0;
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void request_stop(int signal) {
    g_stop_signal = signal;
    g_cancel.store(true);
}

constexpr int kStopSignals[] = {SIGINT, SIGTERM};

// Installs request_stop for the stop signals at their default action (an
// ignored one, as under nohup, stays ignored) while it lives.
class StopHandlers {
public:
    StopHandlers() {
        for (std::size_t k = 0; k < std::size(kStopSignals); ++k) {
            struct sigaction old {};
            if (::sigaction(kStopSignals[k], nullptr, &old) != 0) continue;
            if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
            struct sigaction action {};
            action.sa_handler = request_stop;
            sigemptyset(&action.sa_mask);
            if (::sigaction(kStopSignals[k], &action, nullptr) == 0) installed_[k] = true;
        }
    }
    ~StopHandlers() { restore(); }
    // Back to the default actions.
    void restore() {
        for (std::size_t k = 0; k < std::size(kStopSignals); ++k) {
            if (!installed_[k]) continue;
            ::signal(kStopSignals[k], SIG_DFL);
            installed_[k] = false;
        }
    }
    StopHandlers(const StopHandlers&) = delete;
    StopHandlers& operator=(const StopHandlers&) = delete;

private:
    bool installed_[std::size(kStopSignals)] = {};
};

// After restore(): a stop signal that came ends the process by it.
void end_if_stopped() {
    const int signal = g_stop_signal;
    if (signal == 0) return;
    std::fflush(stdout);
    ::signal(signal, SIG_DFL);
    ::raise(signal);
}

// Progress -----------------------------------------------------------------------

// "build: 1234 cells done, 56 queued, 567 leaves; candidates ...; 12 s,
// 8% of ray space, ~140 s left (estimate)" on a terminal, a few times a
// second. The time left is an estimate: the share of ray space the decided
// leaves cover (BuildProgress::done_share) taken to cost from here on what
// it cost so far. It errs where the rest of the tree is deeper or shallower
// than the part done (a build goes depth first, so the part done is a few
// whole subtrees and the estimate settles once the first of them is done);
// how many cells are still to come is not known ahead, the queue grows as
// cells split.
class BuildProgressLine {
public:
    explicit BuildProgressLine(bool enabled)
        : enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
    ~BuildProgressLine() {
        if (drawn_) std::fprintf(stderr, "\r\033[K");
    }
    // BuildConfig::progress calls it one call at a time.
    void update(const kdtree5d::BuildProgress& p) {
        if (!enabled_) return;
        largest_ = std::max(largest_, p.set_size);
        const auto now = std::chrono::steady_clock::now();
        if (now - start_ < std::chrono::seconds(1)) return;
        if (drawn_ && now - last_ < std::chrono::milliseconds(200)) return;
        last_ = now;
        drawn_ = true;
        const double elapsed = std::chrono::duration<double>(now - start_).count();
        char left[64] = "time left unknown yet";
        if (p.done_share > 0.0) {
            std::snprintf(left, sizeof left, "%.0f%% of ray space, ~%.0f s left (estimate)",
                          100.0 * p.done_share, elapsed * (1.0 - p.done_share) / p.done_share);
        }
        std::fprintf(stderr,
                     "\r\033[Kbuild: %zu cells done, %zu queued, %zu leaves; candidates %zu "
                     "(largest %zu); %zu samples rendered; %.0f s, %s",
                     p.cells, p.queued, p.leaves, p.set_size, largest_, p.samples_rendered,
                     elapsed, left);
        std::fflush(stderr);
    }

private:
    bool enabled_;
    std::chrono::steady_clock::time_point start_, last_;
    bool drawn_ = false;
    std::size_t largest_ = 0;
};

// The command --------------------------------------------------------------------

kdtree5d::Strategy parse_strategy(const std::string& name) {
    if (name == "naive") return kdtree5d::Strategy::kNaive;
    if (name == "separation") return kdtree5d::Strategy::kSeparation;
    return kdtree5d::Strategy::kSize;
}

void check_output(const std::string& path, const char* option) {
    try {
        check_output_path(path);
    } catch (const Error& e) {
        if (e.kind() != ErrorKind::kBadInput) throw;
        throw_bad_input(option, e.what());
    }
}

// The process's peak resident set so far (getrusage: ru_maxrss is in KiB
// on Linux), the scene, the tree and the samples together.
std::size_t peak_rss_bytes() {
    struct rusage usage {};
    if (::getrusage(RUSAGE_SELF, &usage) != 0) return 0;
    return std::size_t(usage.ru_maxrss) * 1024;
}

nlohmann::ordered_json report_json(const BuildOptions& o, const kdtree5d::Tree5D& tree,
                                   std::size_t file_bytes, const kdtree5d::BuildStats& s) {
    nlohmann::ordered_json j = tree_json(tree, file_bytes);
    j["parameters"]["threads"] = o.config.threads;
    j["scene"] = o.scene;
    j["output"] = o.output;
    j["seconds"] = s.seconds;
    j["samples_rendered"] = s.samples_rendered;
    j["peak_bytes"] = s.peak_bytes;
    j["peak_rss_bytes"] = peak_rss_bytes();
    j["cells_computed"] = s.cells;
    j["estimate_sets"] = s.estimate_sets;
    const visibility::SampleCacheStats& c = s.cache;
    j["cache"] = {{"requests", c.requests},
                  {"hits_within_branch", c.hits_within_branch},
                  {"hits_across_branches", c.hits_across_branches},
                  {"renders", c.renders},
                  {"rule_misses", c.rule_misses},
                  {"duplicate_renders", c.duplicate_renders},
                  {"angular_refusals", c.angular_refusals},
                  {"spatial_refusals", c.spatial_refusals},
                  {"peak_bytes", c.peak_bytes}};
    j["balancing"] = {{"splits_removed", s.splits_removed},
                      {"depth_before", {{"avg", s.depth_before.avg}, {"max", s.depth_before.max}}},
                      {"depth_after", {{"avg", s.depth_after.avg}, {"max", s.depth_after.max}}}};
    nlohmann::ordered_json depths = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < s.by_depth.size(); ++k) {
        const kdtree5d::DepthCounts& d = s.by_depth[k];
        depths.push_back({{"depth", k},
                          {"cells", d.cells},
                          {"leaves", d.leaves},
                          {"point_samples", {{"taken", d.point_samples_taken},
                                             {"reused", d.point_samples_reused}}},
                          {"area_samples", {{"taken", d.area_samples_taken},
                                            {"reused", d.area_samples_reused}}},
                          {"candidates", d.candidates},
                          {"render_set", d.render_set}});
    }
    j["depths"] = std::move(depths);
    return j;
}

int run_build(BuildOptions& o, CLI::App& command) {
    kdtree5d::BuildConfig& config = o.config;
    config.strategy = parse_strategy(o.strategy);
    config.balance = !o.no_balance;
    validate_sampling_options(config.sampling);
    if (config.max_depth > 5 * kMaxDyadicLevel) {
        throw_bad_input("--max-depth", "must be at most " + std::to_string(5 * kMaxDyadicLevel) +
                                           ", not " + std::to_string(config.max_depth));
    }
    if (command.count("--gl-depth") > 0 && config.backend == "soft") {
        throw_bad_input("--gl-depth", "applies to --backend egl|osmesa only");
    }
    if (command.count("--gl-depth") > 0 && o.gl_depth != "32f") {
        throw_bad_input("--gl-depth", "the build renders with 32f only, not " + o.gl_depth);
    }
    check_output(o.output, "-o");
    if (!o.report.empty()) check_output(o.report, "--report");
    {
        std::vector<NamedPath> outputs = {{"-o", o.output}};
        if (!o.report.empty()) outputs.push_back({"--report", o.report});
        const NamedPath inputs[] = {{"the scene", o.scene}};
        check_distinct_files(outputs, inputs);
    }

    StopHandlers handlers;
    BuildProgressLine line(!o.quiet && ::isatty(STDERR_FILENO) != 0);
    config.cancel = &g_cancel;
    config.progress = [&line](const kdtree5d::BuildProgress& p) { line.update(p); };

    kdtree5d::Tree5D tree;
    kdtree5d::BuildStats stats;
    try {
        const scene::Scene scene = scene::load_obj(o.scene);
        tree = kdtree5d::build_tree(scene, config, &stats);
    } catch (...) {
        handlers.restore();
        end_if_stopped();
        throw;
    }
    handlers.restore();
    end_if_stopped();

    const std::string bytes = kdtree5d::encode_rc5d(tree);
    std::string report;
    std::vector<OutputFile> files = {{o.output, std::as_bytes(std::span(bytes))}};
    if (!o.report.empty()) {
        report = report_json(o, tree, bytes.size(), stats).dump(2) + "\n";
        files.push_back({o.report, std::as_bytes(std::span(report))});
    }
    write_files_atomic(files);
    if (!o.quiet) {
        std::printf("wrote %s: %zu bytes\n", o.output.c_str(), bytes.size());
        std::fputs(tree_text(tree, bytes.size()).c_str(), stdout);
        std::printf(
            "samples rendered: %zu, peak sample memory %zu bytes, peak process memory %zu "
            "bytes, %.3f s\n",
            stats.samples_rendered, stats.peak_bytes, peak_rss_bytes(), stats.seconds);
    }
    return 0;
}

}  // namespace

Subcommand add_build_command(CLI::App& app) {
    auto options = std::make_shared<BuildOptions>();
    kdtree5d::BuildConfig& config = options->config;
    CLI::App* c = app.add_subcommand(
        "build", "Build the 5D ray-space tree of a scene and write it as a .rc5d file");
    c->add_option("scene", options->scene,
                  "Scene (Wavefront OBJ, at most " + std::to_string(kMaxInputBytes >> 30) +
                      " GiB; only vertex positions are used)")
        ->required();
    c->add_option("-o,--output", options->output, "The .rc5d file to write")->required();
    c->add_option("--strategy", options->strategy,
                  "How cells split (paper 3.2.2): naive (each dimension in turn, to "
                  "--max-depth), size (until a list holds --max-candidates) or separation "
                  "(the split whose sampled children are smallest)")
        ->check(one_of({"naive", "size", "separation"}))
        ->capture_default_str();
    c->add_option("--max-candidates", config.max_candidates,
                  "Triangles a leaf's list may hold (size and separation)")
        ->transform(decimal_in(0, std::numeric_limits<std::uint32_t>::max()))
        ->capture_default_str();
    c->add_option(
         "--max-depth", config.max_depth,
         "The deepest cell, in splits from its root, 0.." + std::to_string(5 * kMaxDyadicLevel))
        ->transform(decimal_in(0, 5 * kMaxDyadicLevel))
        ->capture_default_str();
    add_sampling_options(*c, config.sampling);
    add_backend_options(*c, config.backend, options->gl_depth, "Renderer of the samples");
    // BuildConfig has no depth-buffer field: the GL backends render with 32f.
    c->get_option("--gl-depth")
        ->description(
            "Depth buffer of --backend egl|osmesa: 32f only (the build's GL samples use "
            "the reversed float buffer)");
    c->add_option("--threads", config.threads, "Threads to build with; 0: all the machine has")
        ->transform(decimal_in(0, 4096))
        ->capture_default_str();
    c->add_flag("--no-balance", options->no_balance,
                "Keep sibling leaves with equal lists (no merging after the build)");
    c->add_option("--report", options->report,
                  "Also write a JSON report (the info keys, seconds, samples_rendered, "
                  "peak_bytes (the sample cache's), peak_rss_bytes (the process's), cache and "
                  "balancing); written with the .rc5d, both or none");
    c->add_flag("--quiet", options->quiet, "No progress and no summary");
    return {c, [options, c] { return run_build(*options, *c); }};
}

}  // namespace rc5d::app
