// Scene: a triangle soup whose ids are the triangles' places in the file.
//
// DESIGN.md, Conventions: a triangle's id is its index after loading and
// triangulation, in file order, 0-based. Degenerate (zero-area) triangles
// keep their ids but are flagged, and nothing ever reports them as hit.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/aabb.h"

namespace rc5d {

// Marks an empty pixel or a ray that hit nothing.
inline constexpr std::uint32_t kNoItem = 0xFFFFFFFFu;

}  // namespace rc5d

namespace rc5d::scene {

using Triangle = std::array<std::uint32_t, 3>;  // indices into Scene::positions

class Scene {
public:
    Scene() = default;
    // Takes the geometry, checks that every index is in range (a
    // programming error otherwise: loaders validate first), flags
    // degenerate triangles, computes the bounds and the hash.
    Scene(std::vector<glm::vec3> positions, std::vector<Triangle> triangles, std::string source);

    [[nodiscard]] const std::string& source() const { return source_; }
    [[nodiscard]] std::span<const glm::vec3> positions() const { return positions_; }
    [[nodiscard]] std::span<const Triangle> triangles() const { return triangles_; }
    [[nodiscard]] std::uint32_t triangle_count() const {
        return static_cast<std::uint32_t>(triangles_.size());
    }
    [[nodiscard]] std::array<glm::vec3, 3> vertices(std::uint32_t id) const {
        const Triangle& t = triangles_[id];
        return {positions_[t[0]], positions_[t[1]], positions_[t[2]]};
    }
    // Zero area: two corners coincide or all three lie on one line,
    // decided exactly (double products of float differences).
    [[nodiscard]] bool is_degenerate(std::uint32_t id) const { return degenerate_[id] != 0; }
    [[nodiscard]] std::uint32_t degenerate_count() const { return degenerate_count_; }
    // Bounds of every corner of every triangle (unused vertices do not count).
    [[nodiscard]] const Aabb& bounds() const { return bounds_; }
    // xxHash64 of the canonical geometry (scene_hash.h); identifies the
    // scene in .rc5d files and reports.
    [[nodiscard]] std::uint64_t hash() const { return hash_; }

private:
    std::string source_;
    std::vector<glm::vec3> positions_;
    std::vector<Triangle> triangles_;
    std::vector<std::uint8_t> degenerate_;
    std::uint32_t degenerate_count_ = 0;
    Aabb bounds_;
    std::uint64_t hash_ = 0;
};

// Whether the triangle a, b, c has zero area, decided exactly.
[[nodiscard]] bool is_zero_area(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c);

// The hash as 16 lower-case hex digits.
[[nodiscard]] std::string hash_hex(std::uint64_t hash);

}  // namespace rc5d::scene
