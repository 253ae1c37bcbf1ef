#include "kdtree5d/file.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/file_io.h"
#include "common/version.h"
#include "kdtree5d/rc5d_test_files.h"
#include "test_support.h"

namespace rc5d::kdtree5d {
namespace {

using rc5d::testing::expect_error;
using rc5d::testing::payload;
using rc5d::testing::random_tree;
using rc5d::testing::replace_payload;
using rc5d::testing::sections;
using rc5d::testing::TempDir;
using rc5d::testing::TestRng;

constexpr std::size_t kHead = 0, kTree = 1, kLists = 2, kEnd = 3;

// Decodes, expecting kBadInput whose message holds every needle.
std::string expect_bad(std::string_view bytes, std::initializer_list<std::string> needles) {
    const std::string message =
        expect_error([&] { (void)decode_rc5d(bytes, "tree.rc5d"); }, ErrorKind::kBadInput, needles);
    EXPECT_EQ(message.rfind("tree.rc5d: ", 0), 0u) << message;
    return message;
}

// A small tree whose file every test can afford to take apart byte by byte.
Tree5D small_tree() { return random_tree(7, 14, 4); }

// Writers for crafted payloads.
void put32(std::string& s, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>(v >> (8 * i)));
}

// The offset of the strategy byte in the HEAD payload: after the version
// string, the scene hash, the triangle count and the root box.
std::size_t strategy_offset() { return 4 + std::strlen(kVersionString) + 8 + 4 + 48; }

// Round trip ------------------------------------------------------------------

TEST(Rc5dFile, RandomTreesRoundTripAndEncodeToTheSameBytes) {
    for (std::uint64_t seed = 1; seed <= 50; ++seed) {
        const auto s = static_cast<std::uint32_t>(seed);
        const Tree5D tree = random_tree(seed, 2 + s * 40, 1 + s);
        const std::string bytes = encode_rc5d(tree);
        EXPECT_EQ(encode_rc5d(tree), bytes);
        const Tree5D back = decode_rc5d(bytes, "tree.rc5d");
        EXPECT_EQ(back, tree) << "seed " << seed;
        EXPECT_EQ(encode_rc5d(back), bytes);
    }
}

TEST(Rc5dFile, EdgeValuesRoundTrip) {
    Tree5D tree = small_tree();
    tree.triangle_count = std::numeric_limits<std::uint32_t>::max();
    tree.lists.push_back({0, 1, 127, 128, 16383, 16384, 0xFFFFFFFEu});
    tree.lists.push_back({});
    tree.scene_hash = ~std::uint64_t{0};
    tree.root_lo = glm::dvec3(-0.0, -1e300, 5.0);
    tree.root_hi = glm::dvec3(0.0, 1e300, 5.0);
    tree.parameters.backend = "";
    tree.parameters.error_threshold = 0x1p-1074;
    const std::string bytes = encode_rc5d(tree);
    const Tree5D back = decode_rc5d(bytes, "tree.rc5d");
    EXPECT_EQ(back, tree);
    EXPECT_TRUE(std::signbit(back.root_lo.x));
    EXPECT_EQ(encode_rc5d(back), bytes);
}

TEST(Rc5dFile, TheEncodingIsPinned) {
    // The bytes are a pure function of the tree: the same digest on every
    // machine (a change here is a format change: bump kRc5dFormatVersion).
    const std::string bytes = encode_rc5d(random_tree(11), "0.0.0");
    EXPECT_EQ(bytes.substr(0, 9), std::string("RC5D\x89\r\n\x1a\n", 9));
    EXPECT_EQ(bytes.size(), 2813u);
    EXPECT_EQ(XXH64(bytes.data(), bytes.size(), 0), 0xf008fd27966caa4eull);
}

TEST(Rc5dFile, TheProgramVersionIsKeptAndTheFileNamesIt) {
    const Tree5D tree = small_tree();
    const std::string bytes = encode_rc5d(tree);
    const Rc5dContents contents = decode_rc5d_contents(bytes, "tree.rc5d");
    EXPECT_EQ(contents.program_version, kVersionString);
    EXPECT_EQ(contents.tree, tree);
    const std::string other = encode_rc5d(tree, "9.8.7");
    EXPECT_EQ(decode_rc5d_contents(other, "tree.rc5d").program_version, "9.8.7");
    EXPECT_EQ(decode_rc5d(other, "tree.rc5d"), tree);
}

// Files -----------------------------------------------------------------------

TEST(Rc5dFile, WriteThenLoadLeavesNoTemporary) {
    TempDir dir;
    const Tree5D tree = random_tree(3);
    write_rc5d(dir / "a.rc5d", tree);
    EXPECT_EQ(load_rc5d(dir / "a.rc5d"), tree);
    EXPECT_EQ(load_rc5d(dir / "a.rc5d", tree.scene_hash), tree);
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
        EXPECT_EQ(entry.path().filename(), "a.rc5d");
        ++files;
    }
    EXPECT_EQ(files, 1u);
    // Writing again replaces it whole.
    const Tree5D other = random_tree(4);
    write_rc5d(dir / "a.rc5d", other);
    EXPECT_EQ(load_rc5d(dir / "a.rc5d"), other);
}

TEST(Rc5dFile, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
    TempDir dir;
    const Tree5D old_tree = small_tree();
    write_rc5d(dir / "a.rc5d", old_tree);
    const std::string before = read_file(dir / "a.rc5d");
    // A file size limit makes the write of a larger tree fail, whoever we
    // are (root too).
    rlimit saved{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
    const auto old_handler = signal(SIGXFSZ, SIG_IGN);
    rlimit small = saved;
    small.rlim_cur = before.size() + 16;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    bool threw = false;
    try {
        write_rc5d(dir / "a.rc5d", random_tree(5, 2000, 200));
    } catch (const Error&) {
        threw = true;
    }
    setrlimit(RLIMIT_FSIZE, &saved);
    signal(SIGXFSZ, old_handler);
    EXPECT_TRUE(threw);
    EXPECT_EQ(read_file(dir / "a.rc5d"), before);
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
        EXPECT_EQ(entry.path().filename(), "a.rc5d");
        ++files;
    }
    EXPECT_EQ(files, 1u);
}

TEST(Rc5dFile, AFileForAnotherSceneNamesBothHashes) {
    TempDir dir;
    Tree5D tree = small_tree();
    tree.scene_hash = 0x0123456789abcdefull;
    write_rc5d(dir / "a.rc5d", tree);
    const std::string path = (dir / "a.rc5d").string();
    const std::string message = expect_error(
        [&] { (void)load_rc5d(dir / "a.rc5d", 0xfedcba9876543210ull); }, ErrorKind::kBadInput,
        {path, "another scene", "0x0123456789abcdef", "0xfedcba9876543210"});
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
}

TEST(Rc5dFile, LoadingAMissingFileIsBadInput) {
    TempDir dir;
    expect_error([&] { (void)load_rc5d(dir / "none.rc5d"); }, ErrorKind::kBadInput, {"none.rc5d"});
}

// Framing ---------------------------------------------------------------------

TEST(Rc5dFile, WrongMagicIsRefused) {
    expect_bad("v 0 0 0\nf 1 2 3\n", {"wrong magic", "not a .rc5d file"});
    expect_bad("x", {"wrong magic"});
    std::string bytes = encode_rc5d(small_tree());
    bytes[0] = 'r';
    expect_bad(bytes, {"wrong magic"});
}

TEST(Rc5dFile, TextModeManglingIsCaughtByTheMagic) {
    const std::string bytes = encode_rc5d(small_tree());
    // CRLF -> LF, LF -> CRLF, the high bit stripped.
    std::string crlf_to_lf, lf_to_crlf, seven_bit;
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        if (!(bytes[i] == '\r' && i + 1 < bytes.size() && bytes[i + 1] == '\n')) {
            crlf_to_lf += bytes[i];
        }
        if (bytes[i] == '\n') lf_to_crlf += '\r';
        lf_to_crlf += bytes[i];
        seven_bit += static_cast<char>(bytes[i] & 0x7F);
    }
    for (const std::string& mangled : {crlf_to_lf, lf_to_crlf, seven_bit}) {
        expect_bad(mangled, {"wrong magic", "text-mode"});
    }
}

TEST(Rc5dFile, AnotherFormatVersionIsNamed) {
    std::string bytes = encode_rc5d(small_tree());
    rc5d::testing::write_le32(bytes, 9, 2);
    expect_bad(bytes, {"format version 2", "reads version 1"});
    rc5d::testing::write_le32(bytes, 9, 0);
    expect_bad(bytes, {"format version 0"});
}

TEST(Rc5dFile, EveryPrefixIsTruncated) {
    const std::string bytes = encode_rc5d(small_tree());
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        SCOPED_TRACE(n);
        expect_bad(std::string_view(bytes).substr(0, n), {"truncated"});
    }
}

TEST(Rc5dFile, TruncationAtSectionBoundariesNamesTheSection) {
    const std::string bytes = encode_rc5d(random_tree(21));
    const auto spans = sections(bytes);
    ASSERT_EQ(spans.size(), 4u);
    const char* names[] = {"HEAD", "TREE", "LIST", "END."};
    for (std::size_t i = 0; i < spans.size(); ++i) {
        // Cut before its header, inside its header, inside its payload.
        expect_bad(std::string_view(bytes).substr(0, spans[i].header_at),
                   {"truncated", names[i], "header"});
        expect_bad(std::string_view(bytes).substr(0, spans[i].header_at + 11),
                   {"truncated", names[i], "header"});
        if (spans[i].size > 0) {
            expect_bad(std::string_view(bytes).substr(0, spans[i].payload_at + spans[i].size / 2),
                       {"truncated", names[i], "bytes present"});
        }
    }
}

TEST(Rc5dFile, TruncationAtRandomPointsOfLargeFiles) {
    TestRng rng(5);
    for (std::uint64_t seed = 100; seed < 110; ++seed) {
        const std::string bytes = encode_rc5d(random_tree(seed, 5000, 500));
        for (int k = 0; k < 50; ++k) {
            expect_bad(std::string_view(bytes).substr(
                           0, rng.below(static_cast<std::uint32_t>(bytes.size()))),
                       {"truncated"});
        }
    }
}

TEST(Rc5dFile, TrailingBytesAreRefused) {
    const std::string bytes = encode_rc5d(small_tree());
    expect_bad(bytes + '\0', {"trailing bytes", "1 bytes"});
    expect_bad(bytes + bytes, {"trailing bytes"});
}

TEST(Rc5dFile, EveryBitFlipOfASmallFileIsCaught) {
    const std::string bytes = encode_rc5d(small_tree());
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        for (int bit = 0; bit < 8; ++bit) {
            SCOPED_TRACE(std::to_string(i) + ":" + std::to_string(bit));
            std::string flipped = bytes;
            flipped[i] = static_cast<char>(flipped[i] ^ (1 << bit));
            expect_error([&] { (void)decode_rc5d(flipped, "tree.rc5d"); }, ErrorKind::kBadInput,
                         {"tree.rc5d"});
        }
    }
}

TEST(Rc5dFile, APayloadFlipIsAChecksumMismatchNamingTheSection) {
    const std::string bytes = encode_rc5d(random_tree(8));
    const auto spans = sections(bytes);
    const char* names[] = {"HEAD", "TREE", "LIST"};
    for (std::size_t i = 0; i < 3; ++i) {
        std::string flipped = bytes;
        flipped[spans[i].payload_at + spans[i].size / 2] ^= 0x10;
        expect_bad(flipped, {"corrupt", names[i], "checksum"});
    }
}

TEST(Rc5dFile, RandomByteChangesOfLargeFilesAreCaught) {
    TestRng rng(9);
    for (std::uint64_t seed = 200; seed < 220; ++seed) {
        const std::string bytes = encode_rc5d(random_tree(seed, 3000, 300));
        for (int k = 0; k < 20; ++k) {
            std::string changed = bytes;
            const int count = 1 + static_cast<int>(rng.below(4));
            for (int c = 0; c < count; ++c) {
                const std::size_t at = rng.below(static_cast<std::uint32_t>(bytes.size()));
                changed[at] = static_cast<char>(changed[at] ^ (1 + rng.below(255)));
            }
            expect_error([&] { (void)decode_rc5d(changed, "tree.rc5d"); }, ErrorKind::kBadInput,
                         {"tree.rc5d"});
        }
    }
}

TEST(Rc5dFile, AMisplacedSectionIsCorrupt) {
    const std::string bytes = encode_rc5d(small_tree());
    std::string renamed = bytes;
    std::memcpy(&renamed[sections(bytes)[kTree].header_at], "TRAE", 4);
    expect_bad(renamed, {"corrupt", "expected the TREE section", "TRAE"});
}

TEST(Rc5dFile, AnEndMarkerWithAPayloadIsInconsistent) {
    const std::string bytes = encode_rc5d(small_tree());
    expect_bad(replace_payload(bytes, kEnd, "x"), {"end marker"});
}

// Validation: crafted files with matching checksums ---------------------------

TEST(Rc5dFile, AChildIndexOutOfRangeIsInconsistent) {
    Tree5D tree = small_tree();
    tree.nodes[0] = Node{};
    tree.nodes[0].dim = 2;
    tree.nodes[0].child[0] = 6;
    tree.nodes[0].child[1] = static_cast<std::uint32_t>(tree.nodes.size());
    expect_bad(encode_rc5d(tree), {"inconsistent TREE", "node 0's child", "out of range"});
}

TEST(Rc5dFile, AChildNotAfterItsParentIsInconsistent) {
    // A loop onto itself, and one back to an earlier node.
    Tree5D tree = small_tree();
    Node self;
    self.dim = 0;
    self.child[0] = 5;
    self.child[1] = 5;
    tree.nodes[5] = self;
    expect_bad(encode_rc5d(tree), {"inconsistent TREE", "node 5's child 0", "not after"});
    Tree5D back = random_tree(31, 60, 5);
    std::uint32_t inner = 0;
    while (inner < back.nodes.size() && back.nodes[inner].leaf()) ++inner;
    ASSERT_LT(inner, back.nodes.size());
    const std::uint32_t child = back.nodes[inner].child[1];
    back.nodes[child] = Node{};
    back.nodes[child].dim = 4;
    back.nodes[child].child[0] = inner;
    back.nodes[child].child[1] = inner;
    expect_bad(encode_rc5d(back), {"inconsistent TREE", "not after its parent"});
}

TEST(Rc5dFile, ANodeReachableTwiceIsInconsistent) {
    Tree5D tree = random_tree(32, 60, 5);
    // Two roots on one node.
    Tree5D shared_root = tree;
    shared_root.roots[3] = shared_root.roots[4];
    expect_bad(encode_rc5d(shared_root), {"inconsistent TREE", "reachable twice"});
    // Both children the same node.
    std::uint32_t inner = 0;
    while (inner < tree.nodes.size() && tree.nodes[inner].leaf()) ++inner;
    ASSERT_LT(inner, tree.nodes.size());
    Tree5D same_children = tree;
    same_children.nodes[inner].child[1] = same_children.nodes[inner].child[0];
    expect_bad(encode_rc5d(same_children), {"inconsistent TREE", "reachable twice"});
    // A root that is also a child.
    Tree5D root_child = tree;
    root_child.roots[0] = tree.nodes[inner].child[0];
    expect_bad(encode_rc5d(root_child), {"inconsistent TREE", "reachable twice"});
}

TEST(Rc5dFile, ARootOutOfRangeIsInconsistent) {
    Tree5D tree = small_tree();
    tree.roots[2] = static_cast<std::uint32_t>(tree.nodes.size());
    expect_bad(encode_rc5d(tree), {"inconsistent TREE", "root 2", "out of range"});
}

TEST(Rc5dFile, AListIndexOutOfRangeIsInconsistent) {
    Tree5D tree = small_tree();
    std::uint32_t leaf = 0;
    while (!tree.nodes[leaf].leaf()) ++leaf;
    tree.nodes[leaf].list = static_cast<std::uint32_t>(tree.lists.size());
    expect_bad(encode_rc5d(tree),
               {"inconsistent TREE", "node " + std::to_string(leaf) + "'s list", "out of range"});
}

TEST(Rc5dFile, AnUnknownSplitDimIsInconsistent) {
    for (const std::uint8_t dim : {std::uint8_t{5}, std::uint8_t{0x80}, std::uint8_t{0xFE}}) {
        Tree5D tree = small_tree();
        tree.nodes[1].dim = dim;
        tree.nodes[1].child[0] = 6;
        tree.nodes[1].child[1] = 7;
        expect_bad(encode_rc5d(tree), {"inconsistent TREE", "unknown split dim"});
    }
}

TEST(Rc5dFile, AnIdNotBelowTheTriangleCountIsInconsistent) {
    Tree5D tree = small_tree();
    tree.lists.push_back({tree.triangle_count});
    expect_bad(encode_rc5d(tree), {"inconsistent LIST", "not below the"});
    tree.lists.back() = {0, 0xFFFFFFFFu};
    expect_bad(encode_rc5d(tree), {"inconsistent LIST", "not below the"});
}

TEST(Rc5dFile, AListNotStrictlyAscendingIsInconsistent) {
    Tree5D tree = small_tree();
    tree.triangle_count = 100;
    tree.lists = {{1, 2, 2, 3}};
    for (Node& node : tree.nodes) node.list = 0;
    expect_bad(encode_rc5d(tree), {"inconsistent LIST", "list 0", "not strictly ascending"});
    // Descending wraps the delta past the triangle count.
    tree.lists = {{5, 3}};
    expect_bad(encode_rc5d(tree), {"inconsistent LIST", "list 0"});
}

TEST(Rc5dFile, EqualListsAreInconsistent) {
    Tree5D tree = small_tree();
    tree.lists.push_back(tree.lists[0]);
    expect_bad(encode_rc5d(tree), {"inconsistent LIST", "are equal"});
}

TEST(Rc5dFile, HugeCountsAreRefusedBeforeAllocating) {
    const std::string bytes = encode_rc5d(small_tree());
    // Node count.
    std::string tree = payload(bytes, kTree);
    rc5d::testing::write_le32(tree, 0, 0xFFFFFFFFu);
    expect_bad(replace_payload(bytes, kTree, tree), {"inconsistent TREE", "cannot fit"});
    // List count.
    std::string lists = payload(bytes, kLists);
    rc5d::testing::write_le32(lists, 0, 0xFFFFFFFFu);
    expect_bad(replace_payload(bytes, kLists, lists), {"inconsistent LIST", "cannot fit"});
    // One list's size, and a size longer than the triangles allow.
    std::string one;
    put32(one, 1);
    one += "\xff\xff\xff\xff\x0f";
    expect_bad(replace_payload(bytes, kLists, one), {"inconsistent LIST", "list 0's size"});
    // A version string or backend longer than the section.
    std::string head = payload(bytes, kHead);
    rc5d::testing::write_le32(head, 0, 0xFFFFFFF0u);
    expect_bad(replace_payload(bytes, kHead, head), {"inconsistent HEAD", "program version"});
}

TEST(Rc5dFile, ASectionLengthBeyondTheFileIsTruncated) {
    std::string bytes = encode_rc5d(small_tree());
    rc5d::testing::write_le64(bytes, sections(bytes)[kLists].header_at + 4, ~std::uint64_t{0});
    expect_bad(bytes, {"truncated", "LIST"});
}

TEST(Rc5dFile, NonCanonicalVarintsAreInconsistent) {
    const std::string bytes = encode_rc5d(small_tree());
    auto one_list = [](std::string_view list) {
        std::string s;
        put32(s, 1);
        s += list;
        return s;
    };
    // Overlong (zero in its last byte), more than 5 bytes, more than 32 bits.
    Tree5D one = small_tree();
    one.lists = {{1}};
    for (Node& node : one.nodes) node.list = 0;
    const std::string base = encode_rc5d(one);
    expect_bad(replace_payload(base, kLists, one_list(std::string("\x81\x00", 2))),
               {"inconsistent LIST", "shortest form"});
    expect_bad(replace_payload(base, kLists, one_list("\x81\x80\x80\x80\x80\x01")),
               {"inconsistent LIST", "longer than 5 bytes"});
    expect_bad(replace_payload(base, kLists, one_list("\x01\xff\xff\xff\xff\x1f")),
               {"inconsistent LIST", "exceeds 32 bits"});
    (void)bytes;
}

TEST(Rc5dFile, UnusedBytesInASectionAreInconsistent) {
    const std::string bytes = encode_rc5d(small_tree());
    for (const std::size_t s : {kHead, kTree, kLists}) {
        expect_bad(replace_payload(bytes, s, payload(bytes, s) + '\0'), {"1 unused bytes"});
        const std::string p = payload(bytes, s);
        expect_bad(replace_payload(bytes, s, p.substr(0, p.size() - 1)), {"ends inside"});
    }
}

TEST(Rc5dFile, BadHeaderFieldsAreInconsistent) {
    const std::string bytes = encode_rc5d(small_tree());
    const std::string head = payload(bytes, kHead);
    const std::size_t strategy = strategy_offset();
    // The strategy, then `balanced` (the last byte).
    std::string bad = head;
    bad[strategy] = 3;
    expect_bad(replace_payload(bytes, kHead, bad), {"inconsistent HEAD", "unknown strategy 3"});
    bad = head;
    bad.back() = 2;
    expect_bad(replace_payload(bytes, kHead, bad), {"inconsistent HEAD", "balanced is 2"});
    // A non-printable version string.
    bad = head;
    bad[4] = '\n';
    expect_bad(replace_payload(bytes, kHead, bad), {"inconsistent HEAD", "printable"});
    // A NaN, an infinity, an inverted box.
    const std::size_t box = strategy - 48;
    for (const double value :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        bad = head;
        rc5d::testing::write_le64(bad, box, std::bit_cast<std::uint64_t>(value));
        expect_bad(replace_payload(bytes, kHead, bad), {"inconsistent HEAD", "not finite"});
    }
    bad = head;
    rc5d::testing::write_le64(bad, box, std::bit_cast<std::uint64_t>(1e9));
    expect_bad(replace_payload(bytes, kHead, bad), {"inconsistent HEAD", "inverted"});
    Tree5D nan_threshold = small_tree();
    nan_threshold.parameters.error_threshold = std::numeric_limits<double>::quiet_NaN();
    expect_bad(encode_rc5d(nan_threshold), {"inconsistent HEAD", "error_threshold"});
}

TEST(Rc5dFile, AnEmptyTreeIsRefused) {
    // Six roots need six nodes.
    expect_bad(encode_rc5d(Tree5D{}), {"inconsistent TREE", "root 0", "out of range"});
}

// The fuzz target's seed corpus (fuzz/corpus/rc5d) is the encoding of
// these random trees: each file loads as its tree. With RC5D_WRITE_FUZZ_CORPUS
// set (to anything), the files are written first, from the same trees.
TEST(Rc5dFile, TheFuzzSeedCorpusLoadsAsItsTrees) {
    const std::filesystem::path dir = std::filesystem::path(RC5D_SOURCE_DIR) / "fuzz/corpus/rc5d";
    const std::pair<std::uint32_t, std::uint32_t> sizes[] = {{6, 1}, {14, 4}, {40, 8}, {200, 30}};
    const bool rewrite = std::getenv("RC5D_WRITE_FUZZ_CORPUS") != nullptr;
    std::uint64_t seed = 1000;
    for (const auto& [nodes, lists] : sizes) {
        const std::filesystem::path path = dir / ("tree-" + std::to_string(nodes) + ".rc5d");
        const Tree5D tree = random_tree(seed++, nodes, lists);
        if (rewrite) write_rc5d(path, tree);
        EXPECT_EQ(load_rc5d(path), tree) << path;
    }
}

}  // namespace
}  // namespace rc5d::kdtree5d
