// Shared pieces of the subcommands: option parsing helpers, progress on a
// terminal, thread control. Each subcommand lives in its own file and
// registers itself on the CLI11 app.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/vec3.hpp>

namespace rc5d::app {

// "x,y,z" as three finite numbers; throws kBadInput naming `option`.
[[nodiscard]] glm::dvec3 parse_vec3(std::string_view text, std::string_view option);
// "a,b,..." as exactly `count` finite numbers, `form` naming them
// ("x0,y0,z0,x1,y1,z1"); throws kBadInput naming `option`.
[[nodiscard]] std::vector<double> parse_numbers(std::string_view text, std::string_view option,
                                                std::size_t count, std::string_view form);
// A CLI11 transform for an integer option: decimal digits (a leading '+'
// allowed), within [lo, hi], rewritten without leading zeros. CLI11 alone
// reads "010" as octal 8 and "0x8" as hex, and wraps "-1" to 2^64 - 1 for
// an unsigned option, silently.
[[nodiscard]] CLI::Validator decimal_in(std::uint64_t lo, std::uint64_t hi);
// The largest image side the ray shooters render (the rasteriser's is
// raster::kMaxViewportSize).
inline constexpr int kMaxImageSide = 16384;

// "WxH" with 1 <= W, H <= `max`; throws kBadInput naming `option`, with
// `example` as the form expected ("640x480") and `limit_note` after the
// range where the limit depends on other options.
[[nodiscard]] std::pair<int, int> parse_size(std::string_view text, std::string_view option,
                                             int max, std::string_view example,
                                             std::string_view limit_note = {});
// A CLI11 check that the value is one of `choices`, in our words.
[[nodiscard]] CLI::Validator one_of(std::vector<std::string> choices);
// --backend soft|egl|osmesa and --gl-depth 32f|24, the rasteriser options
// every subcommand that renders takes; `what` says what the backend draws.
void add_backend_options(CLI::App& command, std::string& backend, std::string& gl_depth,
                         std::string_view what);
// A CLI11 transform for a floating-point option: one finite number, in
// the words of our other messages (CLI11's own is "Could not convert").
[[nodiscard]] CLI::Validator finite_number();

// The one-line message for an error CLI11 found in the command line, in
// the project's words (lower case, naming the option and what is allowed).
// `deepest` is the deepest (sub)command that was parsed.
[[nodiscard]] std::string describe_parse_error(const CLI::ParseError& error,
                                               const CLI::App& deepest);

// Progress on stderr, only when stderr is a terminal: "label 42% (time left)".
// Safe to call from many threads; redraws at most a few times a second.
class Progress {
public:
    explicit Progress(std::string label);
    ~Progress();
    void update(std::size_t done, std::size_t total);

private:
    std::string label_;
    bool enabled_;
    std::mutex mutex_;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_draw_;
    bool drawn_ = false;
};

// The subcommands. Each adds its options to `app` and returns the
// subcommand; main runs whichever was chosen.
struct Subcommand {
    CLI::App* command;
    std::function<int()> run;
};
Subcommand add_render_command(CLI::App& app);
Subcommand add_gen_command(CLI::App& app);
Subcommand add_cell_command(CLI::App& app);
Subcommand add_build_command(CLI::App& app);
Subcommand add_info_command(CLI::App& app);
Subcommand add_eval_command(CLI::App& app);

}  // namespace rc5d::app
