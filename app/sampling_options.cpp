#include "app/sampling_options.h"

#include <array>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>

#include "app/cli.h"
#include "common/error.h"

namespace rc5d::app {

namespace {

using visibility::SamplingConfig;

// A field of the config, its option and its value as text.
struct SamplingField {
    std::string_view field;
    std::string_view option;
    std::string (*value)(const SamplingConfig&);
};

std::string number(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return text;
}

// Longer names first, so that rewriting "min_sample_depth" is not taken for
// "sample_depth".
constexpr std::array<SamplingField, 10> kFields = {{
    {"min_sample_depth", "--min-sample-depth",
     [](const SamplingConfig& c) { return std::to_string(c.min_sample_depth); }},
    {"sample_depth_fall", "--sample-depth-fall",
     [](const SamplingConfig& c) { return std::to_string(c.sample_depth_fall); }},
    {"sample_depth", "--sample-depth",
     [](const SamplingConfig& c) { return std::to_string(c.sample_depth); }},
    {"min_resolution", "--min-resolution",
     [](const SamplingConfig& c) { return std::to_string(c.min_resolution); }},
    {"resolution_fall", "--resolution-fall",
     [](const SamplingConfig& c) { return std::to_string(c.resolution_fall); }},
    {"resolution", "--resolution",
     [](const SamplingConfig& c) { return std::to_string(c.resolution); }},
    {"tiles", "--tiles", [](const SamplingConfig& c) { return std::to_string(c.tiles); }},
    {"error_threshold", "--error-threshold",
     [](const SamplingConfig& c) { return number(c.error_threshold); }},
    {"point_depth", "--point-depth",
     [](const SamplingConfig& c) { return std::to_string(c.point_depth); }},
    {"minor_depth_drop", "--minor-depth-drop",
     [](const SamplingConfig& c) { return std::to_string(c.minor_depth_drop); }},
}};

// Every field name in `text` replaced by its option and value, "tiles" by
// "--tiles (4)" (names are whole words of letters and '_').
std::string with_option_names(std::string_view text, const SamplingConfig& config) {
    std::string out;
    std::size_t k = 0;
    const auto word_char = [](char c) { return (c >= 'a' && c <= 'z') || c == '_'; };
    while (k < text.size()) {
        if (!word_char(text[k])) {
            out += text[k++];
            continue;
        }
        std::size_t end = k;
        while (end < text.size() && word_char(text[end])) ++end;
        const std::string_view word = text.substr(k, end - k);
        std::string replaced(word);
        for (const SamplingField& f : kFields) {
            if (word == f.field) replaced = std::string(f.option) + " (" + f.value(config) + ")";
        }
        out += replaced;
        k = end;
    }
    return out;
}

}  // namespace

void add_sampling_options(CLI::App& command, SamplingConfig& config) {
    const CLI::Validator whole = decimal_in(0, std::numeric_limits<int>::max());
    const auto add_int = [&](const char* name, int& field, const std::string& what) {
        command.add_option(name, field, what)->transform(whole)->capture_default_str();
    };
    add_int("--sample-depth", config.sample_depth,
            "Sample depth S at the root: at most (2^S + 1)^2 samples of each kind on an exit "
            "side, 0..10");
    add_int("--min-sample-depth", config.min_sample_depth,
            "The least sample depth any cell samples to (0 still takes the four corners)");
    add_int("--sample-depth-fall", config.sample_depth_fall,
            "Cell levels per step down of the sample depth");
    add_int("--resolution", config.resolution,
            "Pixels per side of a sample at the root: a power of two from --tiles to 4096");
    add_int("--min-resolution", config.min_resolution,
            "The least resolution: a power of two from --tiles to --resolution");
    add_int("--resolution-fall", config.resolution_fall,
            "Cell levels per halving of the resolution");
    add_int("--tiles", config.tiles,
            "Tiles per side of a sample's item lists (a child keeps the tiles inside it): a "
            "power of two, 1..64");
    command
        .add_option("--error-threshold", config.error_threshold,
                    "Error above which a quad of samples splits, in [0, 1]: the share of a "
                    "corner's pixels whose items not all four corners saw")
        ->transform(finite_number())
        ->capture_default_str();
    add_int("--point-depth", config.point_depth,
            "Cell depth from which point-samples dominate (area-samples above it)");
    add_int("--minor-depth-drop", config.minor_depth_drop,
            "How much shallower the other kind of sample goes");
}

void validate_sampling_options(const SamplingConfig& config) {
    try {
        config.validate();
    } catch (const Error& e) {
        // "sampling config: FIELD PROBLEM" (SamplingConfig::validate).
        constexpr std::string_view kSource = "sampling config: ";
        const std::string_view message = e.what();
        if (e.kind() != ErrorKind::kBadInput || !message.starts_with(kSource)) throw;
        const std::string_view rest = message.substr(kSource.size());
        const std::string_view field = rest.substr(0, rest.find(' '));
        for (const SamplingField& f : kFields) {
            if (field != f.field) continue;
            const std::string_view problem =
                rest.size() > field.size() ? rest.substr(field.size() + 1) : std::string_view{};
            throw_bad_input(f.option,
                            with_option_names(problem, config) + ", not " + f.value(config));
        }
        throw;
    }
}

}  // namespace rc5d::app
