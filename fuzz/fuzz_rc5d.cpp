// libFuzzer target for the .rc5d loader: any bytes either decode to a tree
// or are refused with rc5d::Error (kBadInput); nothing else may happen (no
// crash, no other exception, no sanitizer report, no hang, no allocation the
// input's size does not justify). A tree that loads re-encodes to the very
// bytes it came from: the format has one encoding per tree. Each input is
// tried as it is and with its sections' checksums made to match, so that
// mutations reach the validation behind the checksums too.
//   cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_rc5d
//   build/fuzz/fuzz/fuzz_rc5d -max_total_time=300 -rss_limit_mb=2048 fuzz/corpus/rc5d
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <xxhash.h>

#include "common/check.h"
#include "common/error.h"
#include "kdtree5d/file.h"

namespace {

// The bytes with every section that lies within them given the XXH64 of its
// payload (magic and version: 13 bytes; a section: tag, u64 length, u64
// checksum, payload).
std::string with_matching_checksums(std::string_view bytes) {
    std::string out(bytes);
    std::size_t at = 13;
    while (at + 20 <= out.size()) {
        std::uint64_t length = 0;
        for (int i = 0; i < 8; ++i) {
            length |= std::uint64_t{static_cast<std::uint8_t>(out[at + 4 + i])} << (8 * i);
        }
        if (length > out.size() - at - 20) break;
        const std::uint64_t sum = XXH64(out.data() + at + 20, length, 0);
        for (int i = 0; i < 8; ++i) out[at + 12 + i] = static_cast<char>(sum >> (8 * i));
        at += 20 + length;
    }
    return out;
}

void check(std::string_view bytes) {
    try {
        const rc5d::kdtree5d::Rc5dContents contents =
            rc5d::kdtree5d::decode_rc5d_contents(bytes, "fuzz.rc5d");
        const std::string again =
            rc5d::kdtree5d::encode_rc5d(contents.tree, contents.program_version);
        RC5D_CHECK(again == bytes);
    } catch (const rc5d::Error& e) {
        RC5D_CHECK(e.kind() == rc5d::ErrorKind::kBadInput);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    check(bytes);
    check(with_matching_checksums(bytes));
    return 0;
}
