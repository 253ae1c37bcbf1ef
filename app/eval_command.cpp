// rc5d-cpu eval: 5D ray shooting with a .rc5d file held against the exact
// reference (the paper's section 4, Tables 3 and 4; eval/evaluate.h).
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli.h"
#include "common/error.h"
#include "common/file_io.h"
#include "eval/evaluate.h"
#include "eval/report.h"
#include "kdtree5d/shoot.h"
#include "scene/obj.h"
#include "scene/views.h"
#include "tracer/bvh.h"

#if defined(RC5D_HAVE_EMBREE)
#include "eval/embree_scene.h"
#endif

namespace rc5d::app {

namespace {

struct EvalOptions {
    std::string scene;
    std::string vis;
    std::string views;
    std::string size = "256x256";
    std::string rays = "primary";
    std::string report;
    std::string diff_dir;
    std::uint64_t seed = 1;
    bool no_timing = false;
    int threads = 0;
};

int run_eval(const EvalOptions& o) {
    std::optional<tbb::global_control> threads;
    if (o.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(o.threads));
    }
    eval::EvalConfig config;
    config.rays = eval::parse_ray_kind(o.rays, "--rays");
    std::tie(config.width, config.height) = parse_size(o.size, "--size", kMaxImageSide, "256x256");
    config.seed = o.seed;
    config.measure_speed = !o.no_timing;
    if (!o.diff_dir.empty() && config.rays == eval::RayKind::kRandom) {
        throw_bad_input("--diff-dir", "random rays come from no view: there is no picture to mark");
    }
    if (!o.report.empty()) check_output_path(o.report);
    if (!o.diff_dir.empty()) {
        std::error_code ec;
        if (std::filesystem::exists(o.diff_dir, ec) && !std::filesystem::is_directory(o.diff_dir)) {
            throw_bad_input("--diff-dir", o.diff_dir + " exists and is not a folder");
        }
    }
    {
        const NamedPath outputs[] = {{"--report", o.report}};
        const NamedPath inputs[] = {
            {"the scene", o.scene}, {"the visibility file", o.vis}, {"the views", o.views}};
        check_distinct_files(outputs, inputs);
    }

    // Inputs first, each named in its own error.
    const std::vector<scene::Viewpoint> views = scene::load_views(o.views);
    const scene::Scene scene = scene::load_obj(o.scene);
    const kdtree5d::VisibilityTree tree = kdtree5d::VisibilityTree::load(scene, o.vis);
    const tracer::Bvh bvh(scene);
#if defined(RC5D_HAVE_EMBREE)
    // The competitor on the same rays (not an answer eval checks: Embree
    // is neither watertight nor of our tie rule).
    std::optional<eval::EmbreeScene> embree;
    if (config.measure_speed) {
        embree.emplace(scene, std::span<const std::uint32_t>{}, "");
        config.embree = [&embree](const Ray& ray) { return embree->closest(ray); };
    }
#endif

    Progress progress("eval: " + o.rays + " rays, views");
    std::vector<eval::GroupAnswers> answers;
    const eval::EvalResult result = eval::evaluate(
        scene, bvh, tree, views, config,
        [&](std::size_t done, std::size_t total) { progress.update(done, total); },
        o.diff_dir.empty() ? nullptr : &answers);

    const std::string report = eval::eval_json(result).dump(2) + "\n";
    std::vector<std::vector<std::byte>> pictures;
    std::vector<OutputFile> files;
    if (!o.report.empty()) files.push_back({o.report, std::as_bytes(std::span(report))});
    if (!o.diff_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(o.diff_dir, ec);
        if (ec) throw_bad_input("--diff-dir", o.diff_dir + ": " + ec.message());
        pictures.reserve(answers.size());
        for (std::size_t v = 0; v < answers.size(); ++v) {
            pictures.push_back(tracer::encode_png(eval::difference_picture(
                scene, views[v], config.width, config.height, answers[v], config.rays)));
        }
        for (std::size_t v = 0; v < pictures.size(); ++v) {
            files.push_back({std::filesystem::path(o.diff_dir) / ("view-" + std::to_string(v) + ".png"),
                             pictures[v]});
        }
    }
    write_files_atomic(files);

    std::printf("%s: %s against the exact reference (BVH), %s\n\n", o.vis.c_str(),
                scene.source().c_str(), o.views.c_str());
    std::fputs(eval::eval_markdown(result).c_str(), stdout);
    if (!o.diff_dir.empty()) {
        std::printf("\nwrote %zu pictures to %s (reference left, 5D right, wrong in magenta)\n",
                    pictures.size(), o.diff_dir.c_str());
    }
    return 0;
}

}  // namespace

Subcommand add_eval_command(CLI::App& app) {
    auto options = std::make_shared<EvalOptions>();
    CLI::App* c = app.add_subcommand(
        "eval",
        "Shoot rays with a .rc5d file and hold them against the exact reference: error over "
        "views (the paper's Table 3), tests per ray and rays per second (Table 4)");
    c->add_option("scene", options->scene, "Scene (Wavefront OBJ) the file was built for")
        ->required();
    c->add_option("vis", options->vis, "The scene's .rc5d file (rc5d-cpu build)")->required();
    c->add_option("--views", options->views, "Views file (px py pz dx dy dz ux uy uz fovy a line)")
        ->required();
    c->add_option("--size", options->size,
                  "Picture of each view WIDTHxHEIGHT (random rays: that many per batch, a batch "
                  "per view)")
        ->capture_default_str();
    c->add_option("--rays", options->rays,
                  "primary: every pixel of every view; diffuse: one cosine-weighted bounce from "
                  "each primary hit; random: origins in the scene's box, directions uniform")
        ->check(one_of({"primary", "diffuse", "random"}))
        ->capture_default_str();
    c->add_option("--report", options->report,
                  "Also write the figures as JSON (rays, views, rays_total, error, tests_per_ray, "
                  "speedup_vs_naive, rays_per_second)");
    c->add_option("--diff-dir", options->diff_dir,
                  "Write view-K.png for each view: the reference's picture beside 5D's with the "
                  "wrong pixels in magenta (made when missing)");
    c->add_option("--seed", options->seed, "Seed of the diffuse bounces and the random rays")
        ->transform(decimal_in(0, std::numeric_limits<std::uint64_t>::max()))
        ->capture_default_str();
    c->add_flag("--no-timing", options->no_timing,
                "Leave out the rays-per-second measurement (its figures read 0)");
    c->add_option("--threads", options->threads, "Worker threads, 1..1024 (default: all cores)")
        ->transform(decimal_in(1, 1024));
    return {c, [options] { return run_eval(*options); }};
}

}  // namespace rc5d::app
