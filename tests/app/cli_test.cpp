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
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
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
