#include "scene/obj.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <limits>
#include <streambuf>
#include <utility>
#include <vector>

#include "common/check.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/text.h"

namespace rc5d::scene {

namespace {

// Validation ------------------------------------------------------------------

// What the validating pass learns: enough to check tinyobjloader's stream
// against it and to name the line of any index problem found later.
struct ObjOutline {
    std::size_t vertices = 0;
    std::size_t texcoords = 0;  // `vt` statements
    std::size_t normals = 0;    // `vn` statements
    std::size_t faces = 0;
    std::size_t triangles = 0;
    std::size_t other_elements = 0;  // `l` and `p` statements
};

// The statements of the OBJ specification (Wavefront, appendix B1) besides
// v, vt, vn and f: read by no one here, but known, so that anything else
// (a typo, a file that is not OBJ) is an error with its line.
constexpr std::string_view kOtherStatements[] = {
    "vp",       "l",      "p",          "g",         "o",     "s",     "mg",   "usemtl", "mtllib",
    "maplib",   "usemap", "cstype",     "deg",       "bmat",  "step",  "curv", "curv2",  "surf",
    "parm",     "trim",   "hole",       "scrv",      "sp",    "end",   "con",  "bevel",  "c_interp",
    "d_interp", "lod",    "shadow_obj", "trace_obj", "ctech", "stech", "call", "csh"};

// The float nearest to the number `token`, whose double value is `value`
// (used only where float parsing reports the range: overflow gives
// infinity, underflow the rounded tiny value).
float to_float(std::string_view token, double value) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    float result = 0.0f;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), result);
    if (error == std::errc() && end == token.data() + token.size()) return result;
    return static_cast<float>(value);
}

class ObjValidator {
public:
    ObjValidator(std::string_view source, std::string_view body) : source_(source), body_(body) {}

    void line(const text::Line& line) {
        line_ = &line;
        const std::size_t comment = text::split_tokens(line.text, tokens_);
        if (tokens_.empty()) return;
        const std::string_view keyword = tokens_[0];
        if (keyword == "v" || keyword == "f") {
            if (comment != std::string_view::npos) {
                // tinyobjloader would read the comment as more numbers.
                const std::size_t at = static_cast<std::size_t>(line.text.data() - body_.data());
                trailing_comments_.emplace_back(at + comment, line.text.size() - comment);
            }
            if (keyword == "v") {
                vertex();
            } else {
                face();
            }
        } else if (keyword == "vt") {
            attribute("a texture coordinate (vt u [v [w]])", 1, 3);
            ++outline_.texcoords;
        } else if (keyword == "vn") {
            attribute("a normal (vn x y z)", 3, 3);
            ++outline_.normals;
        } else if (keyword == "l" || keyword == "p") {
            ++outline_.other_elements;
        } else if (std::find(std::begin(kOtherStatements), std::end(kOtherStatements), keyword) ==
                   std::end(kOtherStatements)) {
            fail("unknown statement " + text::quote(keyword) + " (not an OBJ keyword)");
        }
        // The other known statements (g, o, s, usemtl, mtllib, ...) are ignored.
    }

    ObjOutline finish() {
        for (const IndexRange* range : {&vertex_range_, &texcoord_range_, &normal_range_}) {
            if (range->max > *range->defined) {
                fail_at(range->max_line, std::string(range->name) + " index " +
                                             std::to_string(range->max) +
                                             " is out of range: the file defines " +
                                             std::to_string(*range->defined) + " " + range->plural);
            }
        }
        if (outline_.faces == 0) {
            std::string what =
                "no faces: nothing to render (" + std::to_string(outline_.vertices) + " vertices";
            if (outline_.other_elements > 0)
                what += ", " + std::to_string(outline_.other_elements) + " lines/points";
            fail_at(0, what + ")");
        }
        return outline_;
    }

    // The vertex positions, each coordinate the float nearest to its text.
    [[nodiscard]] std::vector<glm::vec3>& positions() { return positions_; }

    // (offset, length) in the body of every comment after a v or f statement.
    [[nodiscard]] const std::vector<std::pair<std::size_t, std::size_t>>& trailing_comments()
        const {
        return trailing_comments_;
    }

private:
    [[noreturn]] void fail(const std::string& what) const {
        if (line_->ends_file_unterminated) {
            fail_at(line_->number, "the file ends inside this line (truncated?): " + what);
        }
        fail_at(line_->number, what);
    }
    [[noreturn]] void fail_at(std::size_t line, const std::string& what) const {
        if (line == 0) throw_bad_input(source_, what);
        throw_bad_input(source_, line, what);
    }

    // vt and vn: only checked (the scene uses positions alone).
    void attribute(const char* what, std::size_t min, std::size_t max) {
        const std::size_t count = tokens_.size() - 1;
        if (count < min || count > max) {
            fail(std::string(what) + " has " +
                 (min == max ? std::to_string(min)
                             : std::to_string(min) + " to " + std::to_string(max)) +
                 " numbers, this one has " + std::to_string(count));
        }
        for (std::size_t i = 1; i < tokens_.size(); ++i) {
            const std::optional<double> value = text::parse_double(tokens_[i]);
            if (!value) fail(text::quote(tokens_[i]) + " is not a number");
            if (!std::isfinite(*value)) fail(text::quote(tokens_[i]) + " is not a finite number");
        }
    }

    void vertex() {
        const std::size_t count = tokens_.size() - 1;
        if (count < 3) {
            fail("a vertex needs 3 coordinates (v x y z), this one has " + std::to_string(count));
        }
        if (count > 7) {
            fail("a vertex has at most 7 numbers (v x y z [w] or v x y z r g b), this one has " +
                 std::to_string(count));
        }
        for (std::size_t i = 1; i < tokens_.size(); ++i) {
            const std::optional<double> value = text::parse_double(tokens_[i]);
            if (!value) fail(text::quote(tokens_[i]) + " is not a number");
            if (!std::isfinite(*value))
                fail("coordinate " + text::quote(tokens_[i]) + " is not a finite number");
            if (i <= 3) {
                const float coordinate = to_float(tokens_[i], *value);
                if (std::isinf(coordinate)) {
                    fail("coordinate " + text::quote(tokens_[i]) + " is too large for a float");
                }
                position_[static_cast<int>(i) - 1] = coordinate;
            }
        }
        positions_.push_back(position_);
        ++outline_.vertices;
    }

    void face() {
        const std::size_t count = tokens_.size() - 1;
        if (count < 3) {
            fail("a face needs at least 3 vertices, this one has " + std::to_string(count));
        }
        for (std::size_t i = 1; i < tokens_.size(); ++i) face_vertex(tokens_[i]);
        ++outline_.faces;
        outline_.triangles += count - 2;
    }

    // The indices of one kind that faces refer to.
    struct IndexRange {
        const char* name;            // "vertex"
        const char* plural;          // "vertices"
        const std::size_t* defined;  // how many the file has defined so far
        std::uint64_t max = 0;       // the largest positive index seen
        std::size_t max_line = 0;    // where
    };

    // An index of `range`: 1-based, or negative counting back from the last
    // one defined so far; positive ones may refer forward (checked against
    // the total at the end).
    void check_index(std::string_view token, std::string_view part, IndexRange& range) {
        const std::optional<std::int64_t> index = text::parse_int(part);
        if (!index) {
            fail("face vertex " + text::quote(token) + " is not of the form v, v/vt, v//vn or " +
                 "v/vt/vn");
        }
        if (*index == 0) {
            fail(std::string(range.name) + " index 0 is invalid: OBJ indices start at 1");
        }
        if (*index < 0) {
            // (Negated in unsigned arithmetic: -INT64_MIN overflows.)
            if (std::uint64_t{0} - static_cast<std::uint64_t>(*index) > *range.defined) {
                fail("relative " + std::string(range.name) + " index " + std::to_string(*index) +
                     " reaches before the first " + range.name + " (" +
                     std::to_string(*range.defined) + " defined so far)");
            }
        } else if (static_cast<std::uint64_t>(*index) > range.max) {
            range.max = static_cast<std::uint64_t>(*index);
            range.max_line = line_->number;
        }
    }

    // "v", "v/vt", "v//vn" or "v/vt/vn"; only v is used, the others must
    // still refer to a vt or vn statement of the file.
    void face_vertex(std::string_view token) {
        std::string_view parts[3];
        std::size_t n = 0;
        std::size_t start = 0;
        for (std::size_t i = 0; i <= token.size(); ++i) {
            if (i == token.size() || token[i] == '/') {
                if (n == 3) fail("face vertex " + text::quote(token) + " has more than 3 parts");
                parts[n++] = token.substr(start, i - start);
                start = i + 1;
            }
        }
        if (!text::parse_int(parts[0])) {
            fail("face vertex " + text::quote(token) + " does not start with a vertex index");
        }
        check_index(token, parts[0], vertex_range_);
        if (n >= 2 && !(parts[1].empty() && n == 3)) check_index(token, parts[1], texcoord_range_);
        if (n == 3) check_index(token, parts[2], normal_range_);
    }

    std::string_view source_;
    std::string_view body_;
    std::vector<std::pair<std::size_t, std::size_t>> trailing_comments_;
    std::vector<glm::vec3> positions_;
    glm::vec3 position_{0.0f};
    const text::Line* line_ = nullptr;
    std::vector<std::string_view> tokens_;
    ObjOutline outline_;
    IndexRange vertex_range_{"vertex", "vertices", &outline_.vertices};
    IndexRange texcoord_range_{"texture coordinate", "texture coordinates (vt)",
                               &outline_.texcoords};
    IndexRange normal_range_{"normal", "normals (vn)", &outline_.normals};
};

// Loading through tinyobjloader ------------------------------------------------
//
// tinyobjloader reads the statements and faces; the coordinates come from the
// validator, parsed straight to float with correct rounding. tinyobjloader
// parses into double first, and rounding twice misses the nearest float for
// text just past a midpoint between two floats (the test
// ObjLoad.CoordinatesAreTheNearestFloat has one).

// An istream over bytes in memory, without copying them.
class MemoryBuffer : public std::streambuf {
public:
    explicit MemoryBuffer(std::string_view bytes) {
        char* begin = const_cast<char*>(bytes.data());
        setg(begin, begin, begin + bytes.size());
    }
};

struct Collector {
    std::size_t vertices = 0;
    std::vector<Triangle> triangles;
    std::size_t faces = 0;
    bool bad_index = false;
};

void on_vertex(void* user, tinyobj::real_t, tinyobj::real_t, tinyobj::real_t, tinyobj::real_t) {
    ++static_cast<Collector*>(user)->vertices;
}

void on_face(void* user, tinyobj::index_t* indices, int count) {
    auto* c = static_cast<Collector*>(user);
    ++c->faces;
    const auto vertices = static_cast<std::int64_t>(c->vertices);
    auto resolve = [&](int raw) -> std::uint32_t {
        const std::int64_t index = raw > 0 ? std::int64_t{raw} - 1 : vertices + raw;
        if (raw == 0 || index < 0) {
            c->bad_index = true;
            return 0;
        }
        return static_cast<std::uint32_t>(index);
    };
    const std::uint32_t first = resolve(indices[0].vertex_index);
    for (int k = 1; k + 1 < count; ++k) {
        c->triangles.push_back(
            {first, resolve(indices[k].vertex_index), resolve(indices[k + 1].vertex_index)});
    }
}

}  // namespace

Scene parse_obj(std::string_view bytes, const std::string& source) {
    const std::size_t start = text::check_text(bytes, source);
    const std::string_view body = bytes.substr(start);

    ObjValidator validator(source, body);
    text::for_each_line(body, [&](const text::Line& line) { validator.line(line); });
    const ObjOutline outline = validator.finish();

    std::string cleaned;
    std::string_view input = body;
    if (!validator.trailing_comments().empty()) {
        cleaned.assign(body);
        for (const auto& [offset, length] : validator.trailing_comments())
            cleaned.replace(offset, length, length, ' ');
        input = cleaned;
    }

    Collector collector;
    collector.triangles.reserve(outline.triangles);
    tinyobj::callback_t callbacks;
    callbacks.vertex_cb = on_vertex;
    callbacks.index_cb = on_face;
    MemoryBuffer buffer(input);
    std::istream stream(&buffer);
    std::string warnings, errors;
    const bool ok = tinyobj::LoadObjWithCallback(stream, callbacks, &collector,
                                                 /*readMatFn=*/nullptr, &warnings, &errors);
    // The validator accepted the file, so tinyobjloader must read it the same
    // way; if not, one of the two has a bug worth a report.
    if (!ok || collector.bad_index || collector.vertices != outline.vertices ||
        collector.faces != outline.faces || collector.triangles.size() != outline.triangles) {
        throw_failure(source, "tinyobjloader read the file differently from the validator (" +
                                  std::to_string(collector.vertices) + " vs " +
                                  std::to_string(outline.vertices) + " vertices, " +
                                  std::to_string(collector.faces) + " vs " +
                                  std::to_string(outline.faces) + " faces) " + errors);
    }
    for (const Triangle& t : collector.triangles) {
        for (std::uint32_t index : t) RC5D_CHECK_LT(index, outline.vertices);
    }
    return Scene(std::move(validator.positions()), std::move(collector.triangles), source);
}

Scene load_obj(const std::filesystem::path& path) {
    return parse_obj(read_text_file(path), path.string());
}

namespace {

void append_float(std::string& out, float value) {
    char buffer[32];
    const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
    RC5D_CHECK(error == std::errc());
    out.append(buffer, end);
}

}  // namespace

std::string format_obj(const Scene& scene, std::string_view header) {
    std::string out;
    out.reserve(scene.positions().size() * 32 + scene.triangles().size() * 24);
    text::for_each_line(header, [&](const text::Line& line) {
        out += "# ";
        out += line.text;
        out += '\n';
    });
    for (const glm::vec3& p : scene.positions()) {
        out += "v ";
        append_float(out, p.x);
        out += ' ';
        append_float(out, p.y);
        out += ' ';
        append_float(out, p.z);
        out += '\n';
    }
    for (const Triangle& t : scene.triangles()) {
        out += "f ";
        out += std::to_string(t[0] + 1);
        out += ' ';
        out += std::to_string(t[1] + 1);
        out += ' ';
        out += std::to_string(t[2] + 1);
        out += '\n';
    }
    return out;
}

}  // namespace rc5d::scene
