#include "app/cli.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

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

std::vector<double> parse_numbers(std::string_view text, std::string_view option, std::size_t count,
                                  std::string_view form) {
    static constexpr const char* kWords[] = {"no", "one", "two", "three", "four", "five", "six"};
    const std::string how_many = count < std::size(kWords) ? kWords[count] : std::to_string(count);
    const std::string expected =
        "expected " + how_many + " numbers " + std::string(form) + ", not " + text::quote(text);
    std::vector<double> values;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        const std::string_view part =
            text.substr(start, comma == text.npos ? text.npos : comma - start);
        if (values.size() == count) throw_bad_input(option, expected);
        const std::optional<double> value = text::parse_double(part);
        if (!value && part.empty()) throw_bad_input(option, expected);
        if (!value || !std::isfinite(*value)) {
            throw_bad_input(
                option, text::quote(part) + " in " + text::quote(text) + " is not a finite number");
        }
        values.push_back(*value);
        if (comma == text.npos) break;
        start = comma + 1;
    }
    if (values.size() != count) throw_bad_input(option, expected);
    return values;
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

std::pair<int, int> parse_size(std::string_view text, std::string_view option, int max,
                               std::string_view example, std::string_view limit_note) {
    const std::string form =
        "expected two whole numbers joined by 'x', such as " + std::string(example) + ", not ";
    const std::size_t x = text.find_first_of("xX");
    if (x == std::string_view::npos) throw_bad_input(option, form + text::quote(text));
    const std::optional<std::int64_t> w = text::parse_int(text.substr(0, x));
    const std::optional<std::int64_t> h = text::parse_int(text.substr(x + 1));
    if (!w || !h) throw_bad_input(option, form + text::quote(text));
    if (*w < 1 || *h < 1 || *w > max || *h > max) {
        std::string range = "both must be between 1 and " + std::to_string(max);
        if (!limit_note.empty()) range += " " + std::string(limit_note);
        throw_bad_input(option, range + ", not " + text::quote(text));
    }
    return {static_cast<int>(*w), static_cast<int>(*h)};
}

void add_backend_options(CLI::App& command, std::string& backend, std::string& gl_depth,
                         std::string_view what) {
    command
        .add_option("--backend", backend,
                    std::string(what) + ": soft (ours), egl or osmesa (OpenGL)")
        ->check(one_of({"soft", "egl", "osmesa"}))
        ->capture_default_str();
    command
        .add_option("--gl-depth", gl_depth,
                    "Depth buffer of --backend egl|osmesa: 32f (reversed float, as a GPU at its "
                    "most precise) or 24 (classic fixed point)")
        ->check(one_of({"32f", "24"}))
        ->capture_default_str();
}

CLI::Validator one_of(std::vector<std::string> choices) {
    std::string list;
    for (const std::string& c : choices) list += (list.empty() ? "" : ", ") + c;
    return CLI::Validator(
        [choices = std::move(choices), list](std::string& text) -> std::string {
            for (const std::string& c : choices) {
                if (text == c) return {};
            }
            return "must be one of " + list + ", not " + text::quote(text);
        },
        "");
}

CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            const std::optional<double> value = text::parse_double(text);
            if (!value || !std::isfinite(*value)) {
                return "expected a finite number, not " + text::quote(text);
            }
            return {};
        },
        "");
}

namespace {

// What CLI11 put after "NAME: " in its message, or the whole message.
std::pair<std::string, std::string> split_name(const std::string& message) {
    const std::size_t colon = message.find(": ");
    if (colon == std::string::npos) return {"", message};
    return {message.substr(0, colon), message.substr(colon + 2)};
}

std::string lower_first(std::string text) {
    if (!text.empty() && text[0] >= 'A' && text[0] <= 'Z') text[0] = char(text[0] - 'A' + 'a');
    return text;
}

std::string subcommand_names(const CLI::App& app) {
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
        names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    return names;
}

// "unknown option '--bogus'", "unexpected argument 'x'".
std::string describe_extras(const std::vector<std::string>& extras) {
    std::string options, arguments;
    for (const std::string& e : extras) {
        std::string& list = !e.empty() && e[0] == '-' ? options : arguments;
        list += (list.empty() ? "" : ", ") + text::quote(e);
    }
    std::string out;
    if (!options.empty()) out = "unknown option " + options;
    if (!arguments.empty()) {
        out += (out.empty() ? "" : "; ") + std::string("unexpected argument ") + arguments;
    }
    return out;
}

}  // namespace

std::string describe_parse_error(const CLI::ParseError& error, const CLI::App& deepest) {
    const std::string message = error.what();
    const std::vector<std::string> extras = deepest.remaining();
    if (dynamic_cast<const CLI::RequiredError*>(&error) != nullptr) {
        if (deepest.get_require_subcommand_min() > 0 && deepest.get_subcommands().empty()) {
            const std::string names = subcommand_names(deepest);
            if (!extras.empty() && extras[0][0] != '-') {
                return "unknown subcommand " + text::quote(extras[0]) + ": choose one of " + names;
            }
            if (!extras.empty()) {
                return describe_extras(extras) + "; a subcommand comes first: one of " + names;
            }
            return "a subcommand is required: one of " + names;
        }
        for (const CLI::Option* option : deepest.get_options()) {
            if (option->get_required() && option->count() == 0) {
                return option->get_name(false, true) +
                       " is required: " + lower_first(option->get_description());
            }
        }
        return lower_first(message);
    }
    if (dynamic_cast<const CLI::ExtrasError*>(&error) != nullptr && !extras.empty()) {
        return describe_extras(extras);
    }
    const auto [name, rest] = split_name(message);
    const CLI::Option* option = name.empty() ? nullptr : deepest.get_option_no_throw(name);
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&error) != nullptr && option != nullptr) {
        if (option->count() > 1) {
            return name + ": given " + std::to_string(option->count()) + " times; give it once";
        }
        return name + ": needs a value";
    }
    if (dynamic_cast<const CLI::ConversionError*>(&error) != nullptr) {
        // "Could not convert: NAME = VALUE"; our typed options have transforms
        // that take only what converts, so this is a flag given a value.
        const std::size_t equals = message.find(" = ");
        const std::size_t colon = message.find(": ");
        if (equals != std::string::npos && colon != std::string::npos && colon < equals) {
            const std::string flag = message.substr(colon + 2, equals - colon - 2);
            return flag + ": takes no value, not " + text::quote(message.substr(equals + 3));
        }
    }
    return lower_first(message);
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
