#include "app/cli.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "common/text.h"

namespace rc5d::app {

glm::dvec3 parse_vec3(std::string_view text, std::string_view option) {
    double v[3];
    std::size_t start = 0;
    for (int k = 0; k < 3; ++k) {
        const std::size_t comma = text.find(',', start);
        const bool last = k == 2;
        if (last != (comma == std::string_view::npos)) {
            throw_bad_input(option, "expected three numbers x,y,z, not " + text::quote(text));
        }
        const std::string_view part = text.substr(start, last ? text.npos : comma - start);
        const std::optional<double> value = text::parse_double(part);
        if (!value || !std::isfinite(*value)) {
            throw_bad_input(
                option, text::quote(part) + " in " + text::quote(text) + " is not a finite number");
        }
        v[k] = *value;
        start = comma + 1;
    }
    return {v[0], v[1], v[2]};
}

CLI::Validator decimal_in(std::uint64_t lo, std::uint64_t hi) {
    const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            std::string_view digits = text;
            if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
            std::uint64_t value = 0;
            const auto [end, error] =
                std::from_chars(digits.data(), digits.data() + digits.size(), value);
            if (digits.empty() || error == std::errc::invalid_argument ||
                end != digits.data() + digits.size()) {
                return "expected a whole number in decimal, not " + text::quote(text);
            }
            if (error == std::errc::result_out_of_range || value < lo || value > hi) {
                return "must be in " + range + ", not " + text::quote(text);
            }
            text = std::to_string(value);
            return {};
        },
        "");
}

std::pair<int, int> parse_size(std::string_view text, std::string_view option, int max) {
    const std::size_t x = text.find_first_of("xX");
    if (x == std::string_view::npos) {
        throw_bad_input(option, "expected WIDTHxHEIGHT such as 640x480, not " + text::quote(text));
    }
    const std::optional<std::int64_t> w = text::parse_int(text.substr(0, x));
    const std::optional<std::int64_t> h = text::parse_int(text.substr(x + 1));
    if (!w || !h) {
        throw_bad_input(option, "expected WIDTHxHEIGHT such as 640x480, not " + text::quote(text));
    }
    if (*w < 1 || *h < 1 || *w > max || *h > max) {
        throw_bad_input(option, "width and height must be between 1 and " + std::to_string(max) +
                                    ", not " + text::quote(text));
    }
    return {static_cast<int>(*w), static_cast<int>(*h)};
}

Progress::Progress(std::string label)
    : label_(std::move(label)),
      enabled_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
    if (drawn_) std::fprintf(stderr, "\r\033[K");
}

void Progress::update(std::size_t done, std::size_t total) {
    if (!enabled_ || total == 0) return;
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    // Nothing for the first second: quick jobs stay quiet.
    if (now - start_ < std::chrono::seconds(1)) return;
    if (drawn_ && now - last_draw_ < std::chrono::milliseconds(200) && done < total) return;
    last_draw_ = now;
    drawn_ = true;
    const double fraction = double(done) / double(total);
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double left = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "\r\033[K%s %3.0f%% (%zu/%zu, %.0f s left)", label_.c_str(),
                 100.0 * fraction, done, total, left);
    std::fflush(stderr);
}

}  // namespace rc5d::app
