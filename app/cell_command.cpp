// rc5d-cpu cell: the candidate set of one 5D cell given by hand (DESIGN.md,
// Candidate sets), with its statistics, and optionally a contact sheet of
// what its samples saw.
//
// A cell given by hand has no dyadic address within the 5D tree: its bounds
// need not be midpoints of the root's, so it is built as a root
// (Cell5D::root) whose bounds are then set, and its address stays at level
// 0. The sampler reads the address as the cell's depth and so samples it as
// a root: the schedule's depth 0 (the full --sample-depth and --resolution).
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "app/contact_sheet.h"
#include "app/sampling_options.h"
#include "common/check.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/text.h"
#include "raster/renderer.h"
#include "scene/obj.h"
#include "tracer/image.h"
#include "visibility/root_box.h"
#include "visibility/sampling.h"

namespace rc5d::app {

namespace {

struct CellOptions {
    std::string scene;
    std::string face;
    std::string box;
    std::string uv;
    std::string backend = "soft";
    std::string gl_depth = "32f";
    visibility::SamplingConfig sampling;
    std::string sheet;
    bool json = false;
};

constexpr const char* kFaceNames[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};

// "+X" .. "-Z" or "0" .. "5" (DESIGN.md, Conventions: f = 2 axis + (d[axis] < 0)).
std::optional<DirectionFace> parse_face(std::string_view text) {
    for (int f = 0; f < 6; ++f) {
        if (text == kFaceNames[f] || text == std::to_string(f)) return DirectionFace{f};
        // Lower case letters too: "+x".
        if (text.size() == 2 && text[0] == kFaceNames[f][0] &&
            text[1] == char(kFaceNames[f][1] - 'X' + 'x')) {
            return DirectionFace{f};
        }
    }
    return std::nullopt;
}

CLI::Validator face_check() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            if (parse_face(text)) return {};
            return "must be one of +X, -X, +Y, -Y, +Z, -Z or 0..5, not " + text::quote(text);
        },
        "");
}

std::string side_name(BoxSide side) {
    return std::string(side.high ? "+" : "-") + char('X' + side.axis);
}

// The shortest text that reads back as x: a bound in a message can be typed
// back exactly.
std::string number(double x) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, x).ptr;
    return std::string(text, end);
}

std::string short_number(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", x);
    return text;
}

std::string point_text(const glm::dvec3& p) {
    return "(" + number(p.x) + ", " + number(p.y) + ", " + number(p.z) + ")";
}

// The cell ----------------------------------------------------------------------

// The box and rectangle as given, before the scene is known.
struct CellBounds {
    glm::dvec3 lo, hi;
    double u0, u1, v0, v1;
};

CellBounds parse_bounds(const CellOptions& o) {
    CellBounds b{};
    const std::vector<double> box = parse_numbers(o.box, "--box", 6, "x0,y0,z0,x1,y1,z1");
    for (int k = 0; k < 3; ++k) {
        b.lo[k] = box[std::size_t(k)];
        b.hi[k] = box[std::size_t(k) + 3];
        if (!(b.lo[k] < b.hi[k])) {
            const char axis = char('x' + k);
            throw_bad_input("--box", std::string(b.lo[k] == b.hi[k] ? "has no extent along "
                                                                    : "is inverted along ") +
                                         axis + ": " + axis + "0 = " + number(b.lo[k]) +
                                         " must be below " + axis + "1 = " + number(b.hi[k]));
        }
    }
    const std::vector<double> uv = parse_numbers(o.uv, "--uv", 4, "u0,u1,v0,v1");
    b.u0 = uv[0];
    b.u1 = uv[1];
    b.v0 = uv[2];
    b.v1 = uv[3];
    for (const double x : uv) {
        if (x < -1.0 || x > 1.0) {
            throw_bad_input("--uv", "direction coordinates lie in [-1, 1], not " + number(x));
        }
    }
    if (!(b.u0 < b.u1)) {
        throw_bad_input("--uv", "u0 = " + number(b.u0) + " must be below u1 = " + number(b.u1));
    }
    if (!(b.v0 < b.v1)) {
        throw_bad_input("--uv", "v0 = " + number(b.v0) + " must be below v1 = " + number(b.v1));
    }
    return b;
}

// The sheet -----------------------------------------------------------------------

// A held sample's picture, rendered again through its view with the same
// renderer and items: the cell keeps tile lists, not pictures. Every sample
// of a cell given by hand is a fresh render (nothing is inherited), so its
// window is its whole render and the same view gives the same pixels.
template <typename Sample>
raster::ItemBuffer picture(const Sample& sample, raster::Renderer& renderer,
                           const raster::ItemSet& items) {
    const visibility::TileGrid& grid = sample.grid();
    RC5D_CHECK(grid.window().columns == grid.window().tiles_x &&
               grid.window().rows == grid.window().tiles_y);
    raster::ItemBuffer buffer;
    renderer.render(items, sample.view().view(grid.width(), grid.height()), buffer);
    // Kept no larger than the sheet draws it (nearest pixel), so that many
    // large samples do not all sit in memory at full size.
    const int side = SheetLayout{}.picture_side;
    if (buffer.width <= side && buffer.height <= side) return buffer;
    raster::ItemBuffer small;
    small.reset(std::min(buffer.width, side), std::min(buffer.height, side));
    for (int j = 0; j < small.height; ++j) {
        for (int i = 0; i < small.width; ++i) {
            small.ids[std::size_t(j) * std::size_t(small.width) + std::size_t(i)] =
                buffer.id_at(int(std::int64_t(i) * buffer.width / small.width),
                             int(std::int64_t(j) * buffer.height / small.height));
        }
    }
    return small;
}

// The largest quad-tree drawn as its grid of positions (2^S + 1 a side, S
// the sample depth); deeper ones are drawn in key order, kPackedColumns a row.
constexpr int kMaxGridSide = 9;
constexpr int kPackedColumns = 8;

// A group's columns and a tile's slot: its (i, j) in the side's quad-tree,
// j growing upwards, when the grid is small enough to draw whole.
int grid_side(int level) { return level < 4 ? (1 << level) + 1 : 0; }
int grid_columns(int level) {
    const int n = grid_side(level);
    return n > 0 && n <= kMaxGridSide ? n : kPackedColumns;
}
int grid_slot(const visibility::QuadKey& key) {
    const int n = grid_side(key.level);
    return n > 0 && n <= kMaxGridSide ? (n - 1 - key.j) * n + key.i : -1;
}

std::string key_text(const visibility::QuadKey& key) {
    const std::string n = std::to_string((1 << key.level) + 1);
    return "I,J " + std::to_string(key.i) + "," + std::to_string(key.j) + " OF " + n + "x" + n;
}

// Per exit side (in exit_sides() order) its point-samples and, beside them,
// its area-samples, each where its key puts it in the side's quad-tree; an
// origin on an edge of the box appears under each side whose quad-tree
// holds it.
std::vector<SheetGroup> sheet_groups(const visibility::CandidateSet& set, const Cell5D& cell,
                                     raster::Renderer& renderer, const raster::ItemSet& items) {
    std::vector<SheetGroup> groups;
    std::map<const void*, raster::ItemBuffer> pictures;
    const auto picture_of = [&](const auto& sample) -> const raster::ItemBuffer& {
        auto it = pictures.find(&sample);
        if (it == pictures.end()) {
            it = pictures.emplace(&sample, picture(sample, renderer, items)).first;
        }
        return it->second;
    };
    const std::string range = "U " + short_number(cell.u0) + ".." + short_number(cell.u1) + ", V " +
                              short_number(cell.v0) + ".." + short_number(cell.v1);
    for (const BoxSide side : cell.exit_sides()) {
        SheetGroup points{"SIDE " + side_name(side) + " POINT-SAMPLES: AT (X,Y,Z), " + range, {}};
        for (const visibility::HeldPointSample& held : set.samples.points) {
            if (held.key.side != side) continue;
            const glm::dvec3& o = held.sample->view().origin;
            points.columns = grid_columns(held.key.level);
            points.tiles.push_back(
                {picture_of(*held.sample),
                 {key_text(held.key), "(" + short_number(o.x) + "," + short_number(o.y) + "," +
                                          short_number(o.z) + ")"},
                 grid_slot(held.key)});
        }
        SheetGroup areas{"SIDE " + side_name(side) + " AREA-SAMPLES: ALONG (U,V), THE SIDE", {}};
        areas.beside_previous = !points.tiles.empty();
        for (const visibility::HeldAreaSample& held : set.samples.areas) {
            if (held.key.side != side) continue;
            const raster::AreaSampleView& view = held.sample->view();
            areas.columns = grid_columns(held.key.level);
            areas.tiles.push_back(
                {picture_of(*held.sample),
                 {key_text(held.key), "U=" + short_number(view.u) + " V=" + short_number(view.v)},
                 grid_slot(held.key)});
        }
        if (!points.tiles.empty()) groups.push_back(std::move(points));
        if (!areas.tiles.empty()) groups.push_back(std::move(areas));
    }
    return groups;
}

std::vector<std::string> sheet_header(const CellOptions& o, const Cell5D& cell,
                                      const visibility::CandidateSet& set) {
    const auto box = [](const glm::dvec3& p) {
        return "(" + short_number(p.x) + "," + short_number(p.y) + "," + short_number(p.z) + ")";
    };
    return {
        "CELL: FACE " + std::string(kFaceNames[cell.face.face]) + ", BOX " + box(cell.lo) + " .. " +
            box(cell.hi) + ", U " + short_number(cell.u0) + ".." + short_number(cell.u1) + ", V " +
            short_number(cell.v0) + ".." + short_number(cell.v1) + ", " + o.backend,
        std::to_string(set.ids.size()) + " CANDIDATES (" + std::to_string(set.box_overlaps) +
            " OVERLAP THE BOX), " + std::to_string(set.stats.point_samples_taken) +
            " POINT-SAMPLES AND " + std::to_string(set.stats.area_samples_taken) +
            " AREA-SAMPLES OF " + std::to_string(o.sampling.resolution_at(0)) + "x" +
            std::to_string(o.sampling.resolution_at(0)) +
            " PIXELS: A COLOUR PER TRIANGLE, BLACK WHERE NOTHING WAS SEEN",
    };
}

// Reports ------------------------------------------------------------------------

nlohmann::ordered_json sampling_json(const visibility::SamplingConfig& c) {
    return {{"sample_depth", c.sample_depth},
            {"min_sample_depth", c.min_sample_depth},
            {"sample_depth_fall", c.sample_depth_fall},
            {"resolution", c.resolution},
            {"min_resolution", c.min_resolution},
            {"resolution_fall", c.resolution_fall},
            {"tiles", c.tiles},
            {"error_threshold", c.error_threshold},
            {"point_depth", c.point_depth},
            {"minor_depth_drop", c.minor_depth_drop}};
}

nlohmann::ordered_json vec_json(const glm::dvec3& p) { return {p.x, p.y, p.z}; }

void print_json(const CellOptions& o, const scene::Scene& scene, const Cell5D& cell,
                const visibility::RootBox& root, const visibility::CandidateSet& set,
                const tracer::Image* sheet) {
    nlohmann::ordered_json parameters = {
        {"face", kFaceNames[cell.face.face]},
        {"box", {{"lo", vec_json(cell.lo)}, {"hi", vec_json(cell.hi)}}},
        {"uv", {cell.u0, cell.u1, cell.v0, cell.v1}},
        {"backend", o.backend},
    };
    if (o.backend != "soft") parameters["gl_depth"] = o.gl_depth;
    parameters["sampling"] = sampling_json(o.sampling);
    nlohmann::ordered_json j = {
        {"scene", o.scene},
        {"scene_hash", scene::hash_hex(scene.hash())},
        {"triangles", scene.triangle_count()},
        {"root_box", {{"lo", vec_json(root.lo)}, {"hi", vec_json(root.hi)}}},
        {"parameters", parameters},
        {"candidates", set.ids},
        {"box_overlap", set.box_overlaps},
        {"samples",
         {{"point", set.stats.point_samples_taken}, {"area", set.stats.area_samples_taken}}},
        {"sample_depth", set.stats.max_sample_depth},
        {"resolution", o.sampling.resolution_at(0)},
        {"seconds", set.stats.seconds},
    };
    if (sheet != nullptr) {
        j["sheet"] = {{"path", o.sheet}, {"width", sheet->width}, {"height", sheet->height}};
    }
    std::printf("%s\n", j.dump().c_str());
}

void print_text(const CellOptions& o, const scene::Scene& scene, const Cell5D& cell,
                const visibility::RootBox& root, const visibility::CandidateSet& set) {
    std::printf("cell: face %s, box %s .. %s, directions u %s..%s, v %s..%s\n",
                kFaceNames[cell.face.face], point_text(cell.lo).c_str(),
                point_text(cell.hi).c_str(), number(cell.u0).c_str(), number(cell.u1).c_str(),
                number(cell.v0).c_str(), number(cell.v1).c_str());
    std::printf(
        "  root box %s .. %s; sampled as a root (a cell given by hand has no dyadic address)\n",
        point_text(root.lo).c_str(), point_text(root.hi).c_str());
    std::printf("  scene %s: %u triangles, hash %s; backend %s\n", o.scene.c_str(),
                scene.triangle_count(), scene::hash_hex(scene.hash()).c_str(), o.backend.c_str());
    std::printf(
        "candidates: %zu (%zu overlap the box, %zu seen by samples only; --json lists them)\n",
        set.ids.size(), set.box_overlaps, set.witnesses.size());
    std::printf("samples: %zu point, %zu area, %d x %d pixels; sample depth reached %d of %d\n",
                set.stats.point_samples_taken, set.stats.area_samples_taken,
                o.sampling.resolution_at(0), o.sampling.resolution_at(0),
                set.stats.max_sample_depth, o.sampling.sample_depth_at(0));
    std::printf("seconds: %.3f\n", set.stats.seconds);
    if (!o.sheet.empty()) std::printf("wrote %s\n", o.sheet.c_str());
}

int run_cell(const CellOptions& o, CLI::App& command) {
    // Everything that can be checked cheaply is checked before the work.
    const DirectionFace face = *parse_face(o.face);
    const CellBounds bounds = parse_bounds(o);
    validate_sampling_options(o.sampling);
    if (command.count("--gl-depth") > 0 && o.backend == "soft") {
        throw_bad_input("--gl-depth", "applies to --backend egl|osmesa only");
    }
    if (!o.sheet.empty()) {
        try {
            check_output_path(o.sheet);
        } catch (const Error& e) {
            // The message names the path; say which option it came from.
            if (e.kind() != ErrorKind::kBadInput) throw;
            throw_bad_input("--sheet", e.what());
        }
        const NamedPath outputs[] = {{"--sheet", o.sheet}};
        const NamedPath inputs[] = {{"the scene", o.scene}};
        check_distinct_files(outputs, inputs);
    }
    const std::unique_ptr<raster::Renderer> renderer =
        raster::make_renderer(o.backend, {.gl_depth = raster::parse_gl_depth(o.gl_depth)});

    const scene::Scene scene = scene::load_obj(o.scene);
    const visibility::RootBox root = visibility::root_box(scene);
    if (!root.contains(bounds.lo, bounds.hi)) {
        throw_bad_input("--box", point_text(bounds.lo) + " .. " + point_text(bounds.hi) +
                                     " must lie inside the scene's root box " +
                                     point_text(root.lo) + " .. " + point_text(root.hi));
    }
    Cell5D cell = Cell5D::root(face, root.lo, root.hi);
    cell.lo = bounds.lo;
    cell.hi = bounds.hi;
    cell.u0 = bounds.u0;
    cell.u1 = bounds.u1;
    cell.v0 = bounds.v0;
    cell.v1 = bounds.v1;

    // At a root the render set is every triangle.
    std::vector<std::uint32_t> all(scene.triangle_count());
    std::iota(all.begin(), all.end(), 0u);
    const raster::ItemSet items(scene, all);
    visibility::RenderingSampleSource source(*renderer, items);
    const visibility::CandidateSet set =
        visibility::candidate_set(scene, cell, all, {}, o.sampling, source, root.lo, root.hi);

    std::optional<tracer::Image> sheet;
    if (!o.sheet.empty()) {
        sheet = draw_contact_sheet(sheet_header(o, cell, set),
                                   sheet_groups(set, cell, *renderer, items));
        const std::vector<std::byte> png = tracer::encode_png(*sheet);
        const OutputFile files[] = {{o.sheet, png}};
        write_files_atomic(files);
    }
    if (o.json) {
        print_json(o, scene, cell, root, set, sheet ? &*sheet : nullptr);
    } else {
        print_text(o, scene, cell, root, set);
    }
    return 0;
}

}  // namespace

Subcommand add_cell_command(CLI::App& app) {
    auto options = std::make_shared<CellOptions>();
    CLI::App* c = app.add_subcommand(
        "cell", "The candidate set of one 5D cell given by hand, with its sampling statistics");
    c->add_option("scene", options->scene,
                  "Scene (Wavefront OBJ, at most " + std::to_string(kMaxInputBytes >> 30) +
                      " GiB; only vertex positions are used)")
        ->required();
    c->add_option("--face", options->face,
                  "Direction face: +X, -X, +Y, -Y, +Z, -Z or 0..5 (in that order)")
        ->check(face_check())
        ->required();
    c->add_option("--box", options->box,
                  "Origin box x0,y0,z0,x1,y1,z1 (lo, then hi), inside the scene's bounds grown "
                  "by 1e-3 of their extent")
        ->required();
    c->add_option("--uv", options->uv,
                  "Direction rectangle u0,u1,v0,v1 of the face, within [-1, 1]")
        ->required();
    add_backend_options(*c, options->backend, options->gl_depth, "Rasteriser");
    add_sampling_options(*c, options->sampling);
    c->add_option("--sheet", options->sheet,
                  "Also write a contact sheet PNG of every sample's item buffer, labelled with "
                  "its side and position or direction");
    c->add_flag("--json", options->json,
                "Print the report as one JSON object (candidates, box_overlap, samples, "
                "seconds, parameters)");
    return {c, [options, c] { return run_cell(*options, *c); }};
}

}  // namespace rc5d::app
