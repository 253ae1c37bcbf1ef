// rc5d: 5D ray-space visibility preprocessing for ray shooting (Sharpe et
// al. 2003), as a library. This header is the small public face of the
// modules under it; include it and link rc5d::rc5d (docs/library.md).
//
//   rc5d::Scene scene = rc5d::load_scene("rooms.obj");
//   rc5d::VisibilityTree tree = rc5d::load_tree(scene, "rooms.rc5d");
//   rc5d::Hit hit = tree.intersect(rc5d::Ray{origin, direction});
//   if (hit.hit()) { ... hit.id, hit.t, hit.u, hit.v ... }
//
// Preprocessing (once per scene): rc5d::build_tree(scene, config), then
// rc5d::save_tree(path, tree), or the command `rc5d-cpu build`, which
// writes the same file. Shooting is exact among the candidates of the
// ray's 5D cell; it misses a triangle only where the aggressive
// preprocess excluded it (paper 3.3; `rc5d-cpu eval` measures how often).
//
// Errors: every function here throws rc5d::Error (common/error.h), a
// std::runtime_error whose what() names the input and the problem:
//   ErrorKind::kBadInput  the input is wrong: an unreadable or malformed OBJ
//                         or .rc5d file, a tree built for another scene (its
//                         hash or triangle count differ), a BuildConfig field
//                         out of range;
//   ErrorKind::kFailure   the input is fine but the work failed: a file that
//                         cannot be written, a render backend that cannot
//                         start, a build stopped through BuildConfig::cancel.
// Misuse the checks catch (a programming error) aborts with a message
// instead (common/check.h). Ray queries themselves never throw.
//
// Threads: a VisibilityTree is immutable once made; any number of threads
// may call intersect() on one at once. It keeps copies of the triangles it
// needs, so the Scene may go away after load_tree().
#pragma once

#include <filesystem>
#include <span>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/ray.h"
#include "common/version.h"
#include "kdtree5d/build.h"
#include "kdtree5d/file.h"
#include "kdtree5d/shoot.h"
#include "kdtree5d/tree.h"
#include "scene/camera.h"
#include "scene/obj.h"
#include "scene/scene.h"
#include "scene/views.h"
#include "tracer/hit.h"

namespace rc5d {

// Types ------------------------------------------------------------------------
// rc5d::Ray (common/ray.h): origin, direction (any non-zero length) and the
// interval [tmin, tmax] of t. rc5d::Error and rc5d::ErrorKind: common/error.h.
using Scene = scene::Scene;                  // triangle soup; ids in file order
using Hit = tracer::Hit;                     // id (kNoItem on a miss), t, u, v
using Viewpoint = scene::Viewpoint;          // a line of a .views file
using PinholeCamera = scene::PinholeCamera;  // primary rays of a picture
using Tree5D = kdtree5d::Tree5D;             // the 5D tree as stored in .rc5d
using BuildConfig = kdtree5d::BuildConfig;   // preprocessing knobs, defaults documented
using BuildStats = kdtree5d::BuildStats;
using Strategy = kdtree5d::Strategy;
using VisibilityTree = kdtree5d::VisibilityTree;  // a Tree5D ready to shoot
using ShootConfig = kdtree5d::ShootConfig;
using ShootStats = kdtree5d::ShootStats;  // triangle tests and classification steps

// Scenes -----------------------------------------------------------------------

// A Wavefront OBJ (positions and faces; polygons become fans). Throws
// kBadInput naming the file and line.
[[nodiscard]] inline Scene load_scene(const std::filesystem::path& obj) {
    return scene::load_obj(obj);
}

// A .views file: one camera a line (`rc5d-cpu gen` writes one beside its
// scene). Throws kBadInput naming the file and line.
[[nodiscard]] inline std::vector<Viewpoint> load_views(const std::filesystem::path& path) {
    return scene::load_views(path);
}

// The 5D tree -------------------------------------------------------------------

// Preprocesses the scene (paper section 3). Takes seconds to hours with the
// scene and the config; uses config.threads TBB threads. Throws kBadInput
// for a bad config, kFailure when the backend cannot start or the build is
// cancelled.
[[nodiscard]] inline Tree5D build_tree(const Scene& scene, const BuildConfig& config = {},
                                       BuildStats* stats = nullptr) {
    return kdtree5d::build_tree(scene, config, stats);
}

// Writes the .rc5d file atomically (the old file stays on failure). Throws
// kBadInput for a path that cannot take a file, kFailure when writing fails.
inline void save_tree(const std::filesystem::path& path, const Tree5D& tree) {
    kdtree5d::write_rc5d(path, tree);
}

// The tree of `path`, checked against `scene` and ready to shoot. Throws
// kBadInput when the file is unreadable or not valid .rc5d, or was built
// for another scene.
[[nodiscard]] inline VisibilityTree load_tree(const Scene& scene, const std::filesystem::path& path,
                                              const ShootConfig& config = {}) {
    return VisibilityTree::load(scene, path.string(), config);
}

// A tree just built, without a file. Throws kBadInput when it was built for
// another scene.
[[nodiscard]] inline VisibilityTree make_tree(const Scene& scene, Tree5D tree,
                                              const ShootConfig& config = {}) {
    return VisibilityTree(scene, std::move(tree), "the tree", config);
}

// Shooting: tree.intersect(ray, &stats) for one ray;
// tree.intersect(ray, cursor, &stats) for one ray of a coherent stream (a
// VisibilityTree::Cursor per thread remembers the last ray's cell, and a ray
// in it skips the walk down the tree: the same answer, faster for a
// picture's pixels in order); and
// tree.intersect(std::span<const Ray>, std::span<Hit>, &stats) for a batch,
// in parallel; hits[i] answers rays[i]. A ray that falls in no cell (it
// misses the scene's box, or its direction is zero or not finite) misses.

}  // namespace rc5d
