// Reading inputs whole, and writing outputs so that a failure never leaves a
// partial file behind (DESIGN.md, Errors: write to a temporary name in the
// same folder, rename when complete).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace rc5d {

// Inputs ----------------------------------------------------------------------

// The largest input read: beyond it a file (or an endless device such as
// /dev/zero) is refused rather than filling memory.
inline constexpr std::uint64_t kMaxInputBytes = std::uint64_t{4} << 30;  // 4 GiB

// How long an input that is a FIFO with no writer waits for one before it is
// an error (a plain open would wait forever).
inline constexpr std::chrono::milliseconds kPipeWriterWait{3000};

// The whole file as bytes, read to its end whatever size it claims (/proc
// files claim 0). Throws kBadInput naming the file when it is missing, a
// directory, unreadable, larger than `max_bytes`, or a FIFO that no writer
// opens within kPipeWriterWait.
[[nodiscard]] std::string read_file(const std::filesystem::path& path,
                                    std::uint64_t max_bytes = kMaxInputBytes);

// The same for the text formats: reading stops after the first piece that
// holds a NUL byte, which no text has, so that /dev/zero or /dev/urandom end
// at once in the text check's "binary data" error.
[[nodiscard]] std::string read_text_file(const std::filesystem::path& path);

// Outputs ---------------------------------------------------------------------
//
// An output is written where its path leads once symbolic links are followed:
// a link stays a link and its target gets the new content. A regular file (or
// a new name) is written to a temporary file beside it and renamed over it, so
// it appears whole or not at all. An existing file that is not a regular file
// (a character device such as /dev/null, a FIFO) is written in place, never
// replaced; a FIFO waits for its reader as a shell redirection does.
//
// While a temporary exists it is removed if the process is stopped by SIGHUP,
// SIGINT, SIGTERM or SIGPIPE (those the process does not ignore), which then
// ends the process with that signal as it would have without the cleanup.

// Writes `bytes` to `path` as above. Throws (and removes the temporary) when
// any step fails: kBadInput when the path is at fault (a name too long, a
// folder that is a file, a folder we may not write), kFailure otherwise.
void write_file_atomic(const std::filesystem::path& path, std::span<const std::byte> bytes);
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

// Several files, all or none: each regular one written to a temporary file
// beside its target and flushed first, then those in place (devices, FIFOs),
// then all renamed. A failure before the renames leaves every regular path
// as it was (an older file of that name too), and removes the temporaries.
struct OutputFile {
    std::filesystem::path path;
    std::span<const std::byte> bytes;
};
void write_files_atomic(std::span<const OutputFile> files);

// Fails early (kBadInput), before expensive work, when an output cannot be
// created: its folder is missing or is not a folder, `path` is a folder, its
// name is longer than the folder allows, or its symbolic links loop.
void check_output_path(const std::filesystem::path& path);

// Whether two paths lead to one file: the same file once both exist (device
// and inode: hard links too), or the same name once symbolic links, "." and
// ".." are resolved when one does not exist yet.
[[nodiscard]] bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

// An input or output as the user named it, for same-file checks: `what` is
// how a message names it ("-o", "the scene").
struct NamedPath {
    std::string what;
    std::filesystem::path path;  // empty: not given, not checked
};
// Throws kBadInput when two outputs lead to one file, or an output to an
// input: "--ids-out: PATH is the same file as -o PATH", "-o: PATH would
// overwrite the scene PATH".
void check_distinct_files(std::span<const NamedPath> outputs, std::span<const NamedPath> inputs);

}  // namespace rc5d
