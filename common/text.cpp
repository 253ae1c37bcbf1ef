#include "common/text.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.h"

namespace rc5d::text {

namespace {

// Length of the UTF-8 sequence at `p` (1..4), or 0 when it is not valid
// UTF-8 (overlong forms, surrogates and values above U+10FFFF included).
std::size_t utf8_sequence_length(const unsigned char* p, std::size_t left) {
    const unsigned char c = p[0];
    std::size_t length;
    std::uint32_t value;
    if (c < 0x80) return 1;
    if (c >= 0xC2 && c <= 0xDF) {
        length = 2;
        value = c & 0x1Fu;
    } else if (c >= 0xE0 && c <= 0xEF) {
        length = 3;
        value = c & 0x0Fu;
    } else if (c >= 0xF0 && c <= 0xF4) {
        length = 4;
        value = c & 0x07u;
    } else {
        return 0;
    }
    if (left < length) return 0;
    for (std::size_t i = 1; i < length; ++i) {
        if ((p[i] & 0xC0u) != 0x80u) return 0;
        value = (value << 6) | (p[i] & 0x3Fu);
    }
    if ((length == 3 && value < 0x800) || (length == 4 && value < 0x10000)) return 0;
    if (value >= 0xD800 && value <= 0xDFFF) return 0;
    if (value > 0x10FFFF) return 0;
    return length;
}

std::size_t line_of(std::string_view bytes, std::size_t offset) {
    std::size_t line = 1;
    for (std::size_t i = 0; i < offset; ++i) {
        if (bytes[i] == '\n' ||
            (bytes[i] == '\r' && (i + 1 >= bytes.size() || bytes[i + 1] != '\n')))
            ++line;
    }
    return line;
}

bool looks_like_utf16(std::string_view bytes) {
    if (bytes.size() >= 2) {
        const auto b0 = static_cast<unsigned char>(bytes[0]);
        const auto b1 = static_cast<unsigned char>(bytes[1]);
        if ((b0 == 0xFF && b1 == 0xFE) || (b0 == 0xFE && b1 == 0xFF)) return true;
    }
    // No mark: ASCII in UTF-16 has a NUL in every other byte, and the bytes
    // between are mostly not NUL (all NULs, /dev/zero, are binary).
    std::size_t nul_even = 0, nul_odd = 0;
    const std::size_t n = std::min<std::size_t>(bytes.size(), 4096);
    for (std::size_t i = 0; i < n; ++i) {
        if (bytes[i] == '\0') (i % 2 == 0 ? nul_even : nul_odd)++;
    }
    const auto most = [n](std::size_t nuls) { return nuls * 2 >= n * 9 / 10; };
    const auto few = [n](std::size_t nuls) { return nuls * 2 <= n / 10; };
    return n >= 4 && ((most(nul_even) && few(nul_odd)) || (most(nul_odd) && few(nul_even)));
}

}  // namespace

std::size_t check_text(std::string_view bytes, std::string_view source) {
    if (bytes.empty()) throw_bad_input(source, "the file is empty");
    if (looks_like_utf16(bytes)) {
        throw_bad_input(source, "the file is UTF-16 text; save it as ASCII or UTF-8");
    }
    std::size_t start = 0;
    if (bytes.size() >= 3 && bytes.substr(0, 3) == "\xEF\xBB\xBF") start = 3;
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
    for (std::size_t i = start; i < bytes.size();) {
        const unsigned char c = p[i];
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v') {
            char what[96];
            std::snprintf(what, sizeof what, "binary data, not text (byte 0x%02x at offset %zu)", c,
                          i);
            throw_bad_input(source, line_of(bytes, i), what);
        }
        const std::size_t length = utf8_sequence_length(p + i, bytes.size() - i);
        if (length == 0) {
            char what[112];
            std::snprintf(what, sizeof what,
                          "not ASCII or UTF-8 text (invalid byte 0x%02x at offset %zu)", c, i);
            throw_bad_input(source, line_of(bytes, i), what);
        }
        i += length;
    }
    return start;
}

std::size_t split_tokens(std::string_view line, std::vector<std::string_view>& tokens) {
    tokens.clear();
    std::size_t pos = 0;
    while (pos < line.size()) {
        while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t')) ++pos;
        if (pos >= line.size()) break;
        if (line[pos] == '#') return pos;
        std::size_t end = pos;
        while (end < line.size() && line[end] != ' ' && line[end] != '\t') ++end;
        tokens.push_back(line.substr(pos, end - pos));
        pos = end;
    }
    return std::string_view::npos;
}

namespace {

// A leading '+' is allowed (from_chars takes none), but not "+-1" or "++1".
bool drop_plus(std::string_view& token) {
    if (token.empty() || token.front() != '+') return true;
    token.remove_prefix(1);
    return token.empty() || (token.front() != '+' && token.front() != '-');
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Whether a decimal number too large or too small for a double (as
// from_chars parsed it) is too small: its first significant digit stands
// at a negative power of ten. ("0.000...1" without an exponent is tiny,
// "0.001e400" huge.)
bool is_tiny(std::string_view token) {
    std::size_t i = token.front() == '-' ? 1 : 0;
    std::int64_t integer_digits = 0, leading_zeros = 0;
    bool significant = false;
    for (; i < token.size() && is_digit(token[i]); ++i) {
        significant = significant || token[i] != '0';
        if (significant) ++integer_digits;
    }
    if (i < token.size() && token[i] == '.') {
        for (++i; i < token.size() && is_digit(token[i]); ++i) {
            if (significant) continue;
            if (token[i] == '0') {
                ++leading_zeros;
            } else {
                significant = true;
            }
        }
    }
    std::int64_t exponent = 0;
    if (i < token.size() && (token[i] == 'e' || token[i] == 'E')) {
        ++i;
        const bool negative = i < token.size() && token[i] == '-';
        if (i < token.size() && (token[i] == '-' || token[i] == '+')) ++i;
        for (; i < token.size() && is_digit(token[i]); ++i) {
            exponent = std::min<std::int64_t>(exponent * 10 + (token[i] - '0'), 1'000'000'000);
        }
        if (negative) exponent = -exponent;
    }
    // The value is 0.d1 d2 ... times 10^(position + exponent).
    const std::int64_t position = integer_digits > 0 ? integer_digits : -leading_zeros;
    return position + exponent <= 0;
}

}  // namespace

std::optional<double> parse_double(std::string_view token) {
    if (!drop_plus(token)) return std::nullopt;
    double value = 0.0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (end != token.data() + token.size() || token.empty()) return std::nullopt;
    if (error == std::errc::result_out_of_range) {
        // Overflow is infinite, underflow is zero: callers reject the former.
        const bool negative = token.front() == '-';
        if (is_tiny(token)) return negative ? -0.0 : 0.0;
        return negative ? -HUGE_VAL : HUGE_VAL;
    }
    if (error != std::errc()) return std::nullopt;
    return value;
}

std::optional<std::int64_t> parse_int(std::string_view token) {
    if (!drop_plus(token)) return std::nullopt;
    std::int64_t value = 0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size() || token.empty())
        return std::nullopt;
    return value;
}

std::string quote(std::string_view token) {
    std::string out = "'";
    const std::size_t limit = 40;
    for (std::size_t i = 0; i < token.size() && i < limit; ++i) {
        const auto c = static_cast<unsigned char>(token[i]);
        if (c >= 0x20 && c != 0x7F) {
            out += static_cast<char>(c);
        } else {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
            out += escaped;
        }
    }
    if (token.size() > limit) out += "...";
    out += "'";
    return out;
}

}  // namespace rc5d::text
