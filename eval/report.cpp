#include "eval/report.h"

#include <cstdio>

#include "common/check.h"
#include "scene/camera.h"
#include "tracer/render.h"

namespace rc5d::eval {

namespace {

nlohmann::ordered_json summary_json(const Summary& s) {
    return {{"min", s.min}, {"max", s.max}, {"avg", s.avg}, {"std", s.std}};
}

std::string format(const char* pattern, double x) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, pattern, x);
    return buffer;
}

std::string percent(double share) { return format("%.3f%%", 100.0 * share); }
std::string mrays(double rays_per_second) { return format("%.2f", rays_per_second * 1e-6); }

}  // namespace

nlohmann::ordered_json eval_json(const EvalResult& r) {
    nlohmann::ordered_json j;
    j["rays"] = std::string(ray_kind_name(r.rays));
    j["views"] = r.views;
    j["rays_total"] = r.rays_total;
    j["error"] = summary_json(r.error);
    j["tests_per_ray"] = {{"naive", r.tests_naive}, {"bvh", r.tests_bvh}, {"5d", r.tests_5d}};
    j["speedup_vs_naive"] = {{"bvh", r.speedup_bvh}, {"5d", r.speedup_5d}};
    // DESIGN.md's key: the one-thread figures (the paper's were one
    // processor's); all threads come beside them.
    const auto embree = [](const std::optional<double>& x) {
        return x ? nlohmann::ordered_json(*x) : nlohmann::ordered_json(nullptr);
    };
    j["rays_per_second"] = {{"bvh", r.one_thread.bvh},
                            {"5d", r.one_thread.five_d},
                            {"embree", embree(r.one_thread.embree)}};
    j["rays_per_second_all_threads"] = {{"threads", r.threads},
                                        {"bvh", r.all_threads.bvh},
                                        {"5d", r.all_threads.five_d},
                                        {"embree", embree(r.all_threads.embree)}};
    j["classification_steps_per_ray"] = r.classification_steps;
    nlohmann::ordered_json groups = nlohmann::ordered_json::array();
    for (const GroupError& g : r.groups) {
        groups.push_back({{"rays", g.rays}, {"wrong", g.wrong}, {"error", g.share()}});
    }
    j["groups"] = std::move(groups);
    // The group (view) with the largest error, the first of equals.
    std::size_t worst = 0;
    for (std::size_t g = 1; g < r.groups.size(); ++g) {
        if (r.groups[g].share() > r.groups[worst].share()) worst = g;
    }
    j["worst_group"] = worst;
    return j;
}

std::string eval_markdown(const EvalResult& r) {
    std::string s;
    const std::string kind(ray_kind_name(r.rays));
    s += "Error of 5D ray shooting against the exact reference (the paper's Table 3), " + kind +
         " rays, " + std::to_string(r.groups.size()) + " " +
         (r.rays == RayKind::kRandom ? "batches" : "views") + ", " +
         std::to_string(r.rays_total) + " rays:\n\n";
    s += "| Min. | Max. | Ave. | St. Dev. |\n|---:|---:|---:|---:|\n";
    s += "| " + percent(r.error.min) + " | " + percent(r.error.max) + " | " +
         percent(r.error.avg) + " | " + percent(r.error.std) + " |\n\n";
    s += "Ray shooting (the paper's Table 4; speed-up: naive's tests per ray over each's):\n\n";
    s += "| | Int/Ray | x Speedup | Mrays/s, 1 thread | Mrays/s, " +
         std::to_string(r.threads) + " threads |\n|---|---:|---:|---:|---:|\n";
    s += "| naive | " + format("%.0f", r.tests_naive) + " | 1 | | |\n";
    s += "| BVH | " + format("%.2f", r.tests_bvh) + " | " + format("%.2f", r.speedup_bvh) + " | " +
         mrays(r.one_thread.bvh) + " | " + mrays(r.all_threads.bvh) + " |\n";
    s += "| 5D | " + format("%.2f", r.tests_5d) + " | " + format("%.2f", r.speedup_5d) + " | " +
         mrays(r.one_thread.five_d) + " | " + mrays(r.all_threads.five_d) + " |\n";
    if (r.one_thread.embree && r.all_threads.embree) {
        s += "| Embree | | | " + mrays(*r.one_thread.embree) + " | " + mrays(*r.all_threads.embree) +
             " |\n";
    }
    s += "\n5D: " + format("%.1f", r.classification_steps) +
         " classification steps per ray (one comparison each).\n";
    return s;
}

tracer::Image difference_picture(const scene::Scene& scene, const scene::Viewpoint& view,
                                 int width, int height, const GroupAnswers& answers,
                                 RayKind kind) {
    RC5D_CHECK(kind != RayKind::kRandom);
    const std::size_t pixels = std::size_t(width) * std::size_t(height);
    const scene::PinholeCamera camera(view, width, height);
    // The primary picture: the rays themselves (primary) or what they
    // bounced from (diffuse).
    const std::vector<std::uint32_t>& reference_primary =
        kind == RayKind::kPrimary ? answers.reference : answers.primary_reference;
    RC5D_CHECK_EQ(reference_primary.size(), pixels);
    std::vector<std::uint32_t> five_d_primary = reference_primary;
    std::vector<std::uint8_t> wrong(pixels, 0);
    for (std::size_t i = 0; i < answers.reference.size(); ++i) {
        const std::uint32_t p = answers.pixel[i];
        if (kind == RayKind::kPrimary) five_d_primary[p] = answers.five_d[i];
        if (answers.reference[i] != answers.five_d[i]) wrong[p] = 1;
    }
    const tracer::Image left = tracer::shade_image(scene, camera, reference_primary);
    const tracer::Image right = tracer::shade_image(scene, camera, five_d_primary);
    constexpr int kGap = 4;
    tracer::Image out(2 * width + kGap, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t p = std::size_t(y) * std::size_t(width) + std::size_t(x);
            out.at(x, y) = left.at(x, y);
            out.at(width + kGap + x, y) = wrong[p] ? tracer::Rgb{255, 0, 255} : right.at(x, y);
        }
        for (int x = width; x < width + kGap; ++x) out.at(x, y) = tracer::Rgb{255, 255, 255};
    }
    return out;
}

}  // namespace rc5d::eval
