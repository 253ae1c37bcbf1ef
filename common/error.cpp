#include "common/error.h"

namespace rc5d {

namespace {
std::string join(std::string_view source, std::string_view problem) {
    std::string message(source);
    message += ": ";
    message += problem;
    return message;
}
}  // namespace

void throw_bad_input(std::string_view source, std::string_view problem) {
    throw Error(ErrorKind::kBadInput, join(source, problem));
}

void throw_bad_input(std::string_view source, std::size_t line, std::string_view problem) {
    std::string located(source);
    located += ':';
    located += std::to_string(line);
    throw Error(ErrorKind::kBadInput, join(located, problem));
}

void throw_failure(std::string_view source, std::string_view problem) {
    throw Error(ErrorKind::kFailure, join(source, problem));
}

}  // namespace rc5d
