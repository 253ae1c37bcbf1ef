// Views files (`*.views`, DESIGN.md): one camera a line,
//   px py pz dx dy dz ux uy uz fovy_degrees
// position, view direction, up, vertical field of view; '#' starts a comment.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

namespace rc5d::scene {

struct Viewpoint {
    glm::dvec3 position{0.0};
    glm::dvec3 direction{0.0, 0.0, -1.0};  // need not be unit length
    glm::dvec3 up{0.0, 1.0, 0.0};          // need not be unit or orthogonal to direction
    double fovy_degrees = 60.0;
};

// Checks a viewpoint made by hand (command-line options): non-finite
// numbers, a position beyond the float range (rays are single precision),
// zero-length or parallel direction and up, fovy outside (0, 180).
// Returns the problem, or an empty string when it is fine.
[[nodiscard]] std::string viewpoint_problem(const Viewpoint& view);

// v / |v|. Far from unit length (beyond 1e100 or below 1e-100) it is
// scaled by its largest component first, so that the squares neither
// overflow nor underflow (1e200 and 1e-170 long vectors have a direction
// too); other vectors give glm::normalize's bits. Zero stays zero.
[[nodiscard]] glm::dvec3 unit_vector(const glm::dvec3& v);

// Throws kBadInput naming the file and the line for: a wrong number of
// fields, something that is not a number, non-finite numbers, the problems
// of viewpoint_problem, and a file with no views at all.
[[nodiscard]] std::vector<Viewpoint> load_views(const std::filesystem::path& path);
[[nodiscard]] std::vector<Viewpoint> parse_views(std::string_view bytes, const std::string& source);

// One line a view, numbers in shortest round-trip form, after `header`
// as comment lines.
[[nodiscard]] std::string format_views(std::span<const Viewpoint> views, std::string_view header);

}  // namespace rc5d::scene
