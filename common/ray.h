// A ray: origin, direction (not necessarily unit length), interval.
// DESIGN.md, Conventions. A hit at parameter t is accepted when
// tmin <= t <= tmax.
#pragma once

#include <limits>

#include <glm/vec3.hpp>

namespace rc5d {

struct Ray {
    glm::vec3 org{0.0f};
    glm::vec3 dir{0.0f, 0.0f, 1.0f};
    float tmin = 0.0f;
    float tmax = std::numeric_limits<float>::infinity();
};

}  // namespace rc5d
