// Candidate sets (paper 3.3) computed with SoftRenderer and with an OpenGL
// backend at --gl-depth 32f on the same cells, same config: DESIGN.md
// (Determinism) says the two backends differ only on true ties and edges,
// so every triangle in one set and not the other must be explained by
// pixels of the samples that are depth ties or edge pixels, classified by
// the GL differential test's rules (tests/raster/gl_pixel_class.h).
//
// Each sample's item buffer is recorded as it is rendered (RecordingSource),
// so the pixels compared are the very pictures the two candidate sets came
// from. Samples are matched by kind and quad-tree key. A triangle of the
// symmetric difference is explained
//   by a pixel: some matched sample shows it, in one backend only, on a
//     pixel where the two buffers differ; every such pixel is classified,
//     and any defect fails the test;
//   by the path: the adaptive quad-trees took different paths (one backend
//     split a quad the other did not, after a corner sample differed), and
//     the triangle was seen only by a sample that the other backend never
//     took. Whether a quad splits depends on its corners alone, so a
//     different path implies a matched sample whose buffers differ: the
//     first such (in CellSamples order) is the cause, and its differing
//     pixels are ties or edges like every other matched sample's.
// Anything else fails. The tests print the table.
//
// Every test name starts with "VisibilityBackends." so that CTest can label
// them together.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "../raster/gl_pixel_class.h"
#include "../raster/pixel_check.h"
#include "candidate_check.h"
#include "common/check.h"
#include "common/error.h"
#include "raster/renderer.h"
#include "raster/soft_renderer.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "visibility/sampling.h"

namespace rc5d::visibility {
namespace {

using raster::GlDepth;
using raster::ItemBuffer;
using raster::ItemSet;
using raster::Renderer;
using rc5d::testing::DepthModel;
using rc5d::testing::PixelClass;
using rc5d::testing::TestRng;
using testing::named;
using testing::NamedScene;
using testing::random_cell;
using testing::root_box;
using testing::RootBox;

// Section: recording what each sample rendered.

struct Render {
    raster::View view;
    ItemBuffer buffer;
};

// Renders as RenderingSampleSource does and keeps each sample's picture.
class RecordingSource final : public SampleSource {
public:
    RecordingSource(Renderer& renderer, const ItemSet& items)
        : renderer_(renderer), items_(items) {}

    [[nodiscard]] std::shared_ptr<const PointSample> point(const PointSampleSpec& spec,
                                                           const PointSampleAddress&) override {
        auto s = std::make_shared<const PointSample>(
            PointSample::render(renderer_, items_, spec, scratch_));
        renders_[s.get()] = {s->view().view(spec.width, spec.height), scratch_};
        keep_.push_back(s);
        return s;
    }
    [[nodiscard]] std::shared_ptr<const AreaSample> area(const AreaSampleSpec& spec,
                                                         const AreaSampleAddress&) override {
        auto s = std::make_shared<const AreaSample>(
            AreaSample::render(renderer_, items_, spec, scratch_));
        renders_[s.get()] = {s->view().view(spec.width, spec.height), scratch_};
        keep_.push_back(s);
        return s;
    }
    [[nodiscard]] const Render& of(const void* sample) const {
        const auto it = renders_.find(sample);
        RC5D_CHECK(it != renders_.end());
        return it->second;
    }

private:
    Renderer& renderer_;
    const ItemSet& items_;
    ItemBuffer scratch_;
    std::map<const void*, Render> renders_;
    std::vector<std::shared_ptr<const void>> keep_;  // so that no address is reused
};

// A sample of a candidate set: its kind and key, and its picture.
struct HeldSample {
    bool area = false;
    QuadKey key;
    const Render* render = nullptr;
};

std::vector<HeldSample> held(const CandidateSet& set, const RecordingSource& source) {
    std::vector<HeldSample> out;
    for (const HeldPointSample& p : set.samples.points) {
        out.push_back({false, p.key, &source.of(p.sample.get())});
    }
    for (const HeldAreaSample& a : set.samples.areas) {
        out.push_back({true, a.key, &source.of(a.sample.get())});
    }
    return out;
}

bool same_sample(const HeldSample& a, const HeldSample& b) {
    return a.area == b.area && a.key == b.key;
}

// Section: the tally.

struct Tally {
    std::size_t cells = 0, identical = 0, soft_ids = 0, gl_ids = 0, difference = 0;
    double difference_share = 0.0;                // summed over cells: |soft Δ gl| / |soft|
    std::size_t paths_differ = 0;                 // cells whose quad-trees took different paths
    std::size_t samples = 0, samples_differ = 0;  // matched samples, those whose pixels differ
    std::size_t pixels_differ = 0, tie = 0, coplanar = 0, edge = 0, defect = 0;
    std::size_t by_pixel = 0, by_path = 0, unexplained = 0;  // ids of the differences

    Tally& operator+=(const Tally& o) {
        cells += o.cells;
        identical += o.identical;
        soft_ids += o.soft_ids;
        gl_ids += o.gl_ids;
        difference += o.difference;
        difference_share += o.difference_share;
        paths_differ += o.paths_differ;
        samples += o.samples;
        samples_differ += o.samples_differ;
        pixels_differ += o.pixels_differ;
        tie += o.tie;
        coplanar += o.coplanar;
        edge += o.edge;
        defect += o.defect;
        by_pixel += o.by_pixel;
        by_path += o.by_path;
        unexplained += o.unexplained;
        return *this;
    }
};

void print_header() {
    std::printf("%-15s %-6s %5s %9s %8s %8s %8s %5s %7s %7s %6s %6s %6s %6s | %6s %6s %6s\n",
                "scene", "gl", "cells", "identical", "sym.diff", "(share)", "set", "paths",
                "samples", "differ", "pixels", "tie", "(copl)", "edge", "defect", "bypix",
                "bypath");
}

void print_row(const std::string& scene, const std::string& gl, const Tally& t) {
    const double cells = double(std::max<std::size_t>(t.cells, 1));
    std::printf(
        "%-15s %-6s %5zu %8.1f%% %8.2f %7.3f%% %8.1f %5zu %7zu %7zu %6zu %6zu %6zu %6zu | %6zu "
        "%6zu %6zu\n",
        scene.c_str(), gl.c_str(), t.cells, 100.0 * double(t.identical) / cells,
        double(t.difference) / cells, 100.0 * t.difference_share / cells,
        double(t.soft_ids) / cells, t.paths_differ, t.samples, t.samples_differ, t.pixels_differ,
        t.tie, t.coplanar, t.edge, t.defect, t.by_pixel, t.by_path);
}

// Section: one cell.

// Compares the two candidate sets of `cell`, explaining every difference
// (see the header comment); failures name the cell.
void compare_cell(const NamedScene& s, const Cell5D& cell, const SamplingConfig& config,
                  Renderer& soft, Renderer& gl, const ItemSet& items, Tally& t,
                  std::vector<std::string>& defects, const std::string& what) {
    const RootBox root = root_box(s.scene);
    RecordingSource soft_source(soft, items), gl_source(gl, items);
    const CandidateSet a =
        candidate_set(s.scene, cell, s.all, {}, config, soft_source, root.lo, root.hi);
    const CandidateSet b =
        candidate_set(s.scene, cell, s.all, {}, config, gl_source, root.lo, root.hi);
    ++t.cells;
    t.soft_ids += a.ids.size();
    t.gl_ids += b.ids.size();
    std::vector<std::uint32_t> only_soft, only_gl;
    std::set_difference(a.ids.begin(), a.ids.end(), b.ids.begin(), b.ids.end(),
                        std::back_inserter(only_soft));
    std::set_difference(b.ids.begin(), b.ids.end(), a.ids.begin(), a.ids.end(),
                        std::back_inserter(only_gl));
    const std::size_t difference = only_soft.size() + only_gl.size();
    t.difference += difference;
    t.difference_share +=
        a.ids.empty() ? (difference ? 1.0 : 0.0) : double(difference) / double(a.ids.size());
    if (difference == 0) ++t.identical;

    const std::vector<HeldSample> sa = held(a, soft_source), sb = held(b, gl_source);
    const bool same_path = std::equal(sa.begin(), sa.end(), sb.begin(), sb.end(), same_sample);
    if (!same_path) ++t.paths_differ;

    // Ids shown, by one backend only, on a differing pixel of a matched
    // sample (soft's and GL's).
    std::set<std::uint32_t> soft_pixel_ids, gl_pixel_ids;
    std::ptrdiff_t first_differing = -1;
    for (std::size_t k = 0; k < sa.size(); ++k) {
        const auto match = std::find_if(sb.begin(), sb.end(),
                                        [&](const HeldSample& x) { return same_sample(x, sa[k]); });
        if (match == sb.end()) continue;
        ++t.samples;
        const Render& ra = *sa[k].render;
        const Render& rb = *match->render;
        ASSERT_EQ(ra.view.width, rb.view.width) << what;
        ASSERT_EQ(ra.view.height, rb.view.height) << what;
        ASSERT_EQ(ra.view.world_to_clip, rb.view.world_to_clip) << what;
        if (ra.buffer.ids == rb.buffer.ids) continue;
        ++t.samples_differ;
        if (first_differing < 0) first_differing = std::ptrdiff_t(k);
        const DepthModel model(s.scene, ra.view);
        const rc5d::testing::PixelCheck edges(s.scene, ra.view);
        for (int j = 0; j < ra.view.height; ++j) {
            for (int i = 0; i < ra.view.width; ++i) {
                const std::uint32_t ia = ra.buffer.id_at(i, j), ib = rb.buffer.id_at(i, j);
                if (ia == ib) continue;
                ++t.pixels_differ;
                const rc5d::testing::Judgement judgement =
                    rc5d::testing::classify(model, edges, GlDepth::k32f, ia, ib, i, j);
                switch (judgement.kind) {
                    case PixelClass::kTie:
                        ++t.tie;
                        t.coplanar += judgement.coplanar ? 1 : 0;
                        break;
                    case PixelClass::kEdge:
                        ++t.edge;
                        break;
                    default:
                        ++t.defect;
                        defects.push_back(what + (sa[k].area ? " area" : " point") +
                                          " sample: " + judgement.detail);
                        continue;  // a defect explains nothing
                }
                if (ia != kNoItem) soft_pixel_ids.insert(ia);
                if (ib != kNoItem) gl_pixel_ids.insert(ib);
            }
        }
    }
    // A different path needs a differing corner sample to start it.
    if (!same_path) {
        EXPECT_GE(first_differing, 0)
            << what << ": the quad-trees took different paths on equal samples";
    }
    auto explain = [&](const std::vector<std::uint32_t>& ids, const std::set<std::uint32_t>& shown,
                       const char* backend) {
        for (const std::uint32_t id : ids) {
            if (shown.contains(id)) {
                ++t.by_pixel;
            } else if (!same_path && first_differing >= 0) {
                ++t.by_path;
            } else {
                ++t.unexplained;
                ADD_FAILURE() << what << ": triangle " << id << " only in " << backend
                              << "'s set, on no tie or edge pixel and not by a different path";
            }
        }
    };
    explain(only_soft, soft_pixel_ids, "soft");
    explain(only_gl, gl_pixel_ids, "gl");
}

// Section: the scenes and runs.

// Scenes: the rooms always; oa_dm1, oa_dm5 (interiors) and the bunny (a
// dense mesh) when the shared scenes are there.
const std::vector<NamedScene>& backend_scenes() {
    static const std::vector<NamedScene> scenes = [] {
        std::vector<NamedScene> out;
        out.push_back(named("rooms", scene::generate_rooms({}).scene));
        for (const char* name : {"oa_dm1", "oa_dm5", "stanford-bunny"}) {
            if (const auto path = rc5d::testing::shared_scene(std::string(name) + ".obj")) {
                out.push_back(named(name, scene::load_obj(*path)));
            } else {
                std::printf("shared scene %s.obj not found in %s: skipped\n", name,
                            rc5d::testing::shared_scenes_dir().c_str());
            }
        }
        return out;
    }();
    return scenes;
}

// At least this many cells over all scenes, at depths 0..10 in turn.
constexpr int kCells = 55;

// The default config (64^2, sample depth 2: about 12 s a backend with
// llvmpipe), under which quads almost always split to the depth allowed, so
// the two backends' quad-trees take the same path; and the same with a high
// error threshold, where quads stop splitting on what their corners saw and
// a corner's tie or edge pixel can change the path.
SamplingConfig diverging_config() {
    SamplingConfig c;
    c.error_threshold = 0.6;
    return c;
}

bool available(const std::string& context, std::string& why) {
    try {
        static_cast<void>(raster::make_renderer(context));
        return true;
    } catch (const Error& e) {
        why = e.what();
        return false;
    }
}

void run(const std::string& context, const SamplingConfig& config, const std::string& what,
         int cells) {
    raster::SoftRenderer soft;
    const std::unique_ptr<Renderer> gl =
        raster::make_renderer(context, {.gl_depth = GlDepth::k32f});
    std::printf("%s\n", gl->description().c_str());
    const auto& scenes = backend_scenes();
    const int per_scene = (cells + int(scenes.size()) - 1) / int(scenes.size());
    Tally all;
    std::vector<std::pair<std::string, Tally>> rows;
    std::vector<std::string> defects;
    for (const NamedScene& s : scenes) {
        const ItemSet items(s.scene);
        const RootBox root = root_box(s.scene);
        TestRng rng(2003);
        Tally t;
        for (int k = 0; k < per_scene; ++k) {
            const Cell5D cell = random_cell(root, rng, k % 11);
            compare_cell(s, cell, config, soft, *gl, items, t, defects,
                         s.name + " cell " + std::to_string(k) + " (depth " +
                             std::to_string(cell_depth(cell)) + ")");
        }
        rows.emplace_back(s.name, t);
        all += t;
    }
    std::printf(
        "candidate sets (%s), soft against %s 32f (sym.diff: triangles in one set only, per cell; "
        "share: of soft's set; set: soft's candidates per cell; paths: cells whose quad-trees "
        "split differently; samples: matched samples, differ: those whose pixels differ; "
        "bypix / bypath: the differences' triangles explained by a tie or edge pixel / by a "
        "different path)\n",
        what.c_str(), context.c_str());
    print_header();
    for (const auto& [name, t] : rows) print_row(name, context, t);
    print_row("all", context, all);
    EXPECT_GE(all.cells, std::size_t(cells));
    EXPECT_EQ(all.defect, 0u);
    EXPECT_EQ(all.unexplained, 0u);
    for (std::size_t k = 0; k < defects.size() && k < 10; ++k) {
        ADD_FAILURE() << "defect: " << defects[k];
    }
}

TEST(VisibilityBackends, EglCandidateSetsDifferOnlyByTiesAndEdges) {
    std::string why;
    if (!available("egl", why)) GTEST_SKIP() << "no egl backend here: " << why;
    run("egl", {}, "default config", kCells);
}

TEST(VisibilityBackends, EglDivergingQuadTreesAreExplainedByTiesAndEdges) {
    std::string why;
    if (!available("egl", why)) GTEST_SKIP() << "no egl backend here: " << why;
    run("egl", diverging_config(), "error threshold 0.6", kCells);
}

TEST(VisibilityBackends, OsmesaCandidateSetsDifferOnlyByTiesAndEdges) {
    std::string why;
    if (!available("osmesa", why)) GTEST_SKIP() << "no osmesa backend here: " << why;
    run("osmesa", {}, "default config", kCells);
}

}  // namespace
}  // namespace rc5d::visibility
