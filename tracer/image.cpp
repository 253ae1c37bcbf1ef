#include "tracer/image.h"

#include <algorithm>
#include <cmath>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "common/check.h"
#include "scene/scene.h"

namespace rc5d::tracer {

namespace {

void append_bytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<std::byte>*>(context);
    const auto* bytes = static_cast<const std::byte*>(data);
    out->insert(out->end(), bytes, bytes + size);
}

std::uint8_t to_byte(double x) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0));
}

}  // namespace

std::vector<std::byte> encode_png(const Image& image) {
    static_assert(sizeof(Rgb) == 3);
    RC5D_CHECK(image.width > 0 && image.height > 0);
    std::vector<std::byte> png;
    const int ok = stbi_write_png_to_func(append_bytes, &png, image.width, image.height, 3,
                                          image.pixels.data(), image.width * 3);
    RC5D_CHECK(ok != 0);
    return png;
}

Rgb id_colour(std::uint32_t id) {
    if (id == kNoItem) return {};
    // A multiplicative hash scatters consecutive ids over the hue circle.
    std::uint32_t h = id * 0x9E3779B1u;
    h ^= h >> 15;
    h *= 0x85EBCA77u;
    h ^= h >> 13;
    const double hue = double(h & 0xFFFFu) / 65536.0 * 6.0;
    const double sat = 0.55 + 0.4 * double((h >> 16) & 0xFFu) / 255.0;
    const double val = 0.65 + 0.35 * double((h >> 24) & 0xFFu) / 255.0;
    const int sector = static_cast<int>(hue);
    const double f = hue - sector;
    const double p = val * (1 - sat), q = val * (1 - sat * f), t = val * (1 - sat * (1 - f));
    double r, g, b;
    switch (sector) {
        case 0:
            r = val, g = t, b = p;
            break;
        case 1:
            r = q, g = val, b = p;
            break;
        case 2:
            r = p, g = val, b = t;
            break;
        case 3:
            r = p, g = q, b = val;
            break;
        case 4:
            r = t, g = p, b = val;
            break;
        default:
            r = val, g = p, b = q;
            break;
    }
    return {to_byte(r), to_byte(g), to_byte(b)};
}

Rgb heat_colour(double x) {
    // Control points of an "inferno"-like ramp, linearly interpolated.
    static constexpr double kRamp[][3] = {
        {0.00, 0.00, 0.02}, {0.16, 0.04, 0.36}, {0.45, 0.07, 0.43}, {0.73, 0.21, 0.33},
        {0.93, 0.41, 0.14}, {0.98, 0.69, 0.10}, {0.99, 1.00, 0.64}};
    constexpr int kLast = 6;
    const double s = std::clamp(x, 0.0, 1.0) * kLast;
    const int i = std::min(static_cast<int>(s), kLast - 1);
    const double f = s - i;
    return {to_byte(kRamp[i][0] + f * (kRamp[i + 1][0] - kRamp[i][0])),
            to_byte(kRamp[i][1] + f * (kRamp[i + 1][1] - kRamp[i][1])),
            to_byte(kRamp[i][2] + f * (kRamp[i + 1][2] - kRamp[i][2]))};
}

Rgb grey(double x) {
    const std::uint8_t v = to_byte(x);
    return {v, v, v};
}

}  // namespace rc5d::tracer
