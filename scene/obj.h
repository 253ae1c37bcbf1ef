// Wavefront OBJ in and out.
//
// Loading goes through tinyobjloader (its streaming callbacks, so faces keep
// file order), after a validating pass of our own that knows line numbers:
// every problem is reported as "FILE:LINE: what is wrong". Only `v` and `f`
// statements matter; polygons become fans in file order (the triangle
// (v0, v[k], v[k+1]) for k = 1..n-2); negative indices count back from the
// last vertex defined. Only positions are used: `vt` and `vn` statements are
// checked (numbers, and every face index into them must exist) but not read;
// materials, groups and the OBJ specification's other statements are
// ignored (a missing .mtl is not an error); a statement that is not OBJ is
// an error.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "scene/scene.h"

namespace rc5d::scene {

// Throws rc5d::Error (kBadInput) naming the file and, where known, the line.
[[nodiscard]] Scene load_obj(const std::filesystem::path& path);
// The same from bytes in memory; `source` names them in messages.
[[nodiscard]] Scene parse_obj(std::string_view bytes, const std::string& source);

// OBJ text with `header` as '#' comment lines, then `v` and `f` lines.
// Coordinates are written in the shortest form that reads back to the same
// float, so a written scene loads again with the same hash.
[[nodiscard]] std::string format_obj(const Scene& scene, std::string_view header);

}  // namespace rc5d::scene
