// rc5d-cpu: the command line (DESIGN.md, "The command line (contract)").
// Exit codes: 0 success, 2 bad usage or bad input (one line on stderr naming
// the input), 1 any other failure.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <vector>

#include "app/cli.h"
#include "common/error.h"
#include "common/version.h"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// CLI11 messages may span lines; the contract is one line.
std::string one_line(std::string text) {
    for (char& c : text) {
        if (c == '\n' || c == '\r') c = ' ';
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text;
}

// The deepest (sub)command the command line chose.
const CLI::App& deepest_parsed(const CLI::App& app) {
    for (const CLI::App* sub : app.get_subcommands()) return deepest_parsed(*sub);
    return app;
}

int run(int argc, char** argv) {
    CLI::App app(
        "rc5d-cpu: ray shooting through a 5D ray-space visibility preprocess "
        "(Sharpe et al. 2003), on the CPU",
        "rc5d-cpu");
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("rc5d-cpu ") + rc5d::kVersionString);
    std::vector<rc5d::app::Subcommand> commands = {
        rc5d::app::add_build_command(app), rc5d::app::add_info_command(app),
        rc5d::app::add_render_command(app), rc5d::app::add_eval_command(app),
        rc5d::app::add_cell_command(app),
        rc5d::app::add_gen_command(app)};
    std::string chosen = "rc5d-cpu";
    try {
        app.parse(argc, argv);
        for (const CLI::App* a = &app; !a->get_subcommands().empty();) {
            a = a->get_subcommands().front();
            chosen += " " + a->get_name();
        }
        for (const auto& c : commands) {
            if (c.command->parsed()) return c.run();
        }
        return kExitBadInput;
    } catch (const CLI::CallForHelp&) {
        std::fputs(deepest_parsed(app).help().c_str(), stdout);
        return 0;
    } catch (const CLI::CallForVersion&) {
        std::printf("rc5d-cpu %s\n", rc5d::kVersionString);
        return 0;
    } catch (const CLI::ParseError& e) {
        std::string where = "rc5d-cpu";
        for (const CLI::App* a = &app; !a->get_subcommands().empty();) {
            a = a->get_subcommands().front();
            where += " " + a->get_name();
        }
        const std::string what = rc5d::app::describe_parse_error(e, deepest_parsed(app));
        std::fprintf(stderr, "%s: %s (see %s --help)\n", where.c_str(), one_line(what).c_str(),
                     where.c_str());
        return kExitBadInput;
    } catch (const rc5d::Error& e) {
        std::fprintf(stderr, "%s: %s\n", chosen.c_str(), one_line(e.what()).c_str());
        return e.kind() == rc5d::ErrorKind::kBadInput ? kExitBadInput : kExitFailure;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "%s: out of memory\n", chosen.c_str());
        return kExitFailure;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", chosen.c_str(), one_line(e.what()).c_str());
        return kExitFailure;
    }
}

}  // namespace

int main(int argc, char** argv) {
    const int code = run(argc, argv);
    // What went to stdout (--info, --help, a report) counts as output too: a
    // write that failed (a full disk, /dev/full, a closed descriptor) is a
    // failure, not a silent success.
    errno = 0;
    const bool flushed = std::fflush(stdout) == 0;
    const int error = errno;
    if (!flushed || std::ferror(stdout) != 0) {
        std::fprintf(stderr, "rc5d-cpu: cannot write to standard output: %s\n",
                     error != 0 ? std::strerror(error) : "write error");
        return code == 0 ? kExitFailure : code;
    }
    return code;
}
