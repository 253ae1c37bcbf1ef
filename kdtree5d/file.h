// The .rc5d file: a Tree5D on disk (docs/rc5d-format.md). Versioned,
// little-endian, every section checksummed; the bytes are a pure function of
// the tree (DESIGN.md, Determinism). Loading validates everything before the
// tree is used: a bad file is one rc5d::Error of kind kBadInput naming the
// file and the problem, never a crash, a hang or an allocation the file's
// size does not justify.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "kdtree5d/tree.h"

namespace rc5d::kdtree5d {

// The format version this program writes and reads.
inline constexpr std::uint32_t kRc5dFormatVersion = 1;

// The file's bytes, with this program's version string in the header.
// Fields a node does not use (an inner node's list and sample_depth, a
// leaf's children) are not stored: they read back as 0.
[[nodiscard]] std::string encode_rc5d(const Tree5D& tree);

// The tree in `bytes`; `source` names them in error messages (a file name).
// Throws kBadInput when the bytes are not a valid .rc5d file of this format
// version.
[[nodiscard]] Tree5D decode_rc5d(std::string_view bytes, const std::string& source);

// Writes the file atomically (write_file_atomic: a temporary beside `path`,
// renamed when complete; an older file stays as it was on failure).
void write_rc5d(const std::filesystem::path& path, const Tree5D& tree);

// Reads and decodes `path`. With `expected_scene_hash`, a file built for
// another scene is refused (kBadInput, both hashes in the message).
[[nodiscard]] Tree5D load_rc5d(const std::filesystem::path& path,
                               std::optional<std::uint64_t> expected_scene_hash = {});

// For tests and the fuzz target: the program version a file names, which the
// tree itself does not keep, so that a decoded file can be re-encoded to the
// same bytes whichever version wrote it.
struct Rc5dContents {
    std::string program_version;
    Tree5D tree;
};
[[nodiscard]] std::string encode_rc5d(const Tree5D& tree, std::string_view program_version);
[[nodiscard]] Rc5dContents decode_rc5d_contents(
    std::string_view bytes, const std::string& source,
    std::optional<std::uint64_t> expected_scene_hash = {});

}  // namespace rc5d::kdtree5d
