// The rc5d-cpu command as a process: exit codes, one-line messages that name
// the input, no output file left behind on failure, and outputs that match
// their definitions.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace {

using rc5d::testing::TempDir;

struct RunResult {
    int exit_code;
    std::string out;
    std::string err;
};

std::string quote(const std::string& arg) {
    std::string q = "'";
    for (char c : arg) {
        if (c == '\'') {
            q += "'\\''";
        } else {
            q += c;
        }
    }
    return q + "'";
}

std::string slurp(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

RunResult run(const std::vector<std::string>& args) {
    TempDir io;
    std::string command = quote(RC5D_CPU_EXE);
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on
    // std::string concatenation chains here.
    for (const std::string& a : args) {
        command += ' ';
        command += quote(a);
    }
    command += " >";
    command += quote((io / "out").string());
    command += " 2>";
    command += quote((io / "err").string());
    command += " </dev/null";
    const int status = std::system(command.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(io / "out");
    r.err = slurp(io / "err");
    return r;
}

// One line on stderr, naming every needle; exit code as given.
void expect_failure(const RunResult& r, int code, std::initializer_list<std::string> needles) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not exactly one line: " << r.err;
    for (const std::string& n : needles) {
        EXPECT_NE(r.err.find(n), std::string::npos) << "stderr \"" << r.err << "\" lacks " << n;
    }
}

// Files in `dir`, to check that a failed run left nothing behind.
std::vector<std::string> listing(const std::filesystem::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

class Cli : public ::testing::Test {
protected:
    void SetUp() override {
        scene_ = dir_ / "rooms.obj";
        views_ = dir_ / "rooms.views";
        const RunResult r = run({"gen", "rooms", "--rooms", "2x2", "--seed", "3", "-o", scene_});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        ASSERT_TRUE(std::filesystem::exists(scene_));
        ASSERT_TRUE(std::filesystem::exists(views_));
    }
    void write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ / name, std::ios::binary) << text;
    }
    TempDir dir_;
    std::string scene_, views_;
};

TEST_F(Cli, HelpForTheCommandAndEverySubcommand) {
    const RunResult top = run({"--help"});
    EXPECT_EQ(top.exit_code, 0);
    EXPECT_NE(top.out.find("render"), std::string::npos);
    EXPECT_NE(top.out.find("gen"), std::string::npos);
    for (const auto& sub : std::vector<std::vector<std::string>>{
             {"render", "--help"}, {"gen", "--help"}, {"gen", "rooms", "--help"}}) {
        const RunResult r = run(sub);
        EXPECT_EQ(r.exit_code, 0) << sub[0];
        EXPECT_NE(r.out.find("--"), std::string::npos) << sub[0];
        EXPECT_TRUE(r.err.empty()) << r.err;
    }
    EXPECT_NE(run({"render", "--help"}).out.find("--ids-out"), std::string::npos);
    EXPECT_NE(run({"gen", "rooms", "--help"}).out.find("--detail"), std::string::npos);
}

TEST_F(Cli, BadUsageIsOneLineAndExitCodeTwo) {
    expect_failure(run({}), 2, {"subcommand"});
    expect_failure(run({"frobnicate"}), 2, {"frobnicate"});
    expect_failure(run({"render", scene_, "--views", views_, "-o", dir_ / "a.png", "--bogus"}), 2,
                   {"--bogus"});
    expect_failure(run({"render", scene_, "--views", views_}), 2, {"--output"});
    expect_failure(
        run({"render", scene_, "--views", views_, "--accel", "magic", "-o", dir_ / "a.png"}), 2,
        {"magic"});
    expect_failure(
        run({"render", scene_, "--views", views_, "--size", "64by48", "-o", dir_ / "a.png"}), 2,
        {"--size", "64by48"});
    expect_failure(
        run({"render", scene_, "--views", views_, "--size", "0x48", "-o", dir_ / "a.png"}), 2,
        {"--size"});
    expect_failure(
        run({"render", scene_, "--views", views_, "--view", "999", "-o", dir_ / "a.png"}), 2,
        {"--view", "999", views_});
    expect_failure(run({"render", scene_, "--eye", "1,2,3", "-o", dir_ / "a.png"}), 2, {"--dir"});
    expect_failure(run({"render", scene_, "--eye", "1,2", "--dir", "1,0,0", "--up", "0,0,1", "-o",
                        dir_ / "a.png"}),
                   2, {"--eye", "three numbers"});
    expect_failure(run({"render", scene_, "--eye", "1,2,3", "--dir", "0,0,1", "--up", "0,0,2", "-o",
                        dir_ / "a.png"}),
                   2, {"parallel"});
    expect_failure(run({"render", scene_, "--views", views_, "--eye", "1,2,3", "--dir", "1,0,0",
                        "--up", "0,0,1", "-o", dir_ / "a.png"}),
                   2, {"either --views"});
    // An eye so far away that the rasteriser's depth range overflowed (an
    // internal check aborted); rays are floats, so it is out of range.
    expect_failure(run({"render", scene_, "--accel", "raster", "--eye", "1.79e308,0,0", "--dir",
                        "-1,0,0", "--up", "0,0,1", "-o", dir_ / "a.png"}),
                   2, {"--eye", "beyond the float range"});
    expect_failure(run({"gen", "rooms", "--rooms", "0x3", "-o", dir_ / "x.obj"}), 2, {"--rooms"});
    expect_failure(run({"gen", "rooms", "--detail", "99", "-o", dir_ / "x.obj"}), 2, {"--detail"});
    // Integers are plain decimal: CLI11 alone read "010" as octal 8 and
    // wrapped "-1" to 2^64 - 1, silently.
    for (const char* seed : {"-1", "18446744073709551616", "0x8", "1e3", "", "3 "}) {
        expect_failure(run({"gen", "rooms", "--seed", seed, "-o", dir_ / "x.obj"}), 2, {"--seed"});
    }
    expect_failure(run({"render", scene_, "--views", views_, "--view", "-1", "-o", dir_ / "a.png"}),
                   2, {"--view"});
    expect_failure(
        run({"render", scene_, "--views", views_, "--threads", "0", "-o", dir_ / "a.png"}), 2,
        {"--threads"});
    expect_failure(run({"gen", "rooms", "-o", dir_ / "x.txt"}), 2, {".obj"});
    EXPECT_EQ(listing(dir_.path()), (std::vector<std::string>{"rooms.obj", "rooms.views"}));
}

TEST_F(Cli, BadInputFilesNameTheFileAndLeaveNoOutput) {
    const std::string png = dir_ / "out.png";
    expect_failure(run({"render", dir_ / "missing.obj", "--views", views_, "-o", png}), 2,
                   {"missing.obj", "no such file"});
    write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
    expect_failure(run({"render", dir_ / "nan.obj", "--views", views_, "-o", png}), 2,
                   {"nan.obj:3:", "finite"});
    write("binary.obj", std::string("\x7f"
                                    "ELF\x02\x01\x01\0\0\0",
                                    10));
    expect_failure(run({"render", dir_ / "binary.obj", "--views", views_, "-o", png}), 2,
                   {"binary.obj", "binary"});
    write("bad.views", "0 0 1.5 1 0 0 0 0 1\n");
    expect_failure(run({"render", scene_, "--views", dir_ / "bad.views", "-o", png}), 2,
                   {"bad.views:1:", "10 numbers"});
    expect_failure(run({"render", dir_.path(), "--views", views_, "-o", png}), 2,
                   {"is a directory"});
    expect_failure(run({"render", scene_, "--views", views_, "-o", dir_ / "nowhere" / "a.png"}), 2,
                   {"nowhere", "does not exist"});
    expect_failure(run({"render", scene_, "--views", views_, "-o", ""}), 2, {"empty"});
    // An output over an input, or two outputs on one file.
    expect_failure(run({"render", scene_, "--views", views_, "-o", scene_}), 2,
                   {"-o", "overwrite the scene"});
    expect_failure(run({"render", scene_, "--views", views_, "-o", png, "--ids-out", views_}), 2,
                   {"--ids-out", "overwrite the views"});
    expect_failure(run({"render", scene_, "--views", views_, "-o", png, "--ids-out", png}), 2,
                   {"--ids-out", "same file"});
    // gen checks the views file's name too, before it generates.
    std::filesystem::create_directory(dir_ / "g.views");
    expect_failure(run({"gen", "rooms", "-o", dir_ / "g.obj"}), 2, {"g.views", "is a directory"});
    expect_failure(run({"render", scene_, "--views", views_, "-o", dir_.path()}), 2,
                   {"is a directory"});
    EXPECT_EQ(listing(dir_.path()),
              (std::vector<std::string>{"bad.views", "binary.obj", "g.views", "nan.obj",
                                        "rooms.obj", "rooms.views"}));
}

TEST_F(Cli, AnOutputNameAtTheLengthLimitIsWritten) {
    // 255 bytes, the usual limit: the temporary file once added a suffix to
    // it and failed with 'File name too long'.
    const std::string name = std::string(251, 'a') + ".png";
    const RunResult r =
        run({"render", scene_, "--views", views_, "--size", "8x8", "-o", dir_ / name});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(dir_ / name));
}

TEST_F(Cli, AFailedWriteIsExitCodeOneAndLeavesNothing) {
    // /proc takes no new files, whoever we are.
    expect_failure(run({"render", scene_, "--views", views_, "--size", "16x12", "-o",
                        "/proc/rc5d-cli-test.png"}),
                   1, {"/proc/rc5d-cli-test.png", "cannot"});
    EXPECT_FALSE(std::filesystem::exists("/proc/rc5d-cli-test.png"));
    // Both outputs or neither: an older file where the other one goes stays
    // as it was (it was once replaced, then removed).
    write("old.ids", "older");
    expect_failure(run({"render", scene_, "--views", views_, "--size", "16x12", "-o",
                        "/proc/rc5d-cli-test.png", "--ids-out", dir_ / "old.ids"}),
                   1, {"/proc/rc5d-cli-test.png", "cannot"});
    std::ifstream old(dir_ / "old.ids");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(old), {}), "older");
}

TEST_F(Cli, RenderWritesAPngAndTheRawItemImage) {
    const std::string png = dir_ / "view.png", ids = dir_ / "view.ids";
    const RunResult r = run({"render", scene_, "--views", views_, "--view", "1", "--size", "48x32",
                             "--accel", "bvh", "-o", png, "--ids-out", ids, "--info"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("hash: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("bvh: "), std::string::npos) << r.out;
    const std::string image = slurp(png);
    ASSERT_GT(image.size(), 8u);
    EXPECT_EQ(image.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    const std::string raw = slurp(ids);
    ASSERT_EQ(raw.size(), 48u * 32u * 4u);

    // The naive loop gives the same item image, byte for byte.
    const std::string naive_ids = dir_ / "naive.ids";
    ASSERT_EQ(run({"render", scene_, "--views", views_, "--view", "1", "--size", "48x32", "--accel",
                   "naive", "--mode", "ids", "-o", dir_ / "naive.png", "--ids-out", naive_ids})
                  .exit_code,
              0);
    EXPECT_EQ(slurp(naive_ids), raw);
    // Inside the closed building every ray hits something.
    for (std::size_t p = 0; p < raw.size(); p += 4) {
        ASSERT_NE(raw.substr(p, 4), std::string("\xff\xff\xff\xff", 4)) << "pixel " << p / 4;
    }
}

TEST_F(Cli, RenderByHandAndCostModePrintsItsScale) {
    const RunResult r =
        run({"render", scene_, "--eye", "3,3,1.6", "--dir", "1,0.2,0", "--up", "0,0,1", "--fovy",
             "70", "--size", "40x30", "--mode", "cost", "-o", dir_ / "cost.png", "--threads", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("colour scale 0 (dark) .. "), std::string::npos) << r.out;
    EXPECT_TRUE(std::filesystem::exists(dir_ / "cost.png"));
}

TEST_F(Cli, RasterRenderingMatchesRayCastingAlmostEverywhere) {
    // The rasteriser draws the same picture as the BVH, up to pixels on
    // edges (the raster tests hold every such pixel to account).
    const std::string bvh_ids = dir_ / "bvh.ids";
    ASSERT_EQ(run({"render", scene_, "--views", views_, "--view", "2", "--size", "64x48", "-o",
                   dir_ / "bvh.png", "--ids-out", bvh_ids})
                  .exit_code,
              0);
    for (const char* backend : {"soft", "egl", "osmesa"}) {
        const std::string ids = dir_ / (std::string(backend) + ".ids");
        const RunResult r =
            run({"render", scene_, "--views", views_, "--view", "2", "--size", "64x48", "--accel",
                 "raster", "--backend", backend, "-o", dir_ / (std::string(backend) + ".png"),
                 "--ids-out", ids, "--info"});
        if (r.exit_code == 1 && (r.err.find("no OSMesa backend") != std::string::npos ||
                                 r.err.find("no EGL backend") != std::string::npos)) {
            continue;  // a build without the GL packages says so clearly; nothing more to check
        }
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_NE(r.out.find(std::string("raster: ") + backend + ", 64 x 48"), std::string::npos)
            << r.out;
        // The GL backends say what answered, in the default depth mode.
        EXPECT_EQ(r.out.find(std::string(backend) + ", depth 32f") != std::string::npos,
                  std::string(backend) != "soft")
            << r.out;
        // Only our rasteriser reports what it did with the triangles.
        EXPECT_EQ(r.out.find("batches culled") != std::string::npos, std::string(backend) == "soft")
            << r.out;
        const std::string a = slurp(ids), b = slurp(bvh_ids);
        ASSERT_EQ(a.size(), b.size());
        std::size_t differ = 0;
        for (std::size_t p = 0; p < a.size(); p += 4) differ += a.compare(p, 4, b, p, 4) != 0;
        EXPECT_LT(differ, a.size() / 4 / 100)
            << backend << ": " << differ << " of " << a.size() / 4 << " pixels differ";
    }
}

TEST_F(Cli, RasterOptionsAreChecked) {
    const std::string png = dir_ / "x.png";
    expect_failure(run({"render", scene_, "--views", views_, "--accel", "raster", "--backend",
                        "vulkan", "-o", png}),
                   2, {"vulkan"});
    expect_failure(run({"render", scene_, "--views", views_, "--backend", "soft", "-o", png}), 2,
                   {"--backend", "--accel raster"});
    expect_failure(run({"render", scene_, "--views", views_, "--accel", "raster", "--mode", "cost",
                        "-o", png}),
                   2, {"--mode cost"});
    EXPECT_FALSE(std::filesystem::exists(png));
}

TEST_F(Cli, LeadingZerosAndAPlusAreDecimal) {
    const auto hash_of = [&](const std::string& seed) {
        const RunResult r =
            run({"gen", "rooms", "--rooms", "1x1", "--seed", seed, "-o", dir_ / "z.obj"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return r.out;  // names the scene's hash
    };
    EXPECT_EQ(hash_of("010"), hash_of("10"));
    EXPECT_EQ(hash_of("+10"), hash_of("10"));
    EXPECT_NE(hash_of("8"), hash_of("10"));
}

TEST_F(Cli, GenIsDeterministic) {
    const std::string again = dir_ / "again.obj";
    ASSERT_EQ(run({"gen", "rooms", "--rooms", "2x2", "--seed", "3", "-o", again}).exit_code, 0);
    EXPECT_EQ(slurp(again), slurp(scene_));
    EXPECT_EQ(slurp(dir_ / "again.views"), slurp(views_));
    const std::string other = dir_ / "other.obj";
    ASSERT_EQ(run({"gen", "rooms", "--rooms", "2x2", "--seed", "4", "-o", other}).exit_code, 0);
    EXPECT_NE(slurp(other), slurp(scene_));
}

}  // namespace
