// Shooting rays through a scene's 5D visibility tree with the rc5d library.
//
//   rc5d_shoot SCENE.obj TREE.rc5d VIEWS.views [VIEW]
//       the primary rays of a small pinhole picture from view VIEW (default
//       0) of the views file, drawn in ASCII, and what they cost;
//   rc5d_shoot SCENE.obj TREE.rc5d --ray OX OY OZ DX DY DZ
//       one ray, its hit.
//
// Make the inputs with the rc5d-cpu command:
//   rc5d-cpu gen rooms --rooms 1x1 -o rooms.obj      (also writes rooms.views)
//   rc5d-cpu build rooms.obj -o rooms.rc5d --max-depth 4
//
// Exit status: 0, or 2 with the library's message for bad input (and bad
// usage), 1 for any other failure.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include <rc5d/rc5d.h>

namespace {

constexpr int kWidth = 64;   // characters
constexpr int kHeight = 24;  // lines; a character is about twice as tall as wide

int usage() {
    std::fprintf(stderr,
                 "usage: rc5d_shoot SCENE.obj TREE.rc5d VIEWS.views [VIEW]\n"
                 "       rc5d_shoot SCENE.obj TREE.rc5d --ray OX OY OZ DX DY DZ\n");
    return 2;
}

float parse_float(const char* text) {
    char* end = nullptr;
    const float value = std::strtof(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(value)) {
        rc5d::throw_bad_input("--ray", std::string("not a finite number: '") + text + "'");
    }
    return value;
}

void print_stats(const rc5d::ShootStats& stats, std::size_t hits) {
    const double rays = static_cast<double>(stats.rays);
    std::printf("rays %llu  hits %zu  triangle tests/ray %.2f  classification steps/ray %.2f\n",
                static_cast<unsigned long long>(stats.rays), hits,
                static_cast<double>(stats.triangle_tests) / rays,
                static_cast<double>(stats.classification_steps) / rays);
}

// Headlight shading: how squarely the ray meets the triangle it hit.
char shade(const rc5d::Scene& scene, const rc5d::Ray& ray, const rc5d::Hit& hit) {
    static constexpr char kRamp[] = " .:-=+*#%@";
    if (!hit.hit()) return ' ';
    const auto [a, b, c] = scene.vertices(hit.id);
    const glm::vec3 normal = glm::normalize(glm::cross(b - a, c - a));
    const float facing = std::abs(glm::dot(normal, glm::normalize(ray.dir)));
    const int level = 1 + static_cast<int>(facing * 8.999f);  // 1..9: a hit is never blank
    return kRamp[level];
}

int shoot_picture(const rc5d::Scene& scene, const rc5d::VisibilityTree& tree,
                  const rc5d::Viewpoint& view) {
    const rc5d::PinholeCamera camera(view, kWidth, kHeight * 2);
    std::vector<rc5d::Ray> rays;
    for (int j = 0; j < kHeight; ++j) {
        for (int i = 0; i < kWidth; ++i) rays.push_back(camera.ray(i, 2 * j + 1));
    }
    std::vector<rc5d::Hit> hits(rays.size());
    rc5d::ShootStats stats;
    tree.intersect(std::span<const rc5d::Ray>(rays), std::span<rc5d::Hit>(hits), &stats);

    std::size_t hit_count = 0;
    for (int j = 0; j < kHeight; ++j) {
        std::string line;
        for (int i = 0; i < kWidth; ++i) {
            const std::size_t k = static_cast<std::size_t>(j * kWidth + i);
            hit_count += hits[k].hit() ? 1 : 0;
            line += shade(scene, rays[k], hits[k]);
        }
        std::printf("|%s|\n", line.c_str());
    }
    print_stats(stats, hit_count);
    return 0;
}

int shoot_one(const rc5d::VisibilityTree& tree, char** numbers) {
    rc5d::Ray ray;
    ray.org = {parse_float(numbers[0]), parse_float(numbers[1]), parse_float(numbers[2])};
    ray.dir = {parse_float(numbers[3]), parse_float(numbers[4]), parse_float(numbers[5])};
    rc5d::ShootStats stats;
    const rc5d::Hit hit = tree.intersect(ray, &stats);
    if (hit.hit()) {
        std::printf("hit triangle %u at t %.9g (u %.6g, v %.6g)\n", hit.id, hit.t, hit.u, hit.v);
    } else {
        std::printf("miss\n");
    }
    print_stats(stats, hit.hit() ? 1 : 0);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const bool one_ray = argc == 10 && std::string(argv[3]) == "--ray";
    if (!one_ray && (argc < 4 || argc > 5)) return usage();
    try {
        const rc5d::Scene scene = rc5d::load_scene(argv[1]);
        const rc5d::VisibilityTree tree = rc5d::load_tree(scene, argv[2]);
        std::printf("%s: %u triangles; %s: %zu nodes, %zu candidate lists (rc5d %s)\n", argv[1],
                    scene.triangle_count(), argv[2], tree.tree().nodes.size(),
                    tree.tree().lists.size(), rc5d::kVersionString);
        if (one_ray) return shoot_one(tree, argv + 4);

        const std::vector<rc5d::Viewpoint> views = rc5d::load_views(argv[3]);
        std::size_t view = 0;
        if (argc == 5) {
            char* end = nullptr;
            view = std::strtoul(argv[4], &end, 10);
            if (end == argv[4] || *end != '\0' || view >= views.size()) {
                rc5d::throw_bad_input(argv[3], "has no view '" + std::string(argv[4]) + "'");
            }
        }
        return shoot_picture(scene, tree, views[view]);
    } catch (const rc5d::Error& e) {
        std::fprintf(stderr, "rc5d_shoot: %s\n", e.what());
        return e.kind() == rc5d::ErrorKind::kBadInput ? 2 : 1;
    }
}
