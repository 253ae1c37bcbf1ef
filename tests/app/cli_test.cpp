// The rc5d-cpu command as a process: exit codes, one-line messages that name
// the input, no output file left behind on failure, and outputs that match
// their definitions.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "kdtree5d/build.h"
#include "kdtree5d/classify.h"
#include "kdtree5d/file.h"
#include "kdtree5d/shoot.h"
#include "raster/soft_renderer.h"
#include "scene/camera.h"
#include "scene/obj.h"
#include "scene/views.h"
#include "test_support.h"
#include "visibility/box_overlap.h"
#include "visibility/root_box.h"
#include "visibility/sampling.h"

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

// Runs the program; its stdout goes to `stdout_path` when given (then
// RunResult::out is empty).
RunResult run(const std::vector<std::string>& args, const std::string& stdout_path = "") {
    TempDir io;
    std::string command = quote(RC5D_CPU_EXE);
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on
    // std::string concatenation chains here.
    for (const std::string& a : args) {
        command += ' ';
        command += quote(a);
    }
    command += " >";
    command += quote(stdout_path.empty() ? (io / "out").string() : stdout_path);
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
    EXPECT_NE(top.out.find("cell"), std::string::npos);
    for (const auto& sub : std::vector<std::vector<std::string>>{{"render", "--help"},
                                                                 {"cell", "--help"},
                                                                 {"gen", "--help"},
                                                                 {"gen", "rooms", "--help"}}) {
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

// Sizes ------------------------------------------------------------------------

TEST_F(Cli, ASizeBeyondTheRasterisersLimitIsBadUsage) {
    // The rasteriser's viewport stops at 4096 a side (an internal check
    // aborted with 134); the rays go to 16384.
    const std::string png = dir_ / "big.png";
    for (const char* size : {"4097x1", "1x4097"}) {
        expect_failure(run({"render", scene_, "--views", views_, "--accel", "raster", "--size",
                            size, "-o", png}),
                       2, {"--size", "4096", "--accel raster", size});
    }
    expect_failure(run({"render", scene_, "--views", views_, "--size", "16385x1", "-o", png}), 2,
                   {"--size", "16384"});
    EXPECT_FALSE(std::filesystem::exists(png));
    const RunResult rays =
        run({"render", scene_, "--views", views_, "--size", "4097x1", "-o", png});
    EXPECT_EQ(rays.exit_code, 0) << rays.err;
    // --help states every limit.
    const std::string help = run({"render", "--help"}).out;
    EXPECT_NE(help.find("4096"), std::string::npos) << help;
    EXPECT_NE(help.find("16384"), std::string::npos) << help;
    EXPECT_NE(help.find("4 GiB"), std::string::npos) << help;
    const std::string gen_help = run({"gen", "rooms", "--help"}).out;
    EXPECT_NE(gen_help.find("1..64"), std::string::npos) << gen_help;
    EXPECT_NE(gen_help.find("1 (coarse) .. 8 (fine)"), std::string::npos) << gen_help;
}

// Outputs that are not plain files -----------------------------------------------

bool is_char_device(const std::string& path) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

TEST_F(Cli, DevNullStaysADevice) {
    // As root, the rename of the temporary once replaced /dev/null with a
    // regular file.
    ASSERT_TRUE(is_char_device("/dev/null"));
    const RunResult r = run({"render", scene_, "--views", views_, "--size", "8x8", "-o",
                             dir_ / "a.png", "--ids-out", "/dev/null"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(is_char_device("/dev/null"));
    const RunResult png =
        run({"render", scene_, "--views", views_, "--size", "8x8", "-o", "/dev/null"});
    EXPECT_EQ(png.exit_code, 0) << png.err;
    EXPECT_TRUE(is_char_device("/dev/null"));
    // Nothing left in /dev.
    for (const auto& e : std::filesystem::directory_iterator("/dev")) {
        EXPECT_EQ(e.path().filename().string().rfind(".rc5d-", 0), std::string::npos) << e.path();
    }
}

TEST_F(Cli, AFifoOutputIsWrittenThrough) {
    const std::string fifo = dir_ / "image.fifo";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    std::string received;
    std::thread reader([&] { received = slurp(fifo); });
    const RunResult r = run({"render", scene_, "--views", views_, "--size", "16x12", "-o", fifo});
    reader.join();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    ASSERT_GT(received.size(), 8u);
    EXPECT_EQ(received.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    struct stat st {};
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    // The same bytes as a file gets.
    ASSERT_EQ(run({"render", scene_, "--views", views_, "--size", "16x12", "-o", dir_ / "ref.png"})
                  .exit_code,
              0);
    EXPECT_EQ(received, slurp(dir_ / "ref.png"));
}

TEST_F(Cli, ASymlinkOutputStaysALinkAndItsTargetGetsTheContent) {
    std::filesystem::create_directory(dir_ / "real");
    // A link to a file not there yet, and one to an older file, relative.
    std::filesystem::create_symlink("real/new.png", dir_ / "new-link.png");
    write("real/old.ids", "older");
    std::filesystem::create_symlink("real/old.ids", dir_ / "old-link.ids");
    const RunResult r = run({"render", scene_, "--views", views_, "--size", "16x12", "-o",
                             dir_ / "new-link.png", "--ids-out", dir_ / "old-link.ids"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::is_symlink(dir_ / "new-link.png"));
    EXPECT_TRUE(std::filesystem::is_symlink(dir_ / "old-link.ids"));
    EXPECT_EQ(std::filesystem::read_symlink(dir_ / "new-link.png"), "real/new.png");
    EXPECT_EQ(slurp(dir_ / "real/new.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(slurp(dir_ / "real/old.ids").size(), 16u * 12u * 4u);
    // The temporaries went beside the targets, and were renamed.
    EXPECT_EQ(listing(dir_ / "real"), (std::vector<std::string>{"new.png", "old.ids"}));
}

// Two names for one file -------------------------------------------------------

TEST_F(Cli, TwoNamesForOneFileAreTheSameOutput) {
    const std::string png = dir_ / "x.png";
    std::filesystem::create_directory(dir_ / "sub");
    std::filesystem::create_symlink("x.png", dir_ / "link.png");
    const std::filesystem::path cwd = std::filesystem::current_path();
    std::filesystem::current_path(dir_.path());
    const std::string here_sub = "sub/../x.png";
    // Relative, through ./ and ../, absolute, and through a link; none of
    // them exists yet.
    for (const std::string& other :
         {std::string("./x.png"), here_sub, png, (dir_ / "link.png").string()}) {
        expect_failure(run({"render", scene_, "--views", views_, "--size", "8x8", "-o", "x.png",
                            "--ids-out", other}),
                       2, {"--ids-out", "same file", other});
    }
    // An output through a link to an input.
    std::filesystem::create_symlink(scene_, dir_ / "scene-link.png");
    expect_failure(run({"render", scene_, "--views", views_, "-o", "scene-link.png"}), 2,
                   {"-o", "overwrite the scene"});
    expect_failure(
        run({"render", scene_, "--views", views_, "-o", "a.png", "--ids-out", "./rooms.views"}), 2,
        {"--ids-out", "overwrite the views"});
    // gen: a views name that is a link to the scene's name.
    std::filesystem::create_symlink("g.obj", dir_ / "g.views");
    expect_failure(run({"gen", "rooms", "--rooms", "1x1", "-o", "g.obj"}), 2,
                   {"g.views", "same file", "g.obj"});
    std::filesystem::current_path(cwd);
    EXPECT_EQ(listing(dir_.path()),
              (std::vector<std::string>{"g.views", "link.png", "rooms.obj", "rooms.views",
                                        "scene-link.png", "sub"}));
}

// Signals ------------------------------------------------------------------------

// Starts the program with `args` (stdout and stderr to /dev/null) and returns
// its pid; SIGINT and SIGTERM are at their default action in it whatever the
// test runner set.
pid_t spawn(const std::vector<std::string>& args) {
    std::vector<std::string> storage = {RC5D_CPU_EXE};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::signal(SIGINT, SIG_DFL);
        ::signal(SIGTERM, SIG_DFL);
        const int null = ::open("/dev/null", O_RDWR);
        ::dup2(null, 0);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

bool has_temporary(const std::filesystem::path& dir) {
    const std::vector<std::string> names = listing(dir);
    return std::any_of(names.begin(), names.end(), [](const std::string& n) {
        return n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0;
    });
}

// Waits for a temporary in `dir`, stops the process with `signal`, and
// checks that it ended by that signal with no temporary left.
void stop_once_a_temporary_exists(pid_t pid, int signal, const std::filesystem::path& dir) {
    ASSERT_GT(pid, 0);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!has_temporary(dir) && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const bool seen = has_temporary(dir);
    ::kill(pid, signal);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(seen) << "no temporary file appeared";
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
    EXPECT_EQ(WTERMSIG(status), signal);
    EXPECT_FALSE(has_temporary(dir));
}

TEST_F(Cli, AStopSignalRemovesTheTemporaries) {
    // Outputs are written as temporaries first, then those in place: an
    // --ids-out FIFO that nobody reads holds the run there, with the PNG's
    // temporary complete on disk, for as long as the test needs.
    const std::string fifo = dir_ / "ids.fifo";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    stop_once_a_temporary_exists(spawn({"render", scene_, "--views", views_, "--size", "300x300",
                                        "-o", dir_ / "a.png", "--ids-out", fifo}),
                                 SIGTERM, dir_.path());
    EXPECT_FALSE(std::filesystem::exists(dir_ / "a.png"));
    // gen writes its scene's temporary, then the views FIFO.
    TempDir gen_dir;
    ASSERT_EQ(::mkfifo((gen_dir / "g.views").c_str(), 0600), 0);
    stop_once_a_temporary_exists(spawn({"gen", "rooms", "--rooms", "2x2", "-o", gen_dir / "g.obj"}),
                                 SIGINT, gen_dir.path());
    EXPECT_EQ(listing(gen_dir.path()), (std::vector<std::string>{"g.views"}));
}

// Inputs that are pipes ------------------------------------------------------------

TEST_F(Cli, AFifoInputWithNoWriterIsAnErrorNotAHang) {
    const std::string fifo = dir_ / "nobody.fifo";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string png = dir_ / "a.png";
    const auto start = std::chrono::steady_clock::now();
    expect_failure(run({"render", fifo, "--views", views_, "-o", png}), 2, {fifo, "FIFO"});
    expect_failure(run({"render", scene_, "--views", fifo, "-o", png}), 2, {fifo, "FIFO"});
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
    EXPECT_FALSE(std::filesystem::exists(png));
}

TEST_F(Cli, APipeWithAWriterIsRead) {
    // As <(cat rooms.obj) passes it: /dev/fd/N of a pipe that a writer holds.
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    ASSERT_EQ(::fcntl(fds[1], F_SETFD, FD_CLOEXEC), 0);  // the program holds no write end
    const std::string scene = slurp(scene_);
    std::thread writer([&] {
        std::size_t done = 0;
        while (done < scene.size()) {
            const ssize_t n = ::write(fds[1], scene.data() + done, scene.size() - done);
            if (n <= 0) break;
            done += static_cast<std::size_t>(n);
        }
        ::close(fds[1]);
    });
    const RunResult r = run({"render", "/dev/fd/" + std::to_string(fds[0]), "--views", views_,
                             "--size", "8x8", "-o", dir_ / "a.png"});
    writer.join();
    ::close(fds[0]);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(dir_ / "a.png"));
}

// Messages -------------------------------------------------------------------------

// The message after "rc5d-cpu ...: " reads in our voice: lower case (or an
// option), never CLI11's own phrases.
void expect_our_voice(const RunResult& r) {
    const std::size_t colon = r.err.find(": ");
    ASSERT_NE(colon, std::string::npos) << r.err;
    const char first = r.err[colon + 2];
    EXPECT_TRUE((first >= 'a' && first <= 'z') || first == '-' || first == '\'') << r.err;
    for (const char* phrase : {"At Most", "Could not convert", "A subcommand", "The following",
                               "required TEXT", "not in {"}) {
        EXPECT_EQ(r.err.find(phrase), std::string::npos) << r.err;
    }
}

TEST_F(Cli, UsageErrorsNameWhatWasTypedAndWhatIsAllowed) {
    const std::string png = dir_ / "a.png";
    const RunResult castle = run({"gen", "castle"});
    expect_failure(castle, 2, {"unknown subcommand", "'castle'", "rooms"});
    expect_our_voice(castle);
    const RunResult bogus = run({"--bogus"});
    expect_failure(bogus, 2, {"unknown option", "'--bogus'", "render"});
    expect_our_voice(bogus);
    const RunResult rooms = run({"gen", "rooms", "--rooms", "4", "-o", dir_ / "x.obj"});
    expect_failure(rooms, 2, {"--rooms", "4x4"});
    EXPECT_EQ(rooms.err.find("640x480"), std::string::npos) << rooms.err;
    const RunResult detail =
        run({"gen", "rooms", "--detail", "99999999999999999999", "-o", dir_ / "x.obj"});
    expect_failure(detail, 2, {"--detail", "1..8"});
    EXPECT_EQ(detail.err.find("2147483647"), std::string::npos) << detail.err;
    const RunResult twice =
        run({"render", scene_, "--views", views_, "-o", png, "--size", "8x8", "--size", "9x9"});
    expect_failure(twice, 2, {"--size", "2 times", "once"});
    expect_our_voice(twice);
    const RunResult fovy = run({"render", scene_, "--eye", "0,0,0", "--dir", "1,0,0", "--up",
                                "0,0,1", "--fovy", "abc", "-o", png});
    expect_failure(fovy, 2, {"--fovy", "'abc'", "finite number"});
    expect_our_voice(fovy);
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"render", scene_, "--views", views_, "--info=maybe", "-o", png},
             {"render", scene_, "--views", views_, "-o"},
             {"render", scene_, "--views", views_, "--accel", "magic", "-o", png},
             {"render", scene_, "extra", "--views", views_, "-o", png},
             {"render"},
             {"gen"},
             {}}) {
        const RunResult r = run(args);
        expect_failure(r, 2, {});
        expect_our_voice(r);
    }
    EXPECT_FALSE(std::filesystem::exists(png));
}

TEST_F(Cli, AFailedWriteToStdoutIsExitCodeOne) {
    expect_failure(
        run({"render", scene_, "--views", views_, "--size", "8x8", "--info", "-o", dir_ / "a.png"},
            "/dev/full"),
        1, {"standard output"});
    expect_failure(run({"--help"}, "/dev/full"), 1, {"standard output"});
    expect_failure(run({"gen", "rooms", "--rooms", "1x1", "-o", dir_ / "g.obj"}, "/dev/full"), 1,
                   {"standard output"});
}

TEST_F(Cli, AnOutputNameTooLongIsBadUsage) {
    // 256 bytes, one past the usual limit: the user's input, so exit 2 (the
    // rename failed with exit 1).
    const std::string name = std::string(252, 'a') + ".png";
    expect_failure(run({"render", scene_, "--views", views_, "--size", "8x8", "-o", dir_ / name}),
                   2, {"file name", "255"});
    expect_failure(run({"render", scene_, "--views", views_, "--size", "8x8", "-o",
                        dir_ / "rooms.obj" / "a.png"}),
                   2, {"rooms.obj", "not a folder"});
    EXPECT_EQ(listing(dir_.path()), (std::vector<std::string>{"rooms.obj", "rooms.views"}));
}

TEST_F(Cli, AnOutputFolderThatTakesNoFilesIsBadUsage) {
    // sysfs refuses new files to root too (EACCES, or EROFS mounted read
    // only): the place the user named, so exit 2 like an unreadable input.
    if (!std::filesystem::is_directory("/sys/kernel")) GTEST_SKIP() << "no /sys/kernel here";
    expect_failure(run({"render", scene_, "--views", views_, "--size", "8x8", "-o",
                        "/sys/kernel/rc5d-cli-test.png"}),
                   2, {"/sys/kernel/rc5d-cli-test.png", "cannot create"});
    EXPECT_FALSE(std::filesystem::exists("/sys/kernel/rc5d-cli-test.png"));
}

}  // namespace

// The cell command -------------------------------------------------------------------

namespace {

using rc5d::visibility::RootBox;

std::string exact(double x) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", x);
    return text;
}

// A box inside the scene's root box: the fractions [a, b] of its extent on
// every axis, written so that it reads back bit for bit.
std::string box_arg(const RootBox& root, double a, double b, glm::dvec3* lo = nullptr,
                    glm::dvec3* hi = nullptr) {
    glm::dvec3 l, h;
    std::string text;
    for (int k = 0; k < 3; ++k) {
        l[k] = root.lo[k] + a * (root.hi[k] - root.lo[k]);
        h[k] = root.lo[k] + b * (root.hi[k] - root.lo[k]);
    }
    for (int k = 0; k < 3; ++k) text += exact(l[k]) + ",";
    for (int k = 0; k < 3; ++k) text += exact(h[k]) + (k < 2 ? "," : "");
    if (lo != nullptr) *lo = l;
    if (hi != nullptr) *hi = h;
    return text;
}

// The width and height in a PNG's IHDR chunk.
std::pair<std::uint32_t, std::uint32_t> png_size(const std::string& png) {
    const auto be32 = [&](std::size_t at) {
        return std::uint32_t(std::uint8_t(png[at])) << 24 |
               std::uint32_t(std::uint8_t(png[at + 1])) << 16 |
               std::uint32_t(std::uint8_t(png[at + 2])) << 8 |
               std::uint32_t(std::uint8_t(png[at + 3]));
    };
    if (png.size() < 24 || png.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 ||
        png.compare(12, 4, "IHDR") != 0) {
        return {0, 0};
    }
    return {be32(16), be32(20)};
}

}  // namespace

TEST_F(Cli, CellJsonIsTheLibrarysCandidateSetOfTheSameCell) {
    const rc5d::scene::Scene scene = rc5d::scene::load_obj(scene_);
    const RootBox root = rc5d::visibility::root_box(scene);
    glm::dvec3 lo, hi;
    // A corner of the scene: walls and floor in the box, and rooms beyond it.
    const std::string box = box_arg(root, 0.02, 0.3, &lo, &hi);
    const RunResult r = run({"cell", scene_, "--face", "-Y", "--box", box, "--uv", "-0.5,0.25,-1,1",
                             "--resolution", "32", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);

    rc5d::Cell5D cell = rc5d::Cell5D::root(rc5d::DirectionFace{3}, root.lo, root.hi);
    cell.lo = lo;
    cell.hi = hi;
    cell.u0 = -0.5;
    cell.u1 = 0.25;
    cell.v0 = -1.0;
    cell.v1 = 1.0;
    rc5d::visibility::SamplingConfig config;
    config.resolution = 32;
    std::vector<std::uint32_t> all(scene.triangle_count());
    std::iota(all.begin(), all.end(), 0u);
    rc5d::raster::SoftRenderer renderer;
    const rc5d::visibility::CandidateSet set =
        rc5d::visibility::candidate_set(scene, cell, all, {}, config, renderer, root.lo, root.hi);

    const std::vector<std::uint32_t> ids = j.at("candidates").get<std::vector<std::uint32_t>>();
    EXPECT_EQ(ids, set.ids);
    EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
    EXPECT_GT(ids.size(), 0u);
    EXPECT_EQ(j.at("samples").at("point").get<std::size_t>(), set.stats.point_samples_taken);
    EXPECT_EQ(j.at("samples").at("area").get<std::size_t>(), set.stats.area_samples_taken);
    EXPECT_GT(j.at("samples").at("point").get<std::size_t>(), 0u);
    EXPECT_GT(j.at("samples").at("area").get<std::size_t>(), 0u);
    EXPECT_GE(j.at("seconds").get<double>(), 0.0);
    // box_overlap by brute force over the candidates.
    std::size_t overlapping = 0;
    for (const std::uint32_t id : ids) {
        const auto v = scene.vertices(id);
        overlapping += rc5d::visibility::triangle_overlaps_box(v[0], v[1], v[2], lo, hi);
    }
    EXPECT_EQ(j.at("box_overlap").get<std::size_t>(), overlapping);
    EXPECT_GT(overlapping, 0u);
    EXPECT_LT(overlapping, ids.size());
    // The parameters are there, sampling included.
    EXPECT_EQ(j.at("parameters").at("face"), "-Y");
    EXPECT_EQ(j.at("parameters").at("sampling").at("resolution"), 32);
    EXPECT_EQ(j.at("parameters").at("sampling").at("sample_depth"), config.sample_depth);
    // The face by number is the same cell; the text report says the same.
    const RunResult by_number = run({"cell", scene_, "--face", "3", "--box", box, "--uv",
                                     "-0.5,0.25,-1,1", "--resolution", "32", "--json"});
    ASSERT_EQ(by_number.exit_code, 0) << by_number.err;
    EXPECT_EQ(nlohmann::json::parse(by_number.out).at("candidates"), j.at("candidates"));
    const RunResult text = run({"cell", scene_, "--face", "-Y", "--box", box, "--uv",
                                "-0.5,0.25,-1,1", "--resolution", "32"});
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_NE(text.out.find("candidates: " + std::to_string(ids.size()) + " (" +
                            std::to_string(overlapping) + " overlap the box"),
              std::string::npos)
        << text.out;
    EXPECT_NE(text.out.find("samples: " + std::to_string(set.stats.point_samples_taken) +
                            " point, " + std::to_string(set.stats.area_samples_taken) + " area"),
              std::string::npos)
        << text.out;
}

TEST_F(Cli, CellBadInputNamesTheOption) {
    const RootBox root = rc5d::visibility::root_box(rc5d::scene::load_obj(scene_));
    const std::string box = box_arg(root, 0.25, 0.5);
    const auto cell = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"cell",  scene_, "--face", "+X",
                                         "--box", box,    "--uv",   "-1,1,-1,1"};
        // A later --face, --box or --uv replaces the default one above.
        for (std::size_t k = 0; k + 1 < extra.size(); k += 2) {
            const auto it = std::find(args.begin(), args.end(), extra[k]);
            if (it != args.end()) {
                *(it + 1) = extra[k + 1];
            } else {
                args.push_back(extra[k]);
                args.push_back(extra[k + 1]);
            }
        }
        if (extra.size() % 2 == 1) args.push_back(extra.back());
        return run(args);
    };
    const std::string sheet = dir_ / "sheet.png";
    const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> cases = {
        {{"--face", "+W"}, {"--face", "'+W'", "+X"}},
        {{"--face", "6"}, {"--face", "'6'"}},
        {{"--box", "0,0,0,1,1"}, {"--box", "six numbers"}},
        {{"--box", "0,0,0,1,1,1,1"}, {"--box", "six numbers"}},
        {{"--box", "0,0,nan,1,1,1"}, {"--box", "'nan'", "finite"}},
        {{"--box", "0,0,,1,1,1"}, {"--box", "six numbers"}},
        {{"--box", "1,0,0,0,1,1"}, {"--box", "inverted along x"}},
        {{"--box", "0,2,0,1,2,1"}, {"--box", "no extent along y"}},
        {{"--box", box_arg(root, -0.5, 0.5)}, {"--box", "inside the scene's root box"}},
        {{"--box", box_arg(root, 0.5, 1.5)}, {"--box", "inside the scene's root box"}},
        {{"--uv", "-1,1,-1"}, {"--uv", "four numbers"}},
        {{"--uv", "-1.5,1,-1,1"}, {"--uv", "[-1, 1]", "-1.5"}},
        {{"--uv", "0.5,0.25,-1,1"}, {"--uv", "u0 = 0.5", "below u1"}},
        {{"--uv", "-1,1,0,0"}, {"--uv", "v0 = 0", "below v1"}},
        {{"--backend", "vulkan"}, {"--backend", "'vulkan'"}},
        {{"--gl-depth", "24"}, {"--gl-depth", "egl"}},
        {{"--sample-depth", "11"}, {"--sample-depth", "0..10", "not 11"}},
        {{"--sample-depth", "-1"}, {"--sample-depth"}},
        {{"--min-sample-depth", "3"}, {"--min-sample-depth", "--sample-depth", "not 3"}},
        {{"--sample-depth-fall", "0"}, {"--sample-depth-fall", "at least 1"}},
        {{"--resolution", "48"}, {"--resolution", "power of two", "--tiles", "not 48"}},
        {{"--resolution", "8192"}, {"--resolution", "4096"}},
        {{"--min-resolution", "128"}, {"--min-resolution", "--resolution", "not 128"}},
        {{"--resolution-fall", "0"}, {"--resolution-fall", "at least 1"}},
        {{"--tiles", "3"}, {"--tiles", "power of two", "not 3"}},
        {{"--error-threshold", "1.5"}, {"--error-threshold", "[0, 1]", "not 1.5"}},
        {{"--error-threshold", "abc"}, {"--error-threshold", "'abc'", "finite number"}},
        {{"--point-depth", "x"}, {"--point-depth", "'x'"}},
        {{"--minor-depth-drop", "0x1"}, {"--minor-depth-drop"}},
        {{"--sheet", (dir_ / "nowhere" / "s.png").string()}, {"--sheet", "nowhere", "not exist"}},
        {{"--sheet", scene_}, {"--sheet", "overwrite the scene"}},
    };
    for (const auto& [extra, needles] : cases) {
        SCOPED_TRACE(extra.front() + " " + extra.back());
        const RunResult r = cell(extra);
        expect_failure(r, 2, std::initializer_list<std::string>{});
        for (const std::string& n : needles) {
            EXPECT_NE(r.err.find(n), std::string::npos) << "stderr \"" << r.err << "\" lacks " << n;
        }
        expect_our_voice(r);
    }
    // Missing options are named too.
    expect_failure(run({"cell", scene_, "--box", box, "--uv", "-1,1,-1,1"}), 2, {"--face"});
    expect_failure(run({"cell", scene_, "--face", "0", "--uv", "-1,1,-1,1"}), 2, {"--box"});
    expect_failure(run({"cell", scene_, "--face", "0", "--box", box}), 2, {"--uv"});
    EXPECT_EQ(listing(dir_.path()), (std::vector<std::string>{"rooms.obj", "rooms.views"}));
}

TEST_F(Cli, CellSheetIsAPngOfTheReportedSizeOrNothing) {
    const RootBox root = rc5d::visibility::root_box(rc5d::scene::load_obj(scene_));
    const std::string box = box_arg(root, 0.3, 0.45);
    const std::string sheet = dir_ / "sheet.png";
    const RunResult r =
        run({"cell", scene_, "--face", "+Z", "--box", box, "--uv", "-1,1,-1,1", "--sample-depth",
             "1", "--resolution", "16", "--sheet", sheet, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const auto [width, height] = png_size(slurp(sheet));
    EXPECT_EQ(width, j.at("sheet").at("width").get<std::uint32_t>());
    EXPECT_EQ(height, j.at("sheet").at("height").get<std::uint32_t>());
    // Eight 128-pixel pictures a row, and a row at least for each kind.
    EXPECT_GE(width, 8u * 128u);
    EXPECT_GE(height, 2u * 128u);
    // A cell with more samples has a taller sheet.
    const RunResult deeper =
        run({"cell", scene_, "--face", "+Z", "--box", box, "--uv", "-1,1,-1,1", "--sample-depth",
             "3", "--error-threshold", "0", "--resolution", "16", "--sheet", sheet, "--json"});
    ASSERT_EQ(deeper.exit_code, 0) << deeper.err;
    EXPECT_GT(png_size(slurp(sheet)).second, height);
    EXPECT_EQ(png_size(slurp(sheet)).second,
              nlohmann::json::parse(deeper.out).at("sheet").at("height").get<std::uint32_t>());
    // A failure writes nothing (and leaves an older sheet as it was).
    const std::string before = slurp(sheet);
    const std::string fresh = dir_ / "fresh.png";
    expect_failure(
        run({"cell", scene_, "--face", "+Z", "--box", box, "--uv", "-1,1,1,-1", "--sheet", fresh}),
        2, {"--uv"});
    expect_failure(run({"cell", scene_, "--face", "+Z", "--box", box_arg(root, 0.5, 2.0), "--uv",
                        "-1,1,-1,1", "--sheet", sheet}),
                   2, {"--box"});
    EXPECT_FALSE(std::filesystem::exists(fresh));
    EXPECT_EQ(slurp(sheet), before);
}

TEST_F(Cli, CellOnTheEglBackendGivesASet) {
    const RootBox root = rc5d::visibility::root_box(rc5d::scene::load_obj(scene_));
    const std::string box = box_arg(root, 0.3, 0.45);
    const std::vector<std::string> args = {"cell", scene_,      "--face",       "+X", "--box", box,
                                           "--uv", "-1,1,-1,1", "--resolution", "32", "--json"};
    std::vector<std::string> egl = args;
    egl.insert(egl.end(), {"--backend", "egl"});
    const RunResult r = run(egl);
    if (r.exit_code == 1) GTEST_SKIP() << "the egl backend cannot run here: " << r.err;
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const RunResult soft = run(args);
    ASSERT_EQ(soft.exit_code, 0) << soft.err;
    const nlohmann::json a = nlohmann::json::parse(r.out), b = nlohmann::json::parse(soft.out);
    // The box overlaps do not depend on the renderer; what samples see differs
    // at most on edges and ties.
    EXPECT_EQ(a.at("box_overlap"), b.at("box_overlap"));
    EXPECT_GT(a.at("candidates").size(), a.at("box_overlap").get<std::size_t>());
    EXPECT_EQ(a.at("parameters").at("backend"), "egl");
    EXPECT_EQ(a.at("parameters").at("gl_depth"), "32f");
}

TEST_F(Cli, CellHelpShowsTheSamplingDefaults) {
    const RunResult r = run({"cell", "--help"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const rc5d::visibility::SamplingConfig defaults;
    for (const auto& [option, value] : std::vector<std::pair<std::string, std::string>>{
             {"--sample-depth", std::to_string(defaults.sample_depth)},
             {"--resolution", std::to_string(defaults.resolution)},
             {"--tiles", std::to_string(defaults.tiles)},
             {"--error-threshold", "0.1"},
             {"--point-depth", std::to_string(defaults.point_depth)}}) {
        const std::size_t at = r.out.find(option + " ");
        ASSERT_NE(at, std::string::npos) << option << " in " << r.out;
        const std::size_t line_end = r.out.find('\n', at);
        const std::string line = r.out.substr(at, line_end - at);
        EXPECT_NE(line.find(value), std::string::npos) << line;
    }
    EXPECT_NE(r.out.find("--sheet"), std::string::npos);
}

// build and info ---------------------------------------------------------------

namespace {

// A small scene and light sampling: a build of a second or so.
class BuildCli : public ::testing::Test {
protected:
    void SetUp() override {
        scene_ = dir_ / "small.obj";
        const RunResult r = run({"gen", "rooms", "--rooms", "1x2", "--detail", "1", "-o", scene_});
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    static std::vector<std::string> light() {
        return {"--sample-depth",   "1",  "--resolution", "16",
                "--min-resolution", "16", "--max-depth",  "8"};
    }
    RunResult build(const std::string& out, std::vector<std::string> extra = {}) {
        std::vector<std::string> args = {"build", scene_, "-o", out};
        for (const std::string& a : light()) args.push_back(a);
        for (const std::string& a : extra) args.push_back(a);
        return run(args);
    }
    static rc5d::kdtree5d::BuildConfig light_config() {
        rc5d::kdtree5d::BuildConfig c;
        c.sampling.sample_depth = 1;
        c.sampling.resolution = 16;
        c.sampling.min_resolution = 16;
        c.max_depth = 8;
        return c;
    }
    void write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ / name, std::ios::binary) << text;
    }
    TempDir dir_;
    std::string scene_;
};

// The figures by walking the tree, as a check on info's.
struct Walked {
    std::size_t leaves = 0, list_max = 0;
    double list_sum = 0, depth_sum = 0, sample_sum = 0;
    std::uint32_t depth_max = 0, sample_max = 0;
};
void walk(const rc5d::kdtree5d::Tree5D& t, std::uint32_t node, std::uint32_t depth, Walked& w) {
    const rc5d::kdtree5d::Node& n = t.nodes.at(node);
    if (!n.leaf()) {
        walk(t, n.child[0], depth + 1, w);
        walk(t, n.child[1], depth + 1, w);
        return;
    }
    ++w.leaves;
    const std::size_t size = t.lists.at(n.list).size();
    w.list_sum += double(size);
    w.list_max = std::max(w.list_max, size);
    w.depth_sum += depth;
    w.depth_max = std::max(w.depth_max, depth);
    w.sample_sum += n.sample_depth;
    w.sample_max = std::max<std::uint32_t>(w.sample_max, n.sample_depth);
}

}  // namespace

TEST_F(BuildCli, InfoJsonAndTheReportAreTheLoadedTreesFigures) {
    const std::string out = dir_ / "t.rc5d", report = dir_ / "t.json";
    const RunResult b = build(out, {"--report", report, "--threads", "2"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_NE(b.out.find("cells: "), std::string::npos) << b.out;
    const rc5d::kdtree5d::Tree5D tree = rc5d::kdtree5d::load_rc5d(out);
    Walked w;
    for (const std::uint32_t root : tree.roots) walk(tree, root, 0, w);
    ASSERT_GT(w.leaves, 6u);

    const RunResult info = run({"info", out, "--json"});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const nlohmann::json j = nlohmann::json::parse(info.out);
    const nlohmann::json r = nlohmann::json::parse(slurp(report));
    for (const nlohmann::json* o : {&j, &r}) {
        EXPECT_EQ(o->at("scene_hash"), rc5d::scene::hash_hex(rc5d::scene::load_obj(scene_).hash()));
        EXPECT_EQ(o->at("triangles").get<std::uint32_t>(), tree.triangle_count);
        EXPECT_EQ(o->at("cells").get<std::size_t>(), w.leaves);
        EXPECT_DOUBLE_EQ(o->at("triangles_per_cell").at("avg").get<double>(),
                         w.list_sum / double(w.leaves));
        EXPECT_EQ(o->at("triangles_per_cell").at("max").get<std::size_t>(), w.list_max);
        EXPECT_DOUBLE_EQ(o->at("cell_depth").at("avg").get<double>(),
                         w.depth_sum / double(w.leaves));
        EXPECT_EQ(o->at("cell_depth").at("max").get<std::uint32_t>(), w.depth_max);
        EXPECT_DOUBLE_EQ(o->at("sample_depth").at("avg").get<double>(),
                         w.sample_sum / double(w.leaves));
        EXPECT_EQ(o->at("sample_depth").at("max").get<std::uint32_t>(), w.sample_max);
        EXPECT_EQ(o->at("file_bytes").get<std::uintmax_t>(), std::filesystem::file_size(out));
        const nlohmann::json& p = o->at("parameters");
        EXPECT_EQ(p.at("strategy"), "size");
        EXPECT_EQ(p.at("max_depth"), 8);
        EXPECT_EQ(p.at("max_candidates"), 32);
        EXPECT_EQ(p.at("sample_depth"), 1);
        EXPECT_EQ(p.at("resolution"), 16);
        EXPECT_EQ(p.at("backend"), "soft");
        EXPECT_EQ(p.at("balance"), true);
    }
    EXPECT_LE(w.depth_max, 8u);
    for (const char* key :
         {"seconds", "samples_rendered", "peak_bytes", "peak_rss_bytes", "cache", "balancing"}) {
        EXPECT_TRUE(r.contains(key)) << key;
    }
    // The process holds at least what its sample cache held at its peak.
    EXPECT_GE(r.at("peak_rss_bytes").get<std::size_t>(), r.at("peak_bytes").get<std::size_t>());
    EXPECT_GT(r.at("samples_rendered").get<std::size_t>(), 0u);
    EXPECT_EQ(r.at("parameters").at("threads"), 2);
    // Per depth: every computed cell once, and the leaves before balancing
    // (each merge removed one).
    std::size_t cells = 0, leaves = 0;
    const nlohmann::json& depths = r.at("depths");
    for (std::size_t k = 0; k < depths.size(); ++k) {
        EXPECT_EQ(depths[k].at("depth").get<std::size_t>(), k);
        cells += depths[k].at("cells").get<std::size_t>();
        leaves += depths[k].at("leaves").get<std::size_t>();
        for (const char* kind : {"point_samples", "area_samples"}) {
            EXPECT_TRUE(depths[k].at(kind).contains("taken")) << kind;
            EXPECT_TRUE(depths[k].at(kind).contains("reused")) << kind;
        }
    }
    EXPECT_EQ(depths.size(),
              r.at("balancing").at("depth_before").at("max").get<std::size_t>() + 1);
    EXPECT_EQ(cells, r.at("cells_computed").get<std::size_t>());
    EXPECT_EQ(leaves, w.leaves + r.at("balancing").at("splits_removed").get<std::size_t>());
    const RunResult text = run({"info", out});
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_NE(text.out.find("cells: " + std::to_string(w.leaves)), std::string::npos) << text.out;
}

TEST_F(BuildCli, TheFileIsTheSameForAnyThreadCountAndRun) {
    ASSERT_EQ(build(dir_ / "1.rc5d", {"--threads", "1", "--quiet"}).exit_code, 0);
    ASSERT_EQ(build(dir_ / "2.rc5d", {"--threads", "2", "--quiet"}).exit_code, 0);
    ASSERT_EQ(build(dir_ / "2b.rc5d", {"--threads", "2", "--quiet"}).exit_code, 0);
    const std::string one = slurp(dir_ / "1.rc5d");
    EXPECT_FALSE(one.empty());
    EXPECT_EQ(one, slurp(dir_ / "2.rc5d"));
    EXPECT_EQ(one, slurp(dir_ / "2b.rc5d"));
}

TEST_F(BuildCli, TheLoadedFileClassifiesRaysAsTheInMemoryTree) {
    const std::string out = dir_ / "t.rc5d";
    ASSERT_EQ(build(out, {"--quiet"}).exit_code, 0);
    const rc5d::scene::Scene scene = rc5d::scene::load_obj(scene_);
    const rc5d::kdtree5d::Tree5D loaded = rc5d::kdtree5d::load_rc5d(out, scene.hash());
    const rc5d::kdtree5d::Tree5D built = rc5d::kdtree5d::build_tree(scene, light_config());
    EXPECT_EQ(loaded.parameters, built.parameters);
    std::mt19937 random(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), dir(-1.0f, 1.0f);
    int classified = 0;
    for (int k = 0; k < 2000; ++k) {
        rc5d::Ray ray;
        for (int a = 0; a < 3; ++a) {
            ray.org[a] = float(built.root_lo[a] +
                               double(unit(random)) * (built.root_hi[a] - built.root_lo[a]));
            ray.dir[a] = dir(random);
        }
        const auto a = rc5d::kdtree5d::classify(loaded, ray);
        const auto b = rc5d::kdtree5d::classify(built, ray);
        ASSERT_EQ(a.has_value(), b.has_value());
        if (!a) continue;
        ++classified;
        const auto la = rc5d::kdtree5d::candidates(loaded, *a);
        const auto lb = rc5d::kdtree5d::candidates(built, *b);
        EXPECT_EQ(std::vector<std::uint32_t>(la.begin(), la.end()),
                  std::vector<std::uint32_t>(lb.begin(), lb.end()));
    }
    EXPECT_GT(classified, 1000);
}

TEST_F(BuildCli, BadInputIsExitCodeTwoNamingTheOptionOrFile) {
    const std::string out = dir_ / "t.rc5d";
    const auto bad = [&](std::vector<std::string> extra, std::initializer_list<std::string> names) {
        std::vector<std::string> args = {"build", scene_, "-o", out};
        for (const std::string& a : extra) args.push_back(a);
        expect_failure(run(args), 2, names);
        EXPECT_FALSE(std::filesystem::exists(out));
    };
    bad({"--strategy", "best"}, {"--strategy", "best"});
    bad({"--max-depth", "-1"}, {"--max-depth"});
    bad({"--max-depth", "241"}, {"--max-depth"});
    bad({"--max-candidates", "x"}, {"--max-candidates"});
    bad({"--threads", "-2"}, {"--threads"});
    bad({"--resolution", "48"}, {"--resolution"});
    bad({"--backend", "vulkan"}, {"--backend"});
    bad({"--gl-depth", "24"}, {"--gl-depth"});
    bad({"--report", dir_ / "no" / "r.json"}, {"--report"});
    bad({"--report", out}, {"--report"});
    expect_failure(run({"build", scene_}), 2, {"-o"});
    expect_failure(run({"build", dir_ / "none.obj", "-o", out}), 2, {"none.obj"});
    EXPECT_FALSE(std::filesystem::exists(out));

    // info: a missing, a truncated and a corrupt file, and no file.
    ASSERT_EQ(build(out, {"--quiet"}).exit_code, 0);
    const std::string bytes = slurp(out);
    write("truncated.rc5d", bytes.substr(0, bytes.size() / 2));
    std::string corrupt = bytes;
    corrupt[corrupt.size() / 2] = char(corrupt[corrupt.size() / 2] ^ 0x5a);
    write("corrupt.rc5d", corrupt);
    write("empty.rc5d", "");
    for (const char* name : {"truncated.rc5d", "corrupt.rc5d", "empty.rc5d", "missing.rc5d"}) {
        expect_failure(run({"info", dir_ / name}), 2, {name});
        expect_failure(run({"info", dir_ / name, "--json"}), 2, {name});
    }
    expect_failure(run({"info"}), 2, {"file"});
    expect_failure(run({"info", out, "--bogus"}), 2, {"--bogus"});
}

TEST_F(BuildCli, AStopSignalEndsTheBuildWithNoFileLeft) {
    TempDir big;
    const std::string scene = big / "big.obj";
    ASSERT_EQ(run({"gen", "rooms", "--rooms", "4x4", "-o", scene}).exit_code, 0);
    for (const int signal : {SIGTERM, SIGINT}) {
        const std::string out = big / "big.rc5d";
        const pid_t pid = spawn({"build", scene, "-o", out, "--max-depth", "40", "--max-candidates",
                                 "1", "--report", big / "big.json"});
        ASSERT_GT(pid, 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        const auto sent = std::chrono::steady_clock::now();
        ::kill(pid, signal);
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        const double waited =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
        ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
        EXPECT_EQ(WTERMSIG(status), signal);
        EXPECT_LT(waited, 1.5);
        EXPECT_EQ(listing(big.path()), (std::vector<std::string>{"big.obj", "big.views"}));
    }
}

// 5D shooting on the command line: render --accel 5d gives the picture the
// library's VisibilityTree gives, and eval's report carries DESIGN.md's
// keys with figures that hold together.
TEST_F(BuildCli, RenderAndEvalShootThroughTheFile) {
    const std::string vis = dir_ / "t.rc5d";
    ASSERT_EQ(build(vis, {"--quiet"}).exit_code, 0);
    const std::string views = dir_ / "small.views";
    const std::string png = dir_ / "5d.png", ids = dir_ / "5d.u32";
    const RunResult r = run({"render", scene_, "--accel", "5d", "--vis", vis, "--views", views,
                             "--size", "48x32", "-o", png, "--ids-out", ids, "--info"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("5d: "), std::string::npos) << r.out;
    // The library's answer for every pixel.
    const rc5d::scene::Scene scene = rc5d::scene::load_obj(scene_);
    const rc5d::kdtree5d::VisibilityTree tree = rc5d::kdtree5d::VisibilityTree::load(scene, vis);
    const rc5d::scene::PinholeCamera camera(rc5d::scene::load_views(views)[0], 48, 32);
    const std::string raw = slurp(ids);
    ASSERT_EQ(raw.size(), 48u * 32u * 4u);
    std::size_t same = 0;
    for (int j = 0; j < 32; ++j) {
        for (int i = 0; i < 48; ++i) {
            std::uint32_t id;
            std::memcpy(&id, raw.data() + 4 * (std::size_t(j) * 48 + std::size_t(i)), 4);
            same += id == tree.intersect(camera.ray(i, j)).id ? 1 : 0;
        }
    }
    EXPECT_EQ(same, 48u * 32u);
    EXPECT_EQ(run({"render", scene_, "--accel", "5d", "--vis", vis, "--views", views, "--size",
                   "16x16", "--mode", "cost", "-o", png})
                  .exit_code,
              0);

    const std::string report = dir_ / "eval.json", diff = dir_ / "diff";
    const RunResult e = run({"eval", scene_, vis, "--views", views, "--size", "32x24", "--report",
                             report, "--diff-dir", diff, "--no-timing"});
    ASSERT_EQ(e.exit_code, 0) << e.err;
    EXPECT_NE(e.out.find("| Min. | Max. | Ave. | St. Dev. |"), std::string::npos) << e.out;
    const auto j = nlohmann::json::parse(slurp(report));
    const std::size_t view_count = rc5d::scene::load_views(views).size();
    EXPECT_EQ(j["rays"], "primary");
    EXPECT_EQ(j["views"], view_count);
    EXPECT_EQ(j["rays_total"], view_count * 32 * 24);
    for (const char* key : {"min", "max", "avg", "std"}) EXPECT_TRUE(j["error"].contains(key));
    EXPECT_LE(j["error"]["min"].get<double>(), j["error"]["avg"].get<double>());
    EXPECT_LE(j["error"]["avg"].get<double>(), j["error"]["max"].get<double>());
    EXPECT_EQ(j["tests_per_ray"]["naive"].get<double>(),
              double(scene.triangle_count() - scene.degenerate_count()));
    EXPECT_GT(j["speedup_vs_naive"]["5d"].get<double>(), 1.0);
    EXPECT_TRUE(j["rays_per_second"].contains("embree"));
    for (std::size_t v = 0; v < view_count; ++v) {
        EXPECT_TRUE(std::filesystem::exists(diff + "/view-" + std::to_string(v) + ".png"));
    }
    // Diffuse and random rays run too; random rays have no pictures.
    EXPECT_EQ(run({"eval", scene_, vis, "--views", views, "--size", "16x16", "--rays", "diffuse",
                   "--no-timing"})
                  .exit_code,
              0);
    expect_failure(run({"eval", scene_, vis, "--views", views, "--rays", "random", "--diff-dir",
                        diff}),
                   2, {"--diff-dir"});
}

TEST_F(BuildCli, EvalAndRenderRefuseBadFilesNamingThem) {
    const std::string vis = dir_ / "t.rc5d";
    ASSERT_EQ(build(vis, {"--quiet"}).exit_code, 0);
    const std::string views = dir_ / "small.views";
    // A file of another scene: both hashes in the message.
    const std::string other = dir_ / "other.obj";
    ASSERT_EQ(run({"gen", "rooms", "--rooms", "1x1", "--detail", "1", "-o", other}).exit_code, 0);
    const RunResult wrong = run({"eval", other, vis, "--views", views});
    expect_failure(wrong, 2, {"t.rc5d", "another scene"});
    expect_failure(run({"render", other, "--accel", "5d", "--vis", vis, "--views", views, "-o",
                        dir_ / "x.png"}),
                   2, {"t.rc5d"});
    EXPECT_FALSE(std::filesystem::exists(dir_ / "x.png"));
    // A damaged file, a views file with an error, an empty one.
    std::string bytes = slurp(vis);
    bytes[bytes.size() / 3] = char(bytes[bytes.size() / 3] ^ 0x21);
    write("damaged.rc5d", bytes);
    expect_failure(run({"eval", scene_, dir_ / "damaged.rc5d", "--views", views}), 2,
                   {"damaged.rc5d"});
    write("bad.views", "0 0 0 1 0 0 0 0 1 sixty\n");
    expect_failure(run({"eval", scene_, vis, "--views", dir_ / "bad.views"}), 2, {"bad.views"});
    write("empty.views", "# nothing\n");
    expect_failure(run({"eval", scene_, vis, "--views", dir_ / "empty.views"}), 2,
                   {"empty.views"});
    // No report is left by a failed run; usage errors name the option.
    const std::string report = dir_ / "r.json";
    expect_failure(run({"eval", scene_, vis, "--views", dir_ / "empty.views", "--report", report}),
                   2, {"empty.views"});
    EXPECT_FALSE(std::filesystem::exists(report));
    expect_failure(run({"eval", scene_, vis, "--views", views, "--rays", "sideways"}), 2,
                   {"--rays"});
    expect_failure(run({"eval", scene_, vis}), 2, {"--views"});
    expect_failure(run({"eval", scene_, vis, "--views", views, "--size", "8x8", "--no-timing",
                        "--diff-dir", vis + "/pictures"}),
                   2, {"--diff-dir"});
    expect_failure(run({"eval", scene_, vis, "--views", views, "--diff-dir", vis}), 2,
                   {"--diff-dir", "not a folder"});
    expect_failure(run({"render", scene_, "--accel", "5d", "--views", views, "-o", dir_ / "x.png"}),
                   2, {"--vis"});
    expect_failure(run({"render", scene_, "--vis", vis, "--views", views, "-o", dir_ / "x.png"}),
                   2, {"--vis"});
}
