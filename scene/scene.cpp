#include "scene/scene.h"

#include <xxhash.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <utility>

#include "common/check.h"

namespace rc5d::scene {

static_assert(std::endian::native == std::endian::little,
              "the scene hash and file formats assume a little-endian machine");
static_assert(sizeof(glm::vec3) == 12 && sizeof(Triangle) == 12);

namespace {

// a*b == c*d, decided exactly: a product of doubles is its rounded value plus
// an exact remainder (fma), and that pair is unique for the exact product.
bool products_equal(double a, double b, double c, double d) {
    const double p = a * b, q = c * d;
    return p == q && std::fma(a, b, -p) == std::fma(c, d, -q);
}

}  // namespace

bool is_zero_area(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    // The edge vectors are float differences, exact in double unless two
    // coordinates of one triangle are more than 2^29 apart in magnitude
    // (never in a real scene); the cross product is then decided exactly.
    const double e1x = double(b.x) - a.x, e1y = double(b.y) - a.y, e1z = double(b.z) - a.z;
    const double e2x = double(c.x) - a.x, e2y = double(c.y) - a.y, e2z = double(c.z) - a.z;
    return products_equal(e1y, e2z, e1z, e2y) && products_equal(e1z, e2x, e1x, e2z) &&
           products_equal(e1x, e2y, e1y, e2x);
}

namespace {

// Canonical bytes: a version tag, the counts, then positions and indices
// as little-endian float32 / uint32, exactly as stored.
std::uint64_t hash_geometry(std::span<const glm::vec3> positions,
                            std::span<const Triangle> triangles) {
    XXH64_state_t* state = XXH64_createState();
    RC5D_CHECK(state != nullptr);
    XXH64_reset(state, 0);
    const char tag[8] = {'r', 'c', '5', 'd', 's', 'c', 'n', '1'};
    const std::uint64_t counts[2] = {positions.size(), triangles.size()};
    XXH64_update(state, tag, sizeof tag);
    XXH64_update(state, counts, sizeof counts);
    XXH64_update(state, positions.data(), positions.size_bytes());
    XXH64_update(state, triangles.data(), triangles.size_bytes());
    const std::uint64_t hash = XXH64_digest(state);
    XXH64_freeState(state);
    return hash;
}

}  // namespace

Scene::Scene(std::vector<glm::vec3> positions, std::vector<Triangle> triangles, std::string source)
    : source_(std::move(source)),
      positions_(std::move(positions)),
      triangles_(std::move(triangles)),
      degenerate_(triangles_.size(), 0) {
    RC5D_CHECK_LT(triangles_.size(), std::size_t{kNoItem});
    for (std::size_t id = 0; id < triangles_.size(); ++id) {
        const Triangle& t = triangles_[id];
        for (std::uint32_t index : t) {
            RC5D_CHECK_LT(index, positions_.size());
            bounds_.extend(positions_[index]);
        }
        if (is_zero_area(positions_[t[0]], positions_[t[1]], positions_[t[2]])) {
            degenerate_[id] = 1;
            ++degenerate_count_;
        }
    }
    hash_ = hash_geometry(positions_, triangles_);
}

std::string hash_hex(std::uint64_t hash) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
    return text;
}

}  // namespace rc5d::scene
