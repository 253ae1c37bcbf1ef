#include "visibility/root_box.h"

namespace rc5d::visibility {

RootBox root_box(const scene::Scene& scene) {
    const Aabb& b = scene.bounds();
    const glm::dvec3 margin = 1e-3 * glm::dvec3(b.extent()) + 1e-6;
    return {glm::dvec3(b.lo) - margin, glm::dvec3(b.hi) + margin};
}

}  // namespace rc5d::visibility
