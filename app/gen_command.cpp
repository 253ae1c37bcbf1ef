// rc5d-cpu gen rooms: the project's own test scene, with its views.
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

#include "app/cli.h"
#include "common/error.h"
#include "common/file_io.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "scene/views.h"

namespace rc5d::app {

namespace {

struct GenOptions {
    std::string rooms = "4x4";
    std::uint64_t seed = 1;
    int detail = 2;
    std::string output;
};

int run_gen_rooms(const GenOptions& o) {
    const auto [nx, ny] = parse_size(o.rooms, "--rooms", scene::kMaxRoomsPerSide, "4x4");
    std::filesystem::path obj_path(o.output);
    if (obj_path.extension() != ".obj") {
        throw_bad_input("-o",
                        "the scene file name must end in .obj (the views go beside it, "
                        "as .views), not " +
                            obj_path.string());
    }
    std::filesystem::path views_path = obj_path;
    views_path.replace_extension(".views");
    check_output_path(obj_path);
    check_output_path(views_path);
    // A views name that is a link to the scene's would lose one of them.
    const NamedPath outputs[] = {{"-o", obj_path}, {"the views file", views_path}};
    check_distinct_files(outputs, {});

    scene::RoomsConfig config;
    config.rooms_x = nx;
    config.rooms_y = ny;
    config.seed = o.seed;
    config.detail = o.detail;
    const scene::RoomsScene rooms = scene::generate_rooms(config);

    const std::string header = "rc5d-cpu gen rooms --rooms " + std::to_string(nx) + "x" +
                               std::to_string(ny) + " --seed " + std::to_string(o.seed) +
                               " --detail " + std::to_string(o.detail) +
                               "\nmetres, Z up; one triangle a face, ids in file order";
    // Both files or neither.
    const std::string views =
        scene::format_views(rooms.views, header + "\npx py pz dx dy dz ux uy uz fovy");
    const std::string obj = scene::format_obj(rooms.scene, header);
    const OutputFile files[] = {{views_path, std::as_bytes(std::span(views))},
                                {obj_path, std::as_bytes(std::span(obj))}};
    write_files_atomic(files);
    std::printf("rooms: %u triangles, %zu vertices, %zu views, hash %s\n",
                rooms.scene.triangle_count(), rooms.scene.positions().size(), rooms.views.size(),
                scene::hash_hex(rooms.scene.hash()).c_str());
    std::printf("wrote %s and %s\n", obj_path.c_str(), views_path.c_str());
    return 0;
}

}  // namespace

Subcommand add_gen_command(CLI::App& app) {
    auto options = std::make_shared<GenOptions>();
    CLI::App* gen = app.add_subcommand("gen", "Generate a test scene (OBJ plus a views file)");
    gen->require_subcommand(1);
    CLI::App* rooms = gen->add_subcommand(
        "rooms",
        "A grid of furnished rooms joined by doorways: heavily occluded, like the "
        "paper's roomsbig");
    rooms
        ->add_option(
            "--rooms", options->rooms,
            "Rooms along X and Y, NxM (1.." + std::to_string(scene::kMaxRoomsPerSide) + " each)")
        ->capture_default_str();
    rooms->add_option("--seed", options->seed, "Seed of doorways, furniture and views")
        ->transform(decimal_in(0, std::numeric_limits<std::uint64_t>::max()))
        ->capture_default_str();
    rooms
        ->add_option("--detail", options->detail,
                     "Tessellation of curved objects, " + std::to_string(scene::kMinDetail) +
                         " (coarse) .. " + std::to_string(scene::kMaxDetail) + " (fine)")
        ->transform(decimal_in(scene::kMinDetail, scene::kMaxDetail))
        ->capture_default_str();
    rooms
        ->add_option("-o,--output", options->output,
                     "Output scene SCENE.obj (SCENE.views is written beside it)")
        ->required();
    return {gen, [options] { return run_gen_rooms(*options); }};
}

}  // namespace rc5d::app
