// Helpers shared by the text formats (OBJ, views): encoding checks, line
// splitting that knows where a file was cut off, strict number parsing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rc5d::text {

// Checks that `bytes` is ASCII or UTF-8 text, and returns where the text
// starts (after a UTF-8 byte-order mark). Throws kBadInput naming `source`
// for an empty file, UTF-16/UTF-32 text, NUL bytes or other binary data,
// and invalid UTF-8.
std::size_t check_text(std::string_view bytes, std::string_view source);

struct Line {
    std::size_t number;           // 1-based
    std::string_view text;        // without its line end
    bool ends_file_unterminated;  // the last line, and no line end after it
};

// Calls `visit(const Line&)` for every line. Line ends are "\n", "\r\n" and
// a lone "\r", as tinyobjloader reads them.
template <typename Visit>
void for_each_line(std::string_view text, Visit&& visit) {
    std::size_t number = 1;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t end = pos;
        while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
        const bool terminated = end < text.size();
        visit(Line{number, text.substr(pos, end - pos), !terminated});
        if (!terminated) return;
        pos = end + ((text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ? 2 : 1);
        ++number;
    }
}

// Splits on spaces and tabs; stops at a '#' that starts a token (a comment)
// and returns where that comment starts, or npos.
std::size_t split_tokens(std::string_view line, std::vector<std::string_view>& tokens);

// The token as a number, or nothing when it is not exactly one (no
// trailing characters). "nan" and "inf" parse; callers check finiteness.
std::optional<double> parse_double(std::string_view token);
std::optional<std::int64_t> parse_int(std::string_view token);

// The token quoted for a message, shortened when long and with
// non-printable bytes escaped.
std::string quote(std::string_view token);

}  // namespace rc5d::text
