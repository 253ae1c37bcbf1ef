// rc5d-cpu render: a picture of a scene from one viewpoint, by any of the
// ray shooters (naive, the BVH, the 5D tree of a .rc5d file) or by the
// item-buffer rasteriser.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "app/cli.h"
#include "common/error.h"
#include "common/file_io.h"
#include "kdtree5d/shoot.h"
#include "raster/renderer.h"
#include "raster/soft_renderer.h"
#include "raster/view.h"
#include "scene/camera.h"
#include "scene/obj.h"
#include "scene/views.h"
#include "tracer/accelerator.h"
#include "tracer/render.h"

namespace rc5d::app {

namespace {

struct RenderOptions {
    std::string scene;
    std::string accel = "bvh";
    std::string backend = "soft";
    std::string gl_depth = "32f";
    std::string vis;
    std::string views;
    int view_index = 0;
    std::string eye, dir, up;
    double fovy = 60.0;
    std::string size = "640x480";
    std::string mode = "shade";
    std::string output;
    std::string ids_out;
    bool info = false;
    int threads = 0;
};

scene::Viewpoint choose_viewpoint(const RenderOptions& o, CLI::App& command) {
    const bool by_file = command.count("--views") > 0;
    const bool by_hand = command.count("--eye") > 0;
    if (by_file == by_hand) {
        throw_bad_input("render", "give either --views FILE [--view K] or --eye, --dir and --up");
    }
    if (by_hand) {
        if (command.count("--dir") == 0 || command.count("--up") == 0) {
            throw_bad_input("--eye", "needs --dir and --up as well");
        }
        scene::Viewpoint view;
        view.position = parse_vec3(o.eye, "--eye");
        view.direction = parse_vec3(o.dir, "--dir");
        view.up = parse_vec3(o.up, "--up");
        view.fovy_degrees = o.fovy;
        if (std::string problem = scene::viewpoint_problem(view); !problem.empty()) {
            throw_bad_input("--eye/--dir/--up/--fovy", problem);
        }
        return view;
    }
    const std::vector<scene::Viewpoint> views = scene::load_views(o.views);
    if (o.view_index < 0 || static_cast<std::size_t>(o.view_index) >= views.size()) {
        throw_bad_input("--view", "there is no view " + std::to_string(o.view_index) + " in " +
                                      o.views + " (it has " + std::to_string(views.size()) +
                                      ", numbered from 0)");
    }
    return views[static_cast<std::size_t>(o.view_index)];
}

// The rasteriser's view of the camera's picture: depth from close to the eye
// to past the farthest corner of the scene.
raster::View camera_view_of_scene(const scene::PinholeCamera& camera, const scene::Scene& scene) {
    double far = 0.0;
    const Aabb& b = scene.bounds();
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 p(corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                           corner & 4 ? b.hi.z : b.lo.z);
        far = std::max(far, glm::dot(p - camera.eye(), camera.forward()));
    }
    far = std::max(far * 1.01, 1e-30);
    return raster::camera_view(camera, far * 1e-5, far);
}

int run_render(const RenderOptions& o, CLI::App& command) {
    std::optional<tbb::global_control> threads;
    if (o.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(o.threads));
    }
    // Everything that can be checked cheaply is checked before the work.
    const bool use_raster = o.accel == "raster";
    // The rasteriser's viewport has a smaller limit than the rays' image.
    const auto [width, height] = use_raster
                                     ? parse_size(o.size, "--size", raster::kMaxViewportSize,
                                                  "640x480", "with --accel raster")
                                     : parse_size(o.size, "--size", kMaxImageSide, "640x480");
    if (command.count("--fovy") > 0 && command.count("--eye") == 0) {
        throw_bad_input("--fovy", "applies to --eye only; a views file has its own");
    }
    if (use_raster && o.mode == "cost") {
        throw_bad_input("--mode cost",
                        "counts triangle tests of rays: use --accel naive, bvh or 5d");
    }
    if ((o.accel == "5d") != (command.count("--vis") > 0)) {
        throw_bad_input(o.accel == "5d" ? "--accel 5d" : "--vis",
                        o.accel == "5d" ? "needs --vis FILE.rc5d (rc5d-cpu build makes one)"
                                        : "applies to --accel 5d only");
    }
    if (!use_raster && command.count("--backend") > 0) {
        throw_bad_input("--backend", "applies to --accel raster only");
    }
    if (command.count("--gl-depth") > 0 && (!use_raster || o.backend == "soft")) {
        throw_bad_input("--gl-depth", "applies to --accel raster --backend egl|osmesa only");
    }
    // Before the scene is loaded: an unknown or missing backend fails fast.
    std::unique_ptr<raster::Renderer> renderer;
    if (use_raster) {
        renderer =
            raster::make_renderer(o.backend, {.gl_depth = raster::parse_gl_depth(o.gl_depth)});
    }
    const scene::Viewpoint view = choose_viewpoint(o, command);
    check_output_path(o.output);
    if (!o.ids_out.empty()) check_output_path(o.ids_out);
    // An output over an input, or both outputs on one file, loses data.
    const NamedPath outputs[] = {{"-o", o.output}, {"--ids-out", o.ids_out}};
    const NamedPath inputs[] = {
        {"the scene", o.scene}, {"the views", o.views}, {"the visibility file", o.vis}};
    check_distinct_files(outputs, inputs);

    const auto load_start = std::chrono::steady_clock::now();
    const scene::Scene scene = scene::load_obj(o.scene);
    const auto build_start = std::chrono::steady_clock::now();
    std::unique_ptr<tracer::Accelerator> accelerator;
    std::optional<raster::ItemSet> items;
    if (use_raster) {
        items.emplace(scene);
    } else if (o.accel == "5d") {
        accelerator =
            std::make_unique<kdtree5d::VisibilityTree>(kdtree5d::VisibilityTree::load(scene, o.vis));
    } else if (o.accel == "naive") {
        accelerator = std::make_unique<tracer::NaiveAccelerator>(scene);
    } else {
        accelerator = std::make_unique<tracer::BvhAccelerator>(scene);
    }
    const auto trace_start = std::chrono::steady_clock::now();
    const scene::PinholeCamera camera(view, width, height);
    tracer::PrimaryImage primary;
    if (use_raster) {
        raster::ItemBuffer buffer;
        renderer->render(*items, camera_view_of_scene(camera, scene), buffer);
        primary.width = width;
        primary.height = height;
        primary.ids = std::move(buffer.ids);
    } else {
        Progress progress("render: rows");
        primary = tracer::trace_primary(
            *accelerator, camera,
            [&](std::size_t done, std::size_t total) { progress.update(done, total); });
    }
    const auto trace_end = std::chrono::steady_clock::now();
    auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

    if (o.info) {
        std::printf("scene: %s\n", scene.source().c_str());
        std::printf("  triangles: %u (%u degenerate)\n", scene.triangle_count(),
                    scene.degenerate_count());
        std::printf("  vertices: %zu\n", scene.positions().size());
        const Aabb& b = scene.bounds();
        std::printf("  bounds: (%g, %g, %g) .. (%g, %g, %g)\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x,
                    b.hi.y, b.hi.z);
        std::printf("  hash: %s\n", scene::hash_hex(scene.hash()).c_str());
        std::printf("  load: %.3f s\n", seconds(load_start, build_start));
        if (const auto* bvh = dynamic_cast<const tracer::BvhAccelerator*>(accelerator.get())) {
            std::printf("bvh: %zu nodes, %zu leaves, depth %d, %.1f MiB, built in %.3f s\n",
                        bvh->bvh().node_count(), bvh->bvh().leaf_count(), bvh->bvh().depth(),
                        double(bvh->bvh().memory_bytes()) / (1 << 20),
                        seconds(build_start, trace_start));
        }
        if (const auto* vt = dynamic_cast<const kdtree5d::VisibilityTree*>(accelerator.get())) {
            std::printf("5d: %s, %zu nodes, %zu lists, %zu leaf blocks (%zu with a BVH), %.1f MiB, "
                        "loaded in %.3f s\n",
                        o.vis.c_str(), vt->tree().nodes.size(), vt->tree().lists.size(),
                        vt->block_count(), vt->bvh_block_count(),
                        double(vt->memory_bytes()) / (1 << 20), seconds(build_start, trace_start));
        }
        if (use_raster) {
            std::printf("raster: %s, %d x %d in %.3f s\n", renderer->name().data(), width, height,
                        seconds(trace_start, trace_end));
            if (o.backend != "soft") std::printf("  %s\n", renderer->description().c_str());
            if (const auto* soft = dynamic_cast<const raster::SoftRenderer*>(renderer.get())) {
                const raster::SoftStats& st = soft->last_stats();
                std::printf(
                    "  triangles: %zu, batches culled %zu, batches between pixel centres %zu, "
                    "batches wholly inside %zu, one-pixel %zu, set up %zu, clipped %zu, hidden "
                    "%zu, hidden blocks %zu\n",
                    st.triangles, st.culled_batches, st.empty_batches, st.inside_batches,
                    st.one_pixel, st.set_up, st.clipped, st.hidden, st.hidden_blocks);
            }
        } else {
            std::uint64_t tests = 0;
            for (std::uint32_t t : primary.tests) tests += t;
            const double rays = double(primary.ids.size());
            std::printf(
                "trace: %d x %d rays in %.3f s (%.2f Mrays/s), %.1f triangle tests per "
                "ray\n",
                width, height, seconds(trace_start, trace_end),
                rays / seconds(trace_start, trace_end) * 1e-6, double(tests) / rays);
        }
    }

    tracer::Image image;
    if (o.mode == "shade") {
        image = tracer::shade_image(scene, camera, primary.ids);
    } else if (o.mode == "ids") {
        image = tracer::ids_image(width, height, primary.ids);
    } else {
        std::uint32_t max_tests = 0;
        std::uint64_t sum = 0;
        for (std::uint32_t t : primary.tests) {
            max_tests = std::max(max_tests, t);
            sum += t;
        }
        image = tracer::cost_image(width, height, primary.tests, max_tests);
        std::printf(
            "cost: triangle tests per pixel, colour scale 0 (dark) .. %u (bright), "
            "mean %.1f\n",
            max_tests, double(sum) / double(primary.tests.size()));
    }
    // Both outputs or neither (the ids little-endian uint32, the machine's
    // order: scene.cpp asserts it).
    const std::vector<std::byte> png = tracer::encode_png(image);
    std::vector<OutputFile> files = {{o.output, png}};
    if (!o.ids_out.empty()) files.push_back({o.ids_out, std::as_bytes(std::span(primary.ids))});
    write_files_atomic(files);
    return 0;
}

}  // namespace

Subcommand add_render_command(CLI::App& app) {
    auto options = std::make_shared<RenderOptions>();
    CLI::App* c = app.add_subcommand("render", "Render a scene from one viewpoint to a PNG");
    c->add_option("scene", options->scene,
                  "Scene (Wavefront OBJ, at most " + std::to_string(kMaxInputBytes >> 30) +
                      " GiB; only vertex positions are used)")
        ->required();
    c->add_option("--accel", options->accel,
                  "naive (every triangle for every ray), bvh, 5d (the 5D tree of --vis), or "
                  "raster (the item-buffer rasteriser, see --backend)")
        ->check(one_of({"naive", "bvh", "5d", "raster"}))
        ->capture_default_str();
    add_backend_options(*c, options->backend, options->gl_depth, "Rasteriser for --accel raster");
    c->add_option("--vis", options->vis,
                  "The 5D visibility file of the scene for --accel 5d (rc5d-cpu build)");
    c->add_option("--views", options->views, "Views file (px py pz dx dy dz ux uy uz fovy a line)");
    c->add_option("--view", options->view_index, "Which view of the file, from 0")
        ->transform(decimal_in(0, std::numeric_limits<int>::max()))
        ->capture_default_str();
    c->add_option("--eye", options->eye, "Eye position x,y,z (instead of --views)");
    c->add_option("--dir", options->dir, "View direction x,y,z");
    c->add_option("--up", options->up, "Up vector x,y,z");
    c->add_option("--fovy", options->fovy,
                  "Vertical field of view in degrees, with --eye (between 0 and 180)")
        ->transform(finite_number())
        ->capture_default_str();
    c->add_option("--size", options->size,
                  "Image size WIDTHxHEIGHT, each side 1.." + std::to_string(kMaxImageSide) +
                      " (1.." + std::to_string(raster::kMaxViewportSize) + " with --accel raster)")
        ->capture_default_str();
    c->add_option("--mode", options->mode,
                  "shade: headlight Lambert; ids: a colour per triangle; cost: heat map of "
                  "triangle tests per pixel")
        ->check(one_of({"shade", "ids", "cost"}))
        ->capture_default_str();
    c->add_option("-o,--output", options->output,
                  "Output PNG (a symbolic link's target is replaced; a device or FIFO is "
                  "written in place)")
        ->required();
    c->add_option("--ids-out", options->ids_out,
                  "Also write the item image: W*H little-endian uint32, rows top to bottom, "
                  "0xFFFFFFFF where the ray missed");
    c->add_flag("--info", options->info, "Print the scene (with its hash), the BVH and timings");
    c->add_option("--threads", options->threads, "Worker threads, 1..1024 (default: all cores)")
        ->transform(decimal_in(1, 1024));
    return {c, [options, c] { return run_render(*options, *c); }};
}

}  // namespace rc5d::app
