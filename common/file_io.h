// Reading inputs whole, and writing outputs so that a failure never leaves a
// partial file behind (DESIGN.md, Errors: write to a temporary name in the
// same folder, rename when complete).
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace rc5d {

// The whole file as bytes. Throws kBadInput naming the file when it is
// missing, a directory, or unreadable.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

// Writes `bytes` to `path` atomically: a temporary file beside it, flushed,
// then renamed over `path`. Throws kFailure (and removes the temporary)
// when any step fails.
void write_file_atomic(const std::filesystem::path& path, std::span<const std::byte> bytes);
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

// Several files, all or none: each written to a temporary file beside it
// and flushed first, then all renamed. A failure before the renames leaves
// every path as it was (an older file of that name too), and removes the
// temporaries.
struct OutputFile {
    std::filesystem::path path;
    std::span<const std::byte> bytes;
};
void write_files_atomic(std::span<const OutputFile> files);

// Fails early, before expensive work, when an output cannot be created:
// its folder is missing or is not a folder, or `path` is a folder.
void check_output_path(const std::filesystem::path& path);

}  // namespace rc5d
