// Helpers of the candidate-set tests and the long measurement: the scenes,
// random cells and rays of a cell, and false exclusion (the share of a
// cell's rays whose exact first hit over the whole scene is missing from
// its candidate set).
#pragma once

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "raster/soft_renderer.h"
#include "scene/obj.h"
#include "scene/rooms.h"
#include "test_support.h"
#include "tracer/bvh.h"
#include "visibility/root_box.h"
#include "visibility/sampling.h"

namespace rc5d::visibility::testing {

using rc5d::testing::TestRng;

struct NamedScene {
    std::string name;
    scene::Scene scene;
    std::vector<std::uint32_t> all;  // every id, ascending
};

inline NamedScene named(std::string name, scene::Scene s) {
    std::vector<std::uint32_t> all(s.triangle_count());
    std::iota(all.begin(), all.end(), 0u);
    return {std::move(name), std::move(s), std::move(all)};
}

// The rooms scene, and oa_dm1 (an interior) and the teapot (a mesh) when
// the shared scenes are there.
inline const std::vector<NamedScene>& test_scenes() {
    static const std::vector<NamedScene> scenes = [] {
        std::vector<NamedScene> out;
        out.push_back(named("rooms", scene::generate_rooms({}).scene));
        bool missing = false;
        for (const char* name : {"oa_dm1", "teapot"}) {
            if (const auto path = rc5d::testing::shared_scene(std::string(name) + ".obj")) {
                out.push_back(named(name, scene::load_obj(*path)));
            } else {
                missing = true;
            }
        }
        if (missing) {
            std::printf("shared scenes not all found in %s: testing on %zu scene(s)\n",
                        rc5d::testing::shared_scenes_dir().c_str(), out.size());
        }
        return out;
    }();
    return scenes;
}

// The 5D tree's root box (DESIGN.md).
using visibility::root_box;
using visibility::RootBox;

// A root cell halved `splits` times along random dimensions (Cell5D::split).
inline Cell5D random_cell(const RootBox& root, TestRng& rng, int splits) {
    Cell5D c = Cell5D::root(DirectionFace{int(rng.below(6))}, root.lo, root.hi);
    for (int k = 0; k < splits; ++k) {
        const Dim dim = Dim(rng.below(5));
        if (c.can_split(dim)) c = c.split(dim)[rng.below(2)];
    }
    return c;
}

inline CandidateSet fresh_set(const NamedScene& s, const Cell5D& cell, const SamplingConfig& config,
                              raster::Renderer& renderer) {
    const RootBox root = root_box(s.scene);
    return candidate_set(s.scene, cell, s.all, {}, config, renderer, root.lo, root.hi);
}

// False exclusion --------------------------------------------------------------------------

// A ray of the cell: origin uniform in the box, direction uniform over the
// rectangle.
inline Ray random_ray(const Cell5D& c, TestRng& rng) {
    glm::dvec3 o;
    for (int k = 0; k < 3; ++k) o[k] = rng.uniform(c.lo[k], c.hi[k]);
    const glm::dvec3 d = c.face.direction(rng.uniform(c.u0, c.u1), rng.uniform(c.v0, c.v1));
    return Ray{glm::vec3(o), glm::vec3(d)};
}

// The share of `rays` random rays of the cell whose exact first hit over the
// whole scene is not in `ids`.
inline double false_exclusion(const tracer::Bvh& bvh, const Cell5D& cell,
                              const std::vector<std::uint32_t>& ids, int rays, TestRng& rng) {
    int missed = 0;
    for (int k = 0; k < rays; ++k) {
        const tracer::Hit hit = bvh.closest_hit(random_ray(cell, rng));
        if (hit.hit() && !std::binary_search(ids.begin(), ids.end(), hit.id)) ++missed;
    }
    return double(missed) / double(rays);
}

struct Measurement {
    std::vector<double> shares;  // per cell
    double seconds = 0.0;        // candidate sets only
    std::size_t renders = 0, candidates = 0;
    [[nodiscard]] double mean() const {
        return shares.empty()
                   ? 0.0
                   : std::accumulate(shares.begin(), shares.end(), 0.0) / double(shares.size());
    }
    void print(const char* what) const {
        std::vector<double> s = shares;
        std::sort(s.begin(), s.end());
        const auto at = [&](double q) { return s[std::size_t(q * double(s.size() - 1))]; };
        std::printf(
            "%s: %zu cells, false exclusion mean %.4f%%, min %.4f%%, median %.4f%%, 90%% %.4f%%, "
            "max %.4f%%, cells with none %zu; %.2f s, %zu renders, %.1f candidates per cell\n",
            what, s.size(), 100 * mean(), 100 * s.front(), 100 * at(0.5), 100 * at(0.9),
            100 * s.back(), std::size_t(std::count(s.begin(), s.end(), 0.0)), seconds, renders,
            double(candidates) / double(s.size()));
    }
};

// `cells` cells per scene at depths 0..10 in turn, `rays` rays each, the same
// cells and rays for every config (the seed).
inline Measurement measure(const SamplingConfig& config, int cells, int rays, std::uint64_t seed) {
    Measurement m;
    raster::SoftRenderer renderer;
    for (const NamedScene& s : test_scenes()) {
        const tracer::Bvh bvh(s.scene);
        const RootBox root = root_box(s.scene);
        TestRng rng(seed);
        for (int k = 0; k < cells; ++k) {
            const Cell5D cell = random_cell(root, rng, k % 11);
            const CandidateSet set = fresh_set(s, cell, config, renderer);
            m.seconds += set.stats.seconds;
            m.renders += set.stats.point_samples_taken + set.stats.area_samples_taken;
            m.candidates += set.ids.size();
            m.shares.push_back(false_exclusion(bvh, cell, set.ids, rays, rng));
        }
    }
    return m;
}

// A candidate set's result that must not change between runs, thread
// counts, targets or cache settings: its ids and what every held sample saw.
struct Digest {
    std::vector<std::uint32_t> ids;
    std::vector<std::vector<raster::ItemCount>> samples;
    friend bool operator==(const Digest&, const Digest&) = default;
};

inline Digest digest(const CandidateSet& set) {
    Digest d{set.ids, {}};
    for (const auto& h : set.samples.points) d.samples.push_back(h.sample->items());
    for (const auto& h : set.samples.areas) d.samples.push_back(h.sample->items());
    return d;
}

}  // namespace rc5d::visibility::testing
