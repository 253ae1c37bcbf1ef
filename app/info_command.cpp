// rc5d-cpu info: the paper's Table 2 for one .rc5d file (DESIGN.md, The
// command line; Reports), as text or as JSON.
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "app/tree_report.h"
#include "common/file_io.h"
#include "common/version.h"
#include "kdtree5d/file.h"

namespace rc5d::app {

namespace {

struct InfoOptions {
    std::string file;
    bool json = false;
};

int run_info(const InfoOptions& o) {
    // read_file and the decoder throw kBadInput naming the file.
    const std::string bytes = read_file(o.file);
    const kdtree5d::Rc5dContents contents = kdtree5d::decode_rc5d_contents(bytes, o.file);
    if (o.json) {
        nlohmann::ordered_json j = tree_json(contents.tree, bytes.size());
        j["file"] = o.file;
        j["program_version"] = contents.program_version;
        j["format_version"] = kdtree5d::kRc5dFormatVersion;
        std::printf("%s\n", j.dump().c_str());
    } else {
        std::printf("%s: .rc5d format %u, written by rc5d-cpu %s (this is %s)\n", o.file.c_str(),
                    kdtree5d::kRc5dFormatVersion, contents.program_version.c_str(), kVersionString);
        std::fputs(tree_text(contents.tree, bytes.size()).c_str(), stdout);
    }
    return 0;
}

}  // namespace

Subcommand add_info_command(CLI::App& app) {
    auto options = std::make_shared<InfoOptions>();
    CLI::App* c = app.add_subcommand(
        "info",
        "The figures of a .rc5d file (the paper's Table 2): cells, triangles per cell, "
        "cell and sample depth, file size, build parameters");
    c->add_option("file", options->file, "The .rc5d file (as written by rc5d-cpu build)")
        ->required();
    c->add_flag("--json", options->json,
                "Print the figures as one JSON object (scene_hash, triangles, cells, "
                "triangles_per_cell, cell_depth, sample_depth, file_bytes, parameters)");
    return {c, [options] { return run_info(*options); }};
}

}  // namespace rc5d::app
