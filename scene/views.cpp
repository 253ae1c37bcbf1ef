#include "scene/views.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "common/check.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/text.h"

namespace rc5d::scene {

namespace {

bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

double largest_component(const glm::dvec3& v) {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

}  // namespace

glm::dvec3 unit_vector(const glm::dvec3& v) {
    const double largest = largest_component(v);
    if (!(largest > 0.0)) return glm::dvec3(0.0);
    if (largest > 1e100 || largest < 1e-100) return glm::normalize(v / largest);
    return glm::normalize(v);
}

std::string viewpoint_problem(const Viewpoint& view) {
    if (!finite(view.position)) return "the position is not finite";
    if (!finite(view.direction)) return "the view direction is not finite";
    if (!finite(view.up)) return "the up vector is not finite";
    if (!std::isfinite(view.fovy_degrees)) return "the field of view is not finite";
    if (!(largest_component(view.position) <= double(std::numeric_limits<float>::max()))) {
        return "the position lies beyond the float range of the rays";
    }
    if (!(largest_component(view.direction) > 0.0)) return "the view direction has zero length";
    if (!(largest_component(view.up) > 0.0)) return "the up vector has zero length";
    // The sine of the angle between them; below 1e-6 the camera's
    // orientation around the view direction is lost in rounding.
    const double sine = glm::length(glm::cross(unit_vector(view.direction), unit_vector(view.up)));
    if (!(sine > 1e-6)) return "the up vector is parallel to the view direction";
    if (!(view.fovy_degrees > 0.0 && view.fovy_degrees < 180.0)) {
        return "the field of view must be between 0 and 180 degrees, not " +
               std::to_string(view.fovy_degrees);
    }
    return {};
}

std::vector<Viewpoint> parse_views(std::string_view bytes, const std::string& source) {
    const std::size_t start = text::check_text(bytes, source);
    std::vector<Viewpoint> views;
    std::vector<std::string_view> tokens;
    text::for_each_line(bytes.substr(start), [&](const text::Line& line) {
        text::split_tokens(line.text, tokens);
        if (tokens.empty()) return;
        auto fail = [&](const std::string& what) {
            if (line.ends_file_unterminated) {
                throw_bad_input(source, line.number,
                                "the file ends inside this line (truncated?): " + what);
            }
            throw_bad_input(source, line.number, what);
        };
        if (tokens.size() != 10) {
            fail("a view has 10 numbers (px py pz dx dy dz ux uy uz fovy), this line has " +
                 std::to_string(tokens.size()));
        }
        double numbers[10];
        for (std::size_t i = 0; i < 10; ++i) {
            const std::optional<double> value = text::parse_double(tokens[i]);
            if (!value) fail(text::quote(tokens[i]) + " is not a number");
            if (!std::isfinite(*value)) fail(text::quote(tokens[i]) + " is not a finite number");
            numbers[i] = *value;
        }
        Viewpoint view;
        view.position = {numbers[0], numbers[1], numbers[2]};
        view.direction = {numbers[3], numbers[4], numbers[5]};
        view.up = {numbers[6], numbers[7], numbers[8]};
        view.fovy_degrees = numbers[9];
        if (std::string problem = viewpoint_problem(view); !problem.empty()) fail(problem);
        views.push_back(view);
    });
    if (views.empty()) throw_bad_input(source, "no views in the file");
    return views;
}

std::vector<Viewpoint> load_views(const std::filesystem::path& path) {
    return parse_views(read_text_file(path), path.string());
}

namespace {

void append_number(std::string& out, double value) {
    char buffer[32];
    const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
    RC5D_CHECK(error == std::errc());
    out.append(buffer, end);
}

}  // namespace

std::string format_views(std::span<const Viewpoint> views, std::string_view header) {
    std::string out;
    text::for_each_line(header, [&](const text::Line& line) {
        out += "# ";
        out += line.text;
        out += '\n';
    });
    for (const Viewpoint& v : views) {
        const double numbers[10] = {v.position.x,  v.position.y,  v.position.z, v.direction.x,
                                    v.direction.y, v.direction.z, v.up.x,       v.up.y,
                                    v.up.z,        v.fovy_degrees};
        for (int i = 0; i < 10; ++i) {
            if (i > 0) out += ' ';
            append_number(out, numbers[i]);
        }
        out += '\n';
    }
    return out;
}

}  // namespace rc5d::scene
