// rc5d-cpu: the command line (DESIGN.md, "The command line (contract)").
// Exit codes: 0 success, 2 bad usage or bad input (one line on stderr naming
// the input), 1 any other failure.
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

}  // namespace

int main(int argc, char** argv) {
    CLI::App app(
        "rc5d-cpu: ray shooting through a 5D ray-space visibility preprocess "
        "(Sharpe et al. 2003), on the CPU",
        "rc5d-cpu");
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("rc5d-cpu ") + rc5d::kVersionString);
    std::vector<rc5d::app::Subcommand> commands = {rc5d::app::add_render_command(app),
                                                   rc5d::app::add_gen_command(app)};
    const char* chosen = "rc5d-cpu";
    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        std::string names;
        for (const auto& c : commands) {
            known = known || c.command->get_name() == argv[1];
            names += (names.empty() ? "" : ", ") + c.command->get_name();
        }
        if (!known) {
            std::fprintf(stderr, "rc5d-cpu: unknown subcommand '%s' (choose one of %s)\n", argv[1],
                         names.c_str());
            return kExitBadInput;
        }
    }
    try {
        app.parse(argc, argv);
        for (const auto& c : commands) {
            if (c.command->parsed()) {
                chosen = c.command->get_name().c_str();
                return c.run();
            }
        }
        return kExitBadInput;
    } catch (const CLI::CallForHelp&) {
        for (const auto& c : commands) {
            if (c.command->parsed()) {
                // The deepest parsed subcommand's own help.
                const CLI::App* deepest = c.command;
                for (const CLI::App* sub : c.command->get_subcommands()) {
                    if (sub->parsed()) deepest = sub;
                }
                std::fputs(deepest->help().c_str(), stdout);
                return 0;
            }
        }
        std::fputs(app.help().c_str(), stdout);
        return 0;
    } catch (const CLI::CallForVersion&) {
        std::printf("rc5d-cpu %s\n", rc5d::kVersionString);
        return 0;
    } catch (const CLI::ParseError& e) {
        std::string where = "rc5d-cpu";
        for (const auto& c : commands) {
            if (c.command->parsed()) where += " " + c.command->get_name();
        }
        std::fprintf(stderr, "%s: %s (see %s --help)\n", where.c_str(), one_line(e.what()).c_str(),
                     where.c_str());
        return kExitBadInput;
    } catch (const rc5d::Error& e) {
        std::fprintf(stderr, "rc5d-cpu %s: %s\n", chosen, one_line(e.what()).c_str());
        return e.kind() == rc5d::ErrorKind::kBadInput ? kExitBadInput : kExitFailure;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "rc5d-cpu %s: out of memory\n", chosen);
        return kExitFailure;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rc5d-cpu %s: %s\n", chosen, one_line(e.what()).c_str());
        return kExitFailure;
    }
}
