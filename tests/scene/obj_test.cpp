// OBJ loading: the odd-but-valid files that must load, every bad file that
// must give one clear error naming the file and line, and the shared scenes.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include <sys/stat.h>
#include <unistd.h>

#include "common/error.h"
#include "common/file_io.h"
#include "common/random.h"
#include "scene/obj.h"
#include "test_support.h"

namespace rc5d::scene {
namespace {

using rc5d::testing::expect_error;

Scene parse(const std::string& text) { return parse_obj(text, "test.obj"); }

void expect_bad(const std::string& text, std::initializer_list<std::string> needles) {
    expect_error([&] { (void)parse(text); }, ErrorKind::kBadInput, needles);
}

const std::string kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

// Loading ---------------------------------------------------------------------

TEST(ObjLoad, TrianglesKeepFileOrderAndCorners) {
    const Scene s = parse(kSquare + "f 1 2 3\nf 1 3 4\n");
    ASSERT_EQ(s.triangle_count(), 2u);
    EXPECT_EQ(s.triangles()[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(s.triangles()[1], (Triangle{0, 2, 3}));
    EXPECT_EQ(s.vertices(1)[2], glm::vec3(0, 1, 0));
    EXPECT_EQ(s.bounds().lo, glm::vec3(0, 0, 0));
    EXPECT_EQ(s.bounds().hi, glm::vec3(1, 1, 0));
    EXPECT_EQ(s.degenerate_count(), 0u);
}

TEST(ObjLoad, PolygonsBecomeFansInFileOrder) {
    const Scene s = parse("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\nf 3 4 5\n");
    ASSERT_EQ(s.triangle_count(), 4u);
    EXPECT_EQ(s.triangles()[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(s.triangles()[1], (Triangle{0, 2, 3}));
    EXPECT_EQ(s.triangles()[2], (Triangle{0, 3, 4}));
    EXPECT_EQ(s.triangles()[3], (Triangle{2, 3, 4}));
}

TEST(ObjLoad, NegativeIndicesCountBackFromTheLastVertex) {
    const Scene s = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -1 -2\n");
    ASSERT_EQ(s.triangle_count(), 2u);
    EXPECT_EQ(s.triangles()[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(s.triangles()[1], (Triangle{0, 3, 2}));
}

TEST(ObjLoad, TextureAndNormalIndicesAreIgnored) {
    const Scene s = parse(kSquare +
                          "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
                          "f 1/1 2/2 3/3\nf 1//1 3//1 4//1\nf 1/1/1 2/2/1 4/3/1\n");
    ASSERT_EQ(s.triangle_count(), 3u);
    EXPECT_EQ(s.triangles()[1], (Triangle{0, 2, 3}));
    EXPECT_EQ(s.triangles()[2], (Triangle{0, 1, 3}));
}

TEST(ObjLoad, OddButValidSpacingLineEndsAndStatements) {
    const std::string text =
        "\xEF\xBB\xBF# a comment\r\n"
        "mtllib missing.mtl\r\n"
        "o thing\r\n"
        "g group one\r\n"
        "s off\r\n"
        "usemtl stone\r\n"
        "  v\t0  0   0  \r\n"
        "v 1 0 0 1.0\r"          // lone CR ends a line too; w is allowed
        "v 1 1 0 0.5 0.5 0.5\n"  // vertex colours
        "\n"
        "   \t\n"
        "f 1 2 3 # a comment after a face\n"
        "v +0 1e0 -0.0\n"
        "f 1\t3   4";  // no newline at the end, but complete
    const Scene s = parse(text);
    ASSERT_EQ(s.triangle_count(), 2u);
    EXPECT_EQ(s.positions().size(), 4u);
    EXPECT_EQ(s.triangles()[0], (Triangle{0, 1, 2}));
    EXPECT_EQ(s.triangles()[1], (Triangle{0, 2, 3}));
    EXPECT_EQ(s.positions()[3], glm::vec3(0, 1, 0));
}

TEST(ObjLoad, ForwardReferencesToLaterVerticesAreAllowed) {
    const Scene s = parse("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    ASSERT_EQ(s.triangle_count(), 1u);
    EXPECT_EQ(s.vertices(0)[1], glm::vec3(1, 0, 0));
}

TEST(ObjLoad, DegenerateTrianglesKeepTheirIdsAndAreCounted) {
    const Scene s = parse(
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\n"
        "f 1 2 4\n"    // fine
        "f 1 2 3\n"    // collinear
        "f 1 1 4\n"    // repeated corner
        "f 2 3 4\n");  // fine
    ASSERT_EQ(s.triangle_count(), 4u);
    EXPECT_EQ(s.degenerate_count(), 2u);
    EXPECT_FALSE(s.is_degenerate(0));
    EXPECT_TRUE(s.is_degenerate(1));
    EXPECT_TRUE(s.is_degenerate(2));
    EXPECT_FALSE(s.is_degenerate(3));
}

TEST(ObjLoad, WrittenSceneReadsBackIdentically) {
    const Scene s = parse(
        "v 0.1 0.2 0.3\nv 1e-7 3.4028234e38 -2.5\nv 123456.789 -0.0 7\n"
        "v 1 2 3\nf 1 2 3\nf 4 3 2\n");
    const Scene again = parse_obj(format_obj(s, "header line one\nline two"), "again.obj");
    EXPECT_EQ(again.hash(), s.hash());
    ASSERT_EQ(again.positions().size(), s.positions().size());
    for (std::size_t i = 0; i < s.positions().size(); ++i) {
        EXPECT_EQ(again.positions()[i], s.positions()[i]) << i;
    }
}

TEST(ObjLoad, CoordinatesAreTheNearestFloat) {
    // Just above the midpoint 1 + 2^-24 between 1 and the next float: the
    // nearest float is 1 + 2^-23. Through double first, the text rounds to
    // the midpoint itself and then, ties to even, to 1.
    const Scene s = parse("v 1.0000000596046447753906250001 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n");
    EXPECT_EQ(s.positions()[0].x, std::nextafter(1.0f, 2.0f));
}

TEST(ObjLoad, EveryFloatReadsBackFromItsShortestDigits) {
    // Random bit patterns over the whole finite range, and numbers near
    // coordinates of real scenes: each written in its shortest round-trip
    // form must read back to the same float.
    rc5d::Rng rng(99);
    std::vector<glm::vec3> positions;
    for (int i = 0; i < 60000; ++i) {
        glm::vec3 p;
        for (int k = 0; k < 3; ++k) {
            float f;
            do {
                const auto bits = static_cast<std::uint32_t>(rng.next());
                std::memcpy(&f, &bits, sizeof f);
            } while (!std::isfinite(f));
            p[k] = i % 2 == 0 ? f : static_cast<float>(rng.uniform(-300.0, 300.0));
        }
        positions.push_back(p);
    }
    std::vector<Triangle> triangles;
    for (std::uint32_t i = 0; i + 2 < positions.size(); i += 3)
        triangles.push_back({i, i + 1, i + 2});
    const Scene s(positions, triangles, "floats");
    const Scene again = parse_obj(format_obj(s, ""), "floats.obj");
    for (std::size_t i = 0; i < positions.size(); ++i) {
        ASSERT_EQ(std::memcmp(&again.positions()[i], &positions[i], sizeof(glm::vec3)), 0)
            << i << ": " << positions[i].x << " " << positions[i].y << " " << positions[i].z;
    }
}

// Bad files -----------------------------------------------------------------

TEST(ObjErrors, MissingFile) {
    rc5d::testing::TempDir dir;
    const auto path = dir / "absent.obj";
    expect_error([&] { (void)load_obj(path); }, ErrorKind::kBadInput,
                 {path.string(), "no such file"});
}

TEST(ObjErrors, DirectoryInsteadOfFile) {
    rc5d::testing::TempDir dir;
    expect_error([&] { (void)load_obj(dir.path()); }, ErrorKind::kBadInput,
                 {dir.path().string(), "is a directory"});
}

// Root reads any file whatever its permissions, so as root the load runs in a
// forked child that first drops to the unprivileged "nobody" ids.
TEST(ObjErrors, UnreadableFile) {
    rc5d::testing::TempDir dir;
    const auto path = dir / "locked.obj";
    std::ofstream(path) << kSquare << "f 1 2 3\n";
    std::filesystem::permissions(path, std::filesystem::perms::none);
    const auto load_and_check = [&] {
        expect_error([&] { (void)load_obj(path); }, ErrorKind::kBadInput,
                     {path.string(), "cannot open", "ermission denied"});
    };
    if (::geteuid() != 0) {
        load_and_check();
        return;
    }
    std::filesystem::permissions(dir.path(), std::filesystem::perms::owner_all |
                                                 std::filesystem::perms::others_exec |
                                                 std::filesystem::perms::group_exec);
    EXPECT_EXIT(
        {
            constexpr ::uid_t kNobody = 65534;
            if (::setgid(kNobody) != 0 || ::setuid(kNobody) != 0) std::_Exit(3);
            // The folder must be open to us, or the error would be about it.
            if (::access(dir.path().c_str(), X_OK) != 0) std::_Exit(4);
            load_and_check();
            std::_Exit(::testing::Test::HasFailure() ? 1 : 0);
        },
        ::testing::ExitedWithCode(0), "");
}

TEST(ObjLoad, FromAPipe) {
    // A pipe cannot seek: it is read in pieces (it once read as empty).
    rc5d::testing::TempDir dir;
    const auto path = dir / "scene.pipe";
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    std::thread writer([&] { std::ofstream(path, std::ios::binary) << kSquare << "f 1 2 3\n"; });
    const Scene s = load_obj(path);
    writer.join();
    EXPECT_EQ(s.triangle_count(), 1u);
}

TEST(ObjErrors, EndlessDevicesEndInAnError) {
    // Read in pieces, which stop at the first NUL byte: never an endless read.
    for (const char* device : {"/dev/zero", "/dev/urandom"}) {
        if (!std::filesystem::exists(device)) continue;
        expect_error([&] { (void)load_obj(device); }, ErrorKind::kBadInput, {device});
    }
}

TEST(ObjLoad, FromAPipeWhoseWriterComesLater) {
    // The reader first (rc5d-cpu render p & cat s.obj > p): it waits for
    // the writer a while.
    rc5d::testing::TempDir dir;
    const auto path = dir / "later.pipe";
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    std::thread writer([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        std::ofstream(path, std::ios::binary) << kSquare << "f 1 2 3\n";
    });
    const Scene s = load_obj(path);
    writer.join();
    EXPECT_EQ(s.triangle_count(), 1u);
}

TEST(ObjErrors, AFifoWithNoWriterIsAnErrorNotAHang) {
    rc5d::testing::TempDir dir;
    const auto path = dir / "nobody.pipe";
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    const auto start = std::chrono::steady_clock::now();
    expect_error([&] { (void)load_obj(path); }, ErrorKind::kBadInput,
                 {path.string(), "FIFO", "no program writes"});
    const auto waited = std::chrono::steady_clock::now() - start;
    EXPECT_GE(waited, kPipeWriterWait);
    EXPECT_LT(waited, kPipeWriterWait + std::chrono::seconds(10));
}

TEST(ObjErrors, AllNulBytesAreBinaryNotUtf16) {
    expect_bad(std::string(4096, '\0'), {"test.obj:1:", "binary data"});
    expect_error([] { (void)load_obj("/dev/zero"); }, ErrorKind::kBadInput,
                 {"/dev/zero", "binary data"});
}

TEST(ObjErrors, ProcFilesAreReadToTheEnd) {
    // /proc files say their size is 0; they read as text all the same.
    const std::string status = read_file("/proc/self/status");
    EXPECT_EQ(status.rfind("Name:", 0), 0u) << status.substr(0, 40);
    EXPECT_NE(status.find("\nPid:"), std::string::npos);
    const std::string message =
        expect_error([] { (void)load_obj("/proc/self/status"); }, ErrorKind::kBadInput,
                     {"/proc/self/status:1:", "unknown statement 'Name:'"});
    EXPECT_EQ(message.find("empty"), std::string::npos) << message;
}

TEST(ObjErrors, AnInputBeyondTheLimitIsRefused) {
    // Not a hang nor all of memory: /dev/zero stops at the limit.
    expect_error([] { (void)read_file("/dev/zero", 1 << 20); }, ErrorKind::kBadInput,
                 {"/dev/zero", "larger than the 1048576 bytes"});
    rc5d::testing::TempDir dir;
    std::ofstream(dir / "big.obj", std::ios::binary) << std::string(5000, '#');
    expect_error([&] { (void)read_file(dir / "big.obj", 4096); }, ErrorKind::kBadInput,
                 {"big.obj", "larger than"});
    EXPECT_EQ(read_file(dir / "big.obj", 5000).size(), 5000u);
    EXPECT_EQ(kMaxInputBytes, std::uint64_t{4} << 30);
}

TEST(ObjErrors, EmptyFile) { expect_bad("", {"test.obj", "empty"}); }

TEST(ObjErrors, Utf16WithAndWithoutByteOrderMark) {
    std::string utf16le = "\xFF\xFE";
    for (char c : std::string("v 0 0 0\nf 1 1 1\n")) {
        utf16le += c;
        utf16le += '\0';
    }
    expect_bad(utf16le, {"test.obj", "UTF-16"});
    expect_bad(utf16le.substr(2), {"test.obj", "UTF-16"});
    std::string utf16be = "\xFE\xFF";
    for (char c : std::string("v 0 0 0\n")) {
        utf16be += '\0';
        utf16be += c;
    }
    expect_bad(utf16be, {"UTF-16"});
}

TEST(ObjErrors, BinaryGarbage) {
    std::string garbage;
    std::uint32_t x = 12345;
    for (int i = 0; i < 4096; ++i) {
        x = x * 1664525u + 1013904223u;
        garbage += static_cast<char>(x >> 24);
    }
    expect_bad(garbage, {"test.obj"});
    expect_bad(kSquare + "f 1 2 3\n\x01\x02\x03", {"test.obj:6:", "binary data"});
    expect_bad(kSquare + std::string("v 1 2\0 3\n", 9), {"test.obj:5:", "binary"});
}

TEST(ObjErrors, InvalidUtf8) {
    expect_bad(kSquare + "# caf\xE9 latin-1\nf 1 2 3\n", {"test.obj:5:", "not ASCII or UTF-8"});
    expect_bad(kSquare + "# \xC0\xAF overlong\n", {"test.obj:5:", "UTF-8"});
}

TEST(ObjErrors, ValidUtf8InCommentsIsFine) {
    const Scene s = parse("# caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x99\x82\n" + kSquare + "f 1 2 3\n");
    EXPECT_EQ(s.triangle_count(), 1u);
}

TEST(ObjErrors, NoFacesPointsOrLinesOnly) {
    expect_bad(kSquare, {"test.obj", "no faces", "4 vertices"});
    expect_bad(kSquare + "p 1 2\nl 1 2 3\n", {"no faces", "2 lines/points"});
    expect_bad("# just a comment\n", {"no faces"});
}

TEST(ObjErrors, NonFiniteCoordinates) {
    expect_bad("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", {"test.obj:2:", "'nan'", "not a finite"});
    expect_bad("v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", {"test.obj:3:", "'-inf'"});
    expect_bad("v 0 0 1e999\n", {"test.obj:1:", "not a finite"});
    expect_bad("v 0 0 1e39\n", {"test.obj:1:", "too large for a float"});
    expect_bad("v 0 0 -3.40283e38\n", {"test.obj:1:", "too large for a float"});
}

TEST(ObjErrors, UnparseableNumbers) {
    expect_bad("v 0 0 0\nv 1.0.0 0 0\n", {"test.obj:2:", "'1.0.0' is not a number"});
    expect_bad("v 0 0 abc\n", {"test.obj:1:", "'abc'"});
    expect_bad("v 0 0 1,5\n", {"'1,5'"});
    expect_bad(kSquare + "f 1 2 x\n", {"test.obj:5:", "'x'"});
    expect_bad(kSquare + "f 1 2 3/a\n", {"test.obj:5:", "'3/a'"});
    expect_bad(kSquare + "f 1 2 3/1/1/1\n", {"test.obj:5:", "more than 3 parts"});
}

TEST(ObjErrors, ASignAfterThePlusIsNotANumber) {
    // from_chars takes no '+', so one is dropped first; "+-1" must not
    // then read as -1 (tinyobjloader reads it as 0).
    expect_bad("v 0 0 0\nv +-1 0 0\n", {"test.obj:2:", "'+-1' is not a number"});
    expect_bad("v 0 0 ++1\n", {"test.obj:1:", "'++1'"});
    expect_bad(kSquare + "f 1 2 +-1\n", {"test.obj:5:", "'+-1'"});
    EXPECT_EQ(parse("v +1 +0.5 -2\nv 1 0 0\nv 0 1 0\nf +1 2 +3\n").positions()[0],
              glm::vec3(1.0f, 0.5f, -2.0f));
}

TEST(ObjLoad, NumbersTooSmallForADoubleAreZeroWithOrWithoutAnExponent) {
    const std::string tiny = "0." + std::string(400, '0') + "1";
    const Scene s = parse("v " + tiny + " -" + tiny + " 1e-400\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ(s.positions()[0], glm::vec3(0.0f));
    // And large ones written with leading zeros are still too large.
    expect_bad("v 0.001e400 0 0\n", {"test.obj:1:", "not a finite"});
    expect_bad("v 0 1" + std::string(400, '0') + " 0\n", {"test.obj:1:", "not a finite"});
}

TEST(ObjErrors, WrongNumberOfFields) {
    expect_bad("v 0 0\n", {"test.obj:1:", "3 coordinates", "has 2"});
    expect_bad("v 0 0 0 0 0 0 0 0\n", {"test.obj:1:", "at most 7"});
    expect_bad(kSquare + "f 1 2\n", {"test.obj:5:", "at least 3 vertices", "has 2"});
}

TEST(ObjErrors, TextureAndNormalIndicesMustExist) {
    const std::string one_vt = kSquare + "vt 0 0\n";
    expect_bad(one_vt + "f 1/5 2/1 3/1\n",
               {"test.obj:6:", "texture coordinate index 5 is out of range", "defines 1"});
    expect_bad(kSquare + "f 1//9 2//9 3//9\n",
               {"test.obj:5:", "normal index 9 is out of range", "defines 0"});
    expect_bad(one_vt + "vn 0 0 1\nf 1/1/1 2/1/2 3/1/1\n", {"test.obj:7:", "normal index 2"});
    expect_bad(one_vt + "f 1/-2 2/1 3/1\n", {"test.obj:6:", "-2", "before the first"});
    expect_bad(one_vt + "f 1/0 2/1 3/1\n", {"test.obj:6:", "texture coordinate index 0"});
    // Forward references are fine, as for positions.
    EXPECT_EQ(parse(kSquare + "f 1/1 2/2 3/1\nvt 0 0\nvt 1 1\n").triangle_count(), 1u);
}

TEST(ObjErrors, TextureCoordinatesAndNormalsAreNumbers) {
    expect_bad(kSquare + "vt abc 0\nf 1 2 3\n", {"test.obj:5:", "'abc' is not a number"});
    expect_bad(kSquare + "vn 0 nan 1\nf 1 2 3\n", {"test.obj:5:", "'nan'", "finite"});
    expect_bad(kSquare + "vn 0 0\nf 1 2 3\n", {"test.obj:5:", "normal", "3 numbers", "has 2"});
    expect_bad(kSquare + "vt\nf 1 2 3\n", {"test.obj:5:", "1 to 3 numbers"});
}

TEST(ObjErrors, UnknownStatements) {
    expect_bad(kSquare + "f 1 2 3\nfrobnicate 1 2\n",
               {"test.obj:6:", "unknown statement 'frobnicate'"});
    expect_bad("<html>\n", {"test.obj:1:", "unknown statement '<html>'"});
    // The specification's others are known.
    EXPECT_EQ(
        parse(kSquare + "vp 0.5\ncstype bezier\ndeg 3\nend\nlod 1\nf 1 2 3\n").triangle_count(),
        1u);
}

TEST(ObjErrors, ZeroIndex) {
    expect_bad(kSquare + "f 1 2 3\nf 0 1 2\n", {"test.obj:6:", "index 0", "start at 1"});
}

TEST(ObjErrors, OutOfRangeIndices) {
    expect_bad(kSquare + "f 1 2 3\nf 1 2 5\nf 1 2 3\n",
               {"test.obj:6:", "index 5 is out of range", "defines 4 vertices"});
    expect_bad(kSquare + "f -1 -2 -5\n", {"test.obj:5:", "-5", "before the first vertex"});
    expect_bad(kSquare + "f 1 2 99999999999999999999\n", {"test.obj:5:"});
    // The most negative int64 (its negation overflows).
    expect_bad(kSquare + "f 1 2 -9223372036854775808\n", {"test.obj:5:", "before the first"});
}

TEST(ObjErrors, TruncatedInsideALine) {
    expect_bad(kSquare + "f 1 2 3\nv 1 2", {"test.obj:6:", "truncated", "3 coordinates"});
    expect_bad(kSquare + "f 1 2", {"test.obj:5:", "truncated", "at least 3"});
    expect_bad(kSquare + "f 1 2 3/", {"test.obj:5:", "truncated"});
}

TEST(ObjErrors, LoadObjNamesTheFileItWasGiven) {
    rc5d::testing::TempDir dir;
    const auto path = dir / "bad scene.obj";
    std::ofstream(path, std::ios::binary) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
    expect_error([&] { (void)load_obj(path); }, ErrorKind::kBadInput,
                 {path.string() + ":4:", "out of range"});
}

// Shared scenes --------------------------------------------------------------

// Zero area decided with integers: the corners scaled by a power of two to
// exact 64-bit integers, the cross product in 128 bits. Nothing when the
// coordinates' exponents are too far apart for that.
__extension__ typedef __int128 Int128;

std::optional<bool> zero_area_by_integers(const std::array<glm::vec3, 3>& v) {
    int max_exp = -1000, min_exp = 1000;
    for (const glm::vec3& p : v) {
        for (int k = 0; k < 3; ++k) {
            if (p[k] == 0.0f) continue;
            int e;
            std::frexp(p[k], &e);
            max_exp = std::max(max_exp, e);
            min_exp = std::min(min_exp, e - 24);  // the last mantissa bit
        }
    }
    if (max_exp == -1000) return true;
    if (max_exp - min_exp > 60) return std::nullopt;
    Int128 q[3][3];
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) {
            q[i][k] = static_cast<Int128>(std::ldexp(double(v[i][k]), -min_exp));
        }
    }
    Int128 e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
        e1[k] = q[1][k] - q[0][k];
        e2[k] = q[2][k] - q[0][k];
    }
    // Each difference fits in 62 bits, each product in 124.
    return e1[1] * e2[2] == e1[2] * e2[1] && e1[2] * e2[0] == e1[0] * e2[2] &&
           e1[0] * e2[1] == e1[1] * e2[0];
}

struct SharedCount {
    const char* file;
    std::uint32_t triangles;
};

void PrintTo(const SharedCount& p, std::ostream* out) { *out << p.file; }

class SharedSceneLoad : public ::testing::TestWithParam<SharedCount> {};

TEST_P(SharedSceneLoad, LoadsWithTheCountsItsReadmeGives) {
    RC5D_SHARED_SCENE_OR_SKIP(path, GetParam().file);
    const Scene s = load_obj(path);
    EXPECT_EQ(s.triangle_count(), GetParam().triangles);
    // The README's checker found no zero-area triangle in the decimal text;
    // rounded to float32 a few become exactly flat (oa_dm1 has one). Each
    // flag must agree with an exact integer computation.
    std::uint32_t checked = 0, flat = 0;
    for (std::uint32_t id = 0; id < s.triangle_count(); ++id) {
        const std::optional<bool> exact = zero_area_by_integers(s.vertices(id));
        if (!exact) continue;
        ++checked;
        flat += *exact ? 1 : 0;
        ASSERT_EQ(s.is_degenerate(id), *exact) << "triangle " << id;
    }
    EXPECT_GT(checked, s.triangle_count() * 99 / 100);
    EXPECT_EQ(flat, s.degenerate_count());
    EXPECT_LT(s.degenerate_count(), s.triangle_count() / 1000 + 1);
    EXPECT_FALSE(s.bounds().empty());
    // Loading twice gives the same hash; the hash sees every coordinate.
    EXPECT_EQ(load_obj(path).hash(), s.hash());
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, SharedSceneLoad,
    ::testing::Values(SharedCount{"oa_dm1.obj", 7526}, SharedCount{"oa_dm2.obj", 11917},
                      SharedCount{"oa_dm5.obj", 40223}, SharedCount{"islandctf.obj", 14215},
                      SharedCount{"stanford-bunny.obj", 69451}, SharedCount{"teapot.obj", 6320},
                      SharedCount{"oa_composite_dev.obj", 298460}),
    [](const auto& test) {
        std::string name = test.param.file;
        name = name.substr(0, name.find('.'));
        for (char& c : name) {
            if (c == '-') c = '_';
        }
        return name;
    });

}  // namespace
}  // namespace rc5d::scene
