// The project's error type, and how messages name their input.
//
// Errors a user can cause (a bad file, a bad option) are thrown as
// rc5d::Error of kind kBadInput; the command line prints the message as one
// line and exits with 2. Anything else that fails at run time (a disk that
// is full, a backend that cannot start) is kFailure, exit code 1.
// Programming errors are not exceptions: they are RC5D_CHECKs (check.h).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rc5d {

enum class ErrorKind {
    kBadInput,  // the user's input is wrong: exit code 2
    kFailure,   // the input is fine but the work failed: exit code 1
};

class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}

    [[nodiscard]] ErrorKind kind() const { return kind_; }

private:
    ErrorKind kind_;
};

// "SOURCE: PROBLEM", the source being a file name or an option.
[[noreturn]] void throw_bad_input(std::string_view source, std::string_view problem);
// "SOURCE:LINE: PROBLEM", as compilers do, so editors can jump to it.
[[noreturn]] void throw_bad_input(std::string_view source, std::size_t line,
                                  std::string_view problem);
[[noreturn]] void throw_failure(std::string_view source, std::string_view problem);

}  // namespace rc5d
