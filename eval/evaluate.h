// The paper's evaluation (section 4.2 and 4.3, Tables 3 and 4): how often
// 5D ray shooting answers a ray with another triangle than the exact
// reference, and what each shooter costs per ray.
//
// Error (Table 3): rays come in groups (the primary rays of one view, the
// diffuse bounces of one view's primary hits, or one batch of random
// rays); a group's error is the share of its rays whose 5D nearest
// triangle differs from the reference's (a miss against a hit counts);
// min, max, average and standard deviation are over groups. Cost (Table 4):
// triangle tests per ray of naive (every non-degenerate triangle), the BVH
// and 5D over all rays, the speed-up of each against naive, and rays per
// second of the BVH and 5D on the same rays, on one thread and on all.
//
// Every figure but the rays per second is a pure function of the scene,
// the tree, the views and the config (fixed seeds, parallel work whose
// result does not depend on the schedule).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kdtree5d/shoot.h"
#include "scene/scene.h"
#include "scene/views.h"
#include "tracer/bvh.h"

namespace rc5d::eval {

enum class RayKind : std::uint8_t {
    kPrimary,  // every pixel of every view
    kDiffuse,  // one cosine-weighted bounce from each primary hit of the reference
    kRandom,   // origins uniform in the scene's box (grown by 10%), directions uniform
};
[[nodiscard]] std::string_view ray_kind_name(RayKind kind);
// Throws kBadInput naming `option` for anything but primary, diffuse, random.
[[nodiscard]] RayKind parse_ray_kind(std::string_view text, std::string_view option);

struct EvalConfig {
    RayKind rays = RayKind::kPrimary;
    // Pixels of each view's picture (primary and diffuse); random rays come
    // in as many batches as there are views, width * height rays each.
    int width = 256;
    int height = 256;
    std::uint64_t seed = 1;  // diffuse bounces and random rays
    // Time the shooters (rays per second); off, those figures are 0.
    bool measure_speed = true;
    // Timing passes per shooter and thread count; the fastest is kept.
    int timing_passes = 3;
    // Embree's rtcIntersect1 (eval/embree_scene.h), timed on the same rays
    // where given: rc5d-cpu eval passes it when the build has Embree. It
    // answers with the nearest triangle's id.
    std::function<std::uint32_t(const Ray&)> embree;
};

// The answers of one group, for pictures and checks: per ray the
// reference's and 5D's triangle (kNoItem for a miss). `pixel` maps a ray to
// the pixel of its view it came from (primary: the identity; diffuse: the
// primary hit it bounced from); empty for random rays.
struct GroupAnswers {
    std::vector<std::uint32_t> reference;
    std::vector<std::uint32_t> five_d;
    std::vector<std::uint32_t> pixel;
    // The primary picture of the view (primary and diffuse): reference ids.
    std::vector<std::uint32_t> primary_reference;
};

struct GroupError {
    std::size_t rays = 0;
    std::size_t wrong = 0;
    [[nodiscard]] double share() const { return rays == 0 ? 0.0 : double(wrong) / double(rays); }
};

struct Summary {
    double min = 0.0, max = 0.0, avg = 0.0, std = 0.0;
};
// min, max, mean and population standard deviation; all 0 for no values.
[[nodiscard]] Summary summarise(std::span<const double> values);

struct Speed {
    double bvh = 0.0;
    double five_d = 0.0;
    std::optional<double> embree;  // when EvalConfig::embree is given
};

struct EvalResult {
    RayKind rays = RayKind::kPrimary;
    std::size_t views = 0;
    std::size_t rays_total = 0;
    std::vector<GroupError> groups;  // one per view (or batch of random rays)
    Summary error;                   // over groups, of their shares
    // Table 4.
    double tests_naive = 0.0, tests_bvh = 0.0, tests_5d = 0.0;
    double speedup_bvh = 0.0, speedup_5d = 0.0;  // tests_naive / tests_x
    double classification_steps = 0.0;           // per 5D ray
    Speed one_thread, all_threads;
    int threads = 0;  // "all": the TBB parallelism used
};

// Called with (groups done, groups in all).
using EvalProgress = std::function<void(std::size_t, std::size_t)>;

// Evaluates `tree` (over `scene`) against the exact reference `bvh` (of the
// same scene). `views` must not be empty. With `answers`, the per-group
// answers are kept there (one entry per group).
[[nodiscard]] EvalResult evaluate(const scene::Scene& scene, const tracer::Bvh& bvh,
                                  const kdtree5d::VisibilityTree& tree,
                                  std::span<const scene::Viewpoint> views,
                                  const EvalConfig& config, const EvalProgress& progress = {},
                                  std::vector<GroupAnswers>* answers = nullptr);

// The diffuse bounce of a primary ray off the reference's hit: from the hit
// point (tmin 1e-4 of the scene's diagonal), a cosine-weighted direction
// about the geometric normal on the side the ray came from, drawn from
// Rng::stream(seed, which). Nothing when the primary ray missed.
[[nodiscard]] std::optional<Ray> diffuse_bounce(const scene::Scene& scene, const Ray& primary,
                                                const tracer::Hit& hit, std::uint64_t seed,
                                                std::uint64_t which);

}  // namespace rc5d::eval
