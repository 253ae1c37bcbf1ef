// Helpers shared by the test binaries: the shared scenes, temporary folders,
// expectations on rc5d::Error messages.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "common/error.h"
#include "common/random.h"

namespace rc5d::testing {

inline std::filesystem::path shared_scenes_dir() {
    if (const char* env = std::getenv("RC5D_SCENES_DIR"); env != nullptr && *env != '\0')
        return env;
    return RC5D_SCENES_DIR;
}

// The path of a shared scene file, or nothing when the folder is absent.
inline std::optional<std::filesystem::path> shared_scene(const std::string& name) {
    const std::filesystem::path path = shared_scenes_dir() / name;
    if (!std::filesystem::exists(path)) return std::nullopt;
    return path;
}

// A fresh empty folder for one test, removed when the object goes.
class TempDir {
public:
    TempDir() {
        static std::atomic<int> counter{0};
        const char* base = std::getenv("RC5D_TEST_TMP");
        std::filesystem::path root =
            base != nullptr ? std::filesystem::path(base) : std::filesystem::temp_directory_path();
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name =
            info != nullptr ? std::string(info->test_suite_name()) + "." + info->name() : "rc5d";
        for (char& c : name) {
            if (c == '/') c = '_';
        }
        path_ = root / (name + "." + std::to_string(::getpid()) + "." + std::to_string(counter++));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] std::filesystem::path operator/(const std::string& name) const {
        return path_ / name;
    }

private:
    std::filesystem::path path_;
};

// Runs `f`, expects an rc5d::Error of `kind` whose message contains every
// one of `needles`; returns the message for further checks.
template <typename F>
std::string expect_error(F&& f, ErrorKind kind, std::initializer_list<std::string> needles) {
    try {
        f();
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_EQ(e.kind(), kind) << message;
        for (const std::string& needle : needles) {
            EXPECT_NE(message.find(needle), std::string::npos)
                << "message \"" << message << "\" lacks \"" << needle << "\"";
        }
        EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
        return message;
    }
    ADD_FAILURE() << "no rc5d::Error thrown";
    return {};
}

}  // namespace rc5d::testing

// Skips the test with a message when the shared scenes are not there.
#define RC5D_SHARED_SCENE_OR_SKIP(var, name)                          \
    const auto var##_maybe = ::rc5d::testing::shared_scene(name);     \
    if (!var##_maybe) {                                               \
        GTEST_SKIP() << "shared scene " << (name) << " not found in " \
                     << ::rc5d::testing::shared_scenes_dir()          \
                     << " (set RC5D_SCENES_DIR to run this test)";    \
    }                                                                 \
    const std::filesystem::path var = *var##_maybe

namespace rc5d::testing {

// Test inputs come from the project's own deterministic generator.
using TestRng = ::rc5d::Rng;

}  // namespace rc5d::testing
