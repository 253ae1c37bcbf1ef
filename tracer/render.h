// Primary-ray pictures: trace every pixel of a pinhole camera, then turn
// the item image into a picture (`render --mode shade|ids|cost`).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "scene/camera.h"
#include "scene/scene.h"
#include "tracer/accelerator.h"
#include "tracer/image.h"

namespace rc5d::tracer {

// Per pixel, rows top to bottom: the nearest triangle (kNoItem for a miss),
// its distance and the triangle tests the ray took.
struct PrimaryImage {
    int width = 0;
    int height = 0;
    std::vector<std::uint32_t> ids;
    std::vector<float> t;
    std::vector<std::uint32_t> tests;
};

// Called with (rows done, rows in all) from whichever thread finished a row.
using ProgressFn = std::function<void(std::size_t, std::size_t)>;

// Rows are traced in parallel; the result does not depend on the thread count.
[[nodiscard]] PrimaryImage trace_primary(const Accelerator& accelerator,
                                         const scene::PinholeCamera& camera,
                                         const ProgressFn& progress = {});

// Headlight Lambert shading by the geometric normal: |cos| between the
// pixel's ray and the hit triangle's normal. Misses are dark blue-grey.
[[nodiscard]] Image shade_image(const scene::Scene& scene, const scene::PinholeCamera& camera,
                                std::span<const std::uint32_t> ids);
[[nodiscard]] Image ids_image(int width, int height, std::span<const std::uint32_t> ids);
// A heat map of per-pixel cost, 0 .. `scale` (values above saturate).
[[nodiscard]] Image cost_image(int width, int height, std::span<const std::uint32_t> costs,
                               std::uint32_t scale);

}  // namespace rc5d::tracer
