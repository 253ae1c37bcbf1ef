// 8-bit RGB images, PNG output (stb_image_write) and the colour maps the
// `render` modes use.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace rc5d::tracer {

struct Rgb {
    std::uint8_t r = 0, g = 0, b = 0;
    bool operator==(const Rgb&) const = default;
};

struct Image {
    int width = 0;
    int height = 0;
    std::vector<Rgb> pixels;  // rows top to bottom

    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h)) {}
    Rgb& at(int x, int y) { return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
    [[nodiscard]] const Rgb& at(int x, int y) const {
        return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)];
    }
};

// The image as PNG bytes (write_files_atomic writes them).
[[nodiscard]] std::vector<std::byte> encode_png(const Image& image);

// A false colour that tells neighbouring ids apart; kNoItem is black.
[[nodiscard]] Rgb id_colour(std::uint32_t id);
// A perceptual ramp from dark blue (0) through red to pale yellow (1).
[[nodiscard]] Rgb heat_colour(double x);
// Grey level for a Lambert factor in [0, 1].
[[nodiscard]] Rgb grey(double x);

}  // namespace rc5d::tracer
