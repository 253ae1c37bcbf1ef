// The ray shooters `render` and `eval` compare, behind one interface.
#pragma once

#include <memory>
#include <string_view>

#include "common/ray.h"
#include "scene/scene.h"
#include "tracer/bvh.h"
#include "tracer/hit.h"

namespace rc5d::tracer {

class Accelerator {
public:
    virtual ~Accelerator() = default;
    [[nodiscard]] virtual std::string_view name() const = 0;
    // Thread-safe: many threads shoot through one accelerator at once.
    [[nodiscard]] virtual Hit closest_hit(const Ray& ray, RayStats* stats) const = 0;
};

// Every triangle for every ray.
class NaiveAccelerator final : public Accelerator {
public:
    explicit NaiveAccelerator(const scene::Scene& scene) : scene_(scene) {}
    [[nodiscard]] std::string_view name() const override { return "naive"; }
    [[nodiscard]] Hit closest_hit(const Ray& ray, RayStats* stats) const override;

private:
    const scene::Scene& scene_;
};

class BvhAccelerator final : public Accelerator {
public:
    explicit BvhAccelerator(const scene::Scene& scene, const BvhConfig& config = {})
        : bvh_(scene, config) {}
    [[nodiscard]] std::string_view name() const override { return "bvh"; }
    [[nodiscard]] Hit closest_hit(const Ray& ray, RayStats* stats) const override {
        return bvh_.closest_hit(ray, stats);
    }
    [[nodiscard]] const Bvh& bvh() const { return bvh_; }

private:
    Bvh bvh_;
};

}  // namespace rc5d::tracer
