// What `rc5d-cpu eval` prints and writes: the paper's Tables 3 and 4 as
// Markdown, the JSON report (DESIGN.md, Reports) and the difference
// pictures of --diff-dir.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "eval/evaluate.h"
#include "scene/scene.h"
#include "scene/views.h"
#include "tracer/image.h"

namespace rc5d::eval {

// DESIGN.md's keys (rays, views, rays_total, error, tests_per_ray,
// speedup_vs_naive, rays_per_second with embree null when no Embree was
// timed) and more: the per-group errors, the worst group's index
// (worst_group), one-thread and all-thread speeds.
[[nodiscard]] nlohmann::ordered_json eval_json(const EvalResult& result);

// Table 3 (error over groups) and Table 4 (tests per ray, speed-ups, rays
// per second), as Markdown.
[[nodiscard]] std::string eval_markdown(const EvalResult& result);

// The reference's shaded picture on the left, 5D's on the right with the
// pixels whose ray (primary) or bounce (diffuse) it answered wrongly in
// magenta. `answers` is the view's group; random rays have no picture.
[[nodiscard]] tracer::Image difference_picture(const scene::Scene& scene,
                                               const scene::Viewpoint& view, int width,
                                               int height, const GroupAnswers& answers,
                                               RayKind kind);

}  // namespace rc5d::eval
