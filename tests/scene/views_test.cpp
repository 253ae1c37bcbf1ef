// Views files: the format of DESIGN.md, its errors, and the shared files.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene/camera.h"
#include "scene/views.h"
#include "test_support.h"

namespace rc5d::scene {
namespace {

using rc5d::testing::expect_error;

std::vector<Viewpoint> parse(const std::string& text) { return parse_views(text, "test.views"); }

void expect_bad(const std::string& text, std::initializer_list<std::string> needles) {
    expect_error([&] { (void)parse(text); }, ErrorKind::kBadInput, needles);
}

TEST(Views, ParsesEveryFieldWithCommentsAndBlankLines) {
    const auto views = parse(
        "# header\n\n1 2 3  0 0 -1\t0 1 0 45 # trailing\r\n"
        "-1.5 0 2e1 1 1 0 0 0 1 90\n");
    ASSERT_EQ(views.size(), 2u);
    EXPECT_EQ(views[0].position, glm::dvec3(1, 2, 3));
    EXPECT_EQ(views[0].direction, glm::dvec3(0, 0, -1));
    EXPECT_EQ(views[0].up, glm::dvec3(0, 1, 0));
    EXPECT_EQ(views[0].fovy_degrees, 45.0);
    EXPECT_EQ(views[1].position, glm::dvec3(-1.5, 0, 20));
    EXPECT_EQ(views[1].fovy_degrees, 90.0);
}

TEST(Views, FormatReadsBackExactly) {
    std::vector<Viewpoint> views(2);
    views[0].position = {0.1, -2.0 / 3.0, 1e-9};
    views[0].direction = {1, 2, 3};
    views[0].up = {0, 0, 1};
    views[0].fovy_degrees = 59.999999999;
    views[1].position = {1e10, 5, 6};
    const auto again = parse(format_views(views, "made by a test"));
    ASSERT_EQ(again.size(), 2u);
    EXPECT_EQ(again[0].position, views[0].position);
    EXPECT_EQ(again[0].fovy_degrees, views[0].fovy_degrees);
    EXPECT_EQ(again[1].position, views[1].position);
}

TEST(ViewsErrors, WrongFieldCount) {
    expect_bad("0 0 0 0 0 -1 0 1 0 60\n0 0 0 0 0 -1 0 1 0\n",
               {"test.views:2:", "10 numbers", "has 9"});
    expect_bad("0 0 0 0 0 -1 0 1 0 60 7\n", {"test.views:1:", "has 11"});
}

TEST(ViewsErrors, NotNumbersOrNotFinite) {
    expect_bad("0 0 zero 0 0 -1 0 1 0 60\n", {"test.views:1:", "'zero' is not a number"});
    expect_bad("0 0 0 nan 0 -1 0 1 0 60\n", {"test.views:1:", "'nan' is not a finite"});
    expect_bad("0 0 0 0 0 -1 0 1 0 inf\n", {"'inf' is not a finite"});
    expect_bad("0 0 0 0 0 -1 0 1 0 1e999\n", {"not a finite"});
}

TEST(ViewsErrors, ZeroOrParallelVectors) {
    expect_bad("0 0 0 0 0 0 0 1 0 60\n", {"test.views:1:", "direction has zero length"});
    expect_bad("0 0 0 0 0 -1 0 0 0 60\n", {"test.views:1:", "up vector has zero length"});
    expect_bad("0 0 0 0 0 -1 0 0 2 60\n", {"test.views:1:", "parallel"});
    expect_bad("0 0 0 0 1 0 0 -3 0 60\n", {"parallel"});
}

TEST(Views, VectorsFarFromUnitLengthStillHaveADirection) {
    // Their squares overflow or underflow a double.
    for (const char* text : {"0 0 0 0 0 -1e200 0 1 0 60\n", "0 0 0 0 0 -1e-170 0 1e-170 0 60\n",
                             "0 0 0 0 0 -1 0 1e300 0 60\n"}) {
        const auto views = parse(text);
        ASSERT_EQ(views.size(), 1u) << text;
        const PinholeCamera camera(views[0], 4, 4);
        EXPECT_EQ(camera.forward(), glm::dvec3(0, 0, -1)) << text;
    }
}

TEST(ViewsErrors, PositionBeyondTheFloatRangeOfRays) {
    expect_bad("1e39 0 0 -1 0 0 0 0 1 60\n", {"test.views:1:", "beyond the float range"});
    expect_bad("0 0 -1.79e308 0 0 1 0 1 0 60\n", {"beyond the float range"});
    EXPECT_EQ(parse("3e38 0 0 -1 0 0 0 0 1 60\n").size(), 1u);
}

TEST(ViewsErrors, FieldOfViewOutOfRange) {
    expect_bad("0 0 0 0 0 -1 0 1 0 0\n", {"test.views:1:", "field of view"});
    expect_bad("0 0 0 0 0 -1 0 1 0 180\n", {"field of view"});
    expect_bad("0 0 0 0 0 -1 0 1 0 -30\n", {"field of view"});
}

TEST(ViewsErrors, EmptyOrNoViewsOrTruncated) {
    expect_bad("", {"test.views", "empty"});
    expect_bad("# only comments\n\n", {"test.views", "no views"});
    expect_bad("0 0 0 0 0 -1 0 1 0 60\n0 0 0 0 0", {"test.views:2:", "truncated"});
    expect_bad("0 0 0 0 0 -1 0 1 0 60\n\x80\n", {"test.views:2:", "UTF-8"});
}

TEST(ViewsErrors, MissingFile) {
    expect_error([] { (void)load_views("no/such/dir/x.views"); }, ErrorKind::kBadInput,
                 {"no/such/dir/x.views", "no such file"});
}

TEST(Views, SharedViewsFilesAllLoad) {
    RC5D_SHARED_SCENE_OR_SKIP(dir, "");
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".views") continue;
        SCOPED_TRACE(entry.path().string());
        const auto views = load_views(entry.path());
        EXPECT_GT(views.size(), 0u);
        for (const Viewpoint& v : views) EXPECT_EQ(viewpoint_problem(v), "");
        ++files;
    }
    EXPECT_GE(files, 7);
}

}  // namespace
}  // namespace rc5d::scene
