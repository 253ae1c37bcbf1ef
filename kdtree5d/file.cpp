// The .rc5d format (docs/rc5d-format.md): a writer that appends fixed-width
// little-endian fields and LEB128 varints, and a reader that checks every
// length against what remains before it reads or allocates.
#include "kdtree5d/file.h"

#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <span>
#include <vector>

#include "common/error.h"
#include "common/file_io.h"
#include "common/version.h"

namespace rc5d::kdtree5d {
namespace {

// Magic: "RC5D", then bytes a text-mode transfer changes (PNG's trick): a
// high-bit byte (7-bit channels), CR LF (CRLF <-> LF conversion), ^Z (DOS
// end of file) and a lone LF (LF -> CRLF conversion).
constexpr char kMagic[] = {'R', 'C', '5', 'D', '\x89', '\r', '\n', '\x1a', '\n'};
constexpr std::size_t kMagicSize = sizeof kMagic;

// Sections, in file order. Each: tag (4 bytes), payload length (u64),
// XXH64 of the payload (seed 0, u64), payload.
constexpr std::string_view kTagHeader = "HEAD";
constexpr std::string_view kTagTree = "TREE";
constexpr std::string_view kTagLists = "LIST";
constexpr std::string_view kTagEnd = "END.";
constexpr std::size_t kSectionHeaderSize = 4 + 8 + 8;

// The fewest bytes a node takes (a leaf: dim, list index, sample depth).
constexpr std::size_t kMinNodeBytes = 1 + 4 + 1;

std::string hex64(std::uint64_t value) {
    char buffer[19];
    std::snprintf(buffer, sizeof buffer, "0x%016llx", static_cast<unsigned long long>(value));
    return buffer;
}

std::uint64_t checksum(std::string_view payload) {
    return XXH64(payload.data(), payload.size(), 0);
}

// Writing ---------------------------------------------------------------------

class Writer {
public:
    void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void u64(std::uint64_t v) {
        for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
    void varint(std::uint32_t v) {
        while (v >= 0x80) {
            u8(static_cast<std::uint8_t>(v | 0x80));
            v >>= 7;
        }
        u8(static_cast<std::uint8_t>(v));
    }
    void bytes(std::string_view s) { out_.append(s); }
    void string(std::string_view s) {
        u32(static_cast<std::uint32_t>(s.size()));
        bytes(s);
    }
    void section(std::string_view tag, std::string_view payload) {
        bytes(tag);
        u64(payload.size());
        u64(checksum(payload));
        bytes(payload);
    }
    [[nodiscard]] std::string take() { return std::move(out_); }

private:
    std::string out_;
};

std::string header_payload(const Tree5D& tree, std::string_view program_version) {
    Writer w;
    w.string(program_version);
    w.u64(tree.scene_hash);
    w.u32(tree.triangle_count);
    for (int i = 0; i < 3; ++i) w.f64(tree.root_lo[i]);
    for (int i = 0; i < 3; ++i) w.f64(tree.root_hi[i]);
    const BuildParameters& p = tree.parameters;
    w.u8(static_cast<std::uint8_t>(p.strategy));
    w.u32(p.max_candidates);
    w.u32(p.max_depth);
    w.u32(p.sample_depth);
    w.u32(p.min_sample_depth);
    w.u32(p.sample_depth_fall);
    w.u32(p.resolution);
    w.u32(p.min_resolution);
    w.u32(p.resolution_fall);
    w.u32(p.tiles);
    w.f64(p.error_threshold);
    w.u32(p.point_depth);
    w.u32(p.minor_depth_drop);
    w.string(p.backend);
    w.u8(p.balanced ? 1 : 0);
    return w.take();
}

std::string tree_payload(const Tree5D& tree) {
    Writer w;
    w.u32(static_cast<std::uint32_t>(tree.nodes.size()));
    for (const std::uint32_t root : tree.roots) w.u32(root);
    for (const Node& node : tree.nodes) {
        w.u8(node.dim);
        if (node.leaf()) {
            w.u32(node.list);
            w.u8(node.sample_depth);
        } else {
            w.u32(node.child[0]);
            w.u32(node.child[1]);
        }
    }
    return w.take();
}

std::string lists_payload(const Tree5D& tree) {
    Writer w;
    w.u32(static_cast<std::uint32_t>(tree.lists.size()));
    for (const std::vector<std::uint32_t>& list : tree.lists) {
        w.varint(static_cast<std::uint32_t>(list.size()));
        std::uint32_t previous = 0;
        for (const std::uint32_t id : list) {
            w.varint(id - previous);
            previous = id;
        }
    }
    return w.take();
}

// Reading ---------------------------------------------------------------------

// Reads one section's payload (or the file's fixed start); `what` names it
// in messages. Running out of bytes inside a payload whose checksum matched
// is an inconsistency of the writer, not a truncation of the file.
class Reader {
public:
    Reader(std::string_view bytes, const std::string& source, std::string what)
        : bytes_(bytes), source_(source), what_(std::move(what)) {}

    [[nodiscard]] std::size_t remaining() const { return bytes_.size() - pos_; }
    [[nodiscard]] std::size_t position() const { return pos_; }

    [[noreturn]] void fail(std::string_view problem) const {
        throw_bad_input(source_, "inconsistent " + what_ + ": " + std::string(problem));
    }
    void need(std::size_t n, std::string_view field) const {
        if (remaining() < n) {
            fail("it ends inside " + std::string(field) + " (at byte " + std::to_string(pos_) +
                 " of " + std::to_string(bytes_.size()) + ")");
        }
    }
    std::uint8_t u8(std::string_view field) {
        need(1, field);
        return static_cast<std::uint8_t>(bytes_[pos_++]);
    }
    std::uint32_t u32(std::string_view field) {
        need(4, field);
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) {
            v |= std::uint32_t{static_cast<std::uint8_t>(bytes_[pos_ + i])} << (8 * i);
        }
        pos_ += 4;
        return v;
    }
    std::uint64_t u64(std::string_view field) {
        need(8, field);
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i) {
            v |= std::uint64_t{static_cast<std::uint8_t>(bytes_[pos_ + i])} << (8 * i);
        }
        pos_ += 8;
        return v;
    }
    double f64(std::string_view field) {
        const double v = std::bit_cast<double>(u64(field));
        if (!std::isfinite(v)) fail(std::string(field) + " is not finite");
        return v;
    }
    // LEB128, at most 5 bytes and 32 bits, shortest form only (so that every
    // value has one encoding and a decoded file re-encodes to its bytes).
    std::uint32_t varint(std::string_view field) {
        std::uint64_t v = 0;
        for (int i = 0; i < 5; ++i) {
            const std::uint8_t byte = u8(field);
            v |= std::uint64_t{byte & 0x7Fu} << (7 * i);
            if ((byte & 0x80) == 0) {
                if (i > 0 && byte == 0) fail(std::string(field) + " is not in shortest form");
                if (v > 0xFFFFFFFFu) fail(std::string(field) + " exceeds 32 bits");
                return static_cast<std::uint32_t>(v);
            }
        }
        fail(std::string(field) + " is longer than 5 bytes");
    }
    std::string_view take(std::size_t n, std::string_view field) {
        need(n, field);
        const std::string_view s = bytes_.substr(pos_, n);
        pos_ += n;
        return s;
    }
    // A string of printable ASCII (it is shown in messages).
    std::string string(std::string_view field) {
        const std::uint32_t size = u32(field);
        const std::string_view s = take(size, field);
        for (const char c : s) {
            if (c < 0x20 || c > 0x7E) fail(std::string(field) + " is not printable ASCII");
        }
        return std::string(s);
    }
    void finish() const {
        if (remaining() != 0) fail(std::to_string(remaining()) + " unused bytes at its end");
    }

private:
    std::string_view bytes_;
    const std::string& source_;
    std::string what_;
    std::size_t pos_ = 0;
};

// Splits the file into its sections, checking each one's framing and
// checksum, in order.
class SectionReader {
public:
    SectionReader(std::string_view bytes, const std::string& source)
        : bytes_(bytes), source_(source) {}

    void start() {
        // Compare what there is first, so a short text file says "wrong
        // magic" rather than "truncated".
        const std::size_t n = std::min(bytes_.size(), kMagicSize);
        if (bytes_.substr(0, n) != std::string_view(kMagic, n)) {
            if (n >= 4 && bytes_.substr(0, 4) == "RC5D") {
                throw_bad_input(source_,
                                "wrong magic: the bytes after \"RC5D\" differ, as a text-mode "
                                "transfer (line endings changed) would leave them");
            }
            throw_bad_input(source_, "wrong magic: not a .rc5d file");
        }
        if (bytes_.size() < kMagicSize + 4) {
            truncated("in the format version (byte " + std::to_string(kMagicSize) + ")");
        }
        std::uint32_t version = 0;
        for (int i = 0; i < 4; ++i) {
            version |= std::uint32_t{static_cast<std::uint8_t>(bytes_[kMagicSize + i])} << (8 * i);
        }
        if (version != kRc5dFormatVersion) {
            throw_bad_input(source_, "format version " + std::to_string(version) +
                                         ", this program reads version " +
                                         std::to_string(kRc5dFormatVersion));
        }
        pos_ = kMagicSize + 4;
    }

    // The next section's payload, which must carry `tag`.
    std::string_view section(std::string_view tag) {
        const std::string where = "the " + std::string(tag) + " section";
        if (bytes_.size() - pos_ < kSectionHeaderSize) {
            truncated("in " + where + "'s header at byte " + std::to_string(pos_) + " (" +
                      std::to_string(bytes_.size() - pos_) + " of its " +
                      std::to_string(kSectionHeaderSize) + " bytes present)");
        }
        const std::string_view found = bytes_.substr(pos_, 4);
        if (found != tag) {
            std::string shown;
            for (const char c : found) shown += (c >= 0x20 && c <= 0x7E) ? c : '?';
            throw_bad_input(source_, "corrupt: expected " + where + " at byte " +
                                         std::to_string(pos_) + ", found tag \"" + shown + "\"");
        }
        const std::uint64_t length = read_u64(pos_ + 4);
        const std::uint64_t stored = read_u64(pos_ + 12);
        const std::size_t payload_at = pos_ + kSectionHeaderSize;
        if (length > bytes_.size() - payload_at) {
            truncated("in " + where + " at byte " + std::to_string(payload_at) + " (" +
                      std::to_string(bytes_.size() - payload_at) + " of its " +
                      std::to_string(length) + " bytes present)");
        }
        const std::string_view payload = bytes_.substr(payload_at, length);
        const std::uint64_t computed = checksum(payload);
        if (computed != stored) {
            throw_bad_input(source_, "corrupt: " + where + "'s checksum does not match (stored " +
                                         hex64(stored) + ", computed " + hex64(computed) + ")");
        }
        pos_ = payload_at + length;
        return payload;
    }

    void finish() const {
        if (pos_ != bytes_.size()) {
            throw_bad_input(source_, "trailing bytes: " + std::to_string(bytes_.size() - pos_) +
                                         " bytes after the end marker at byte " +
                                         std::to_string(pos_));
        }
    }

private:
    [[noreturn]] void truncated(const std::string& where) const {
        throw_bad_input(source_, "truncated " + where);
    }
    [[nodiscard]] std::uint64_t read_u64(std::size_t at) const {
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i) {
            v |= std::uint64_t{static_cast<std::uint8_t>(bytes_[at + i])} << (8 * i);
        }
        return v;
    }

    std::string_view bytes_;
    const std::string& source_;
    std::size_t pos_ = 0;
};

void read_header(std::string_view payload, const std::string& source, Rc5dContents& out,
                 std::optional<std::uint64_t> expected_scene_hash) {
    Reader r(payload, source, "HEAD section");
    Tree5D& tree = out.tree;
    out.program_version = r.string("the program version");
    tree.scene_hash = r.u64("the scene hash");
    if (expected_scene_hash && *expected_scene_hash != tree.scene_hash) {
        throw_bad_input(source, "built for another scene: the file's scene hash is " +
                                    hex64(tree.scene_hash) + ", the scene's is " +
                                    hex64(*expected_scene_hash));
    }
    tree.triangle_count = r.u32("the triangle count");
    for (int i = 0; i < 3; ++i) tree.root_lo[i] = r.f64("the root box");
    for (int i = 0; i < 3; ++i) tree.root_hi[i] = r.f64("the root box");
    for (int i = 0; i < 3; ++i) {
        if (!(tree.root_lo[i] <= tree.root_hi[i])) r.fail("the root box is inverted");
    }
    BuildParameters& p = tree.parameters;
    const std::uint8_t strategy = r.u8("the strategy");
    if (strategy > static_cast<std::uint8_t>(Strategy::kSeparation)) {
        r.fail("unknown strategy " + std::to_string(strategy));
    }
    p.strategy = static_cast<Strategy>(strategy);
    p.max_candidates = r.u32("max_candidates");
    p.max_depth = r.u32("max_depth");
    p.sample_depth = r.u32("sample_depth");
    p.min_sample_depth = r.u32("min_sample_depth");
    p.sample_depth_fall = r.u32("sample_depth_fall");
    p.resolution = r.u32("resolution");
    p.min_resolution = r.u32("min_resolution");
    p.resolution_fall = r.u32("resolution_fall");
    p.tiles = r.u32("tiles");
    p.error_threshold = r.f64("error_threshold");
    p.point_depth = r.u32("point_depth");
    p.minor_depth_drop = r.u32("minor_depth_drop");
    p.backend = r.string("the backend");
    const std::uint8_t balanced = r.u8("balanced");
    if (balanced > 1) r.fail("balanced is " + std::to_string(balanced) + ", not 0 or 1");
    p.balanced = balanced == 1;
    r.finish();
}

void read_tree(std::string_view payload, const std::string& source, Tree5D& tree) {
    Reader r(payload, source, "TREE section");
    const std::uint32_t count = r.u32("the node count");
    for (std::uint32_t& root : tree.roots) root = r.u32("the roots");
    // Checked before allocating: a huge count cannot exhaust memory.
    if (count > r.remaining() / kMinNodeBytes) {
        r.fail(std::to_string(count) + " nodes cannot fit in the " + std::to_string(r.remaining()) +
               " bytes that remain");
    }
    tree.nodes.assign(count, Node{});
    for (std::uint32_t i = 0; i < count; ++i) {
        Node& node = tree.nodes[i];
        const std::string field = "node " + std::to_string(i);
        node.dim = r.u8(field);
        if (node.leaf()) {
            node.list = r.u32(field);
            node.sample_depth = r.u8(field);
        } else if (node.dim < 5) {
            node.child[0] = r.u32(field);
            node.child[1] = r.u32(field);
        } else {
            r.fail(field + " has unknown split dim " + std::to_string(node.dim));
        }
    }
    r.finish();

    // The structure: every root and child in range, children after their
    // parent (so no cycles), no node reached twice.
    std::vector<std::uint8_t> reached(count, 0);
    const auto reach = [&](std::uint32_t index) {
        if (reached[index]) r.fail("node " + std::to_string(index) + " is reachable twice");
        reached[index] = 1;
    };
    for (int f = 0; f < 6; ++f) {
        const std::uint32_t root = tree.roots[f];
        if (root >= count) {
            r.fail("root " + std::to_string(f) + " is node " + std::to_string(root) +
                   ", out of range (" + std::to_string(count) + " nodes)");
        }
        reach(root);
    }
    for (std::uint32_t i = 0; i < count; ++i) {
        const Node& node = tree.nodes[i];
        if (node.leaf()) continue;
        for (int c = 0; c < 2; ++c) {
            const std::uint32_t child = node.child[c];
            const std::string which = "node " + std::to_string(i) + "'s child " +
                                      std::to_string(c) + " (" + std::to_string(child) + ")";
            if (child >= count) {
                r.fail(which + " is out of range (" + std::to_string(count) + " nodes)");
            }
            if (child <= i) r.fail(which + " is not after its parent");
            reach(child);
        }
    }
}

void read_lists(std::string_view payload, const std::string& source, Tree5D& tree) {
    Reader r(payload, source, "LIST section");
    const std::uint32_t count = r.u32("the list count");
    // Each list takes at least one byte (its size).
    if (count > r.remaining()) {
        r.fail(std::to_string(count) + " lists cannot fit in the " + std::to_string(r.remaining()) +
               " bytes that remain");
    }
    tree.lists.assign(count, {});
    for (std::uint32_t l = 0; l < count; ++l) {
        const std::string field = "list " + std::to_string(l);
        const std::uint32_t size = r.varint(field + "'s size");
        // Each id takes at least one byte; strictly ascending ids below the
        // triangle count are at most that many.
        if (size > r.remaining() || size > tree.triangle_count) {
            r.fail(field + "'s size " + std::to_string(size) + " exceeds what the " +
                   std::to_string(r.remaining()) + " remaining bytes and " +
                   std::to_string(tree.triangle_count) + " triangles allow");
        }
        std::vector<std::uint32_t>& list = tree.lists[l];
        list.reserve(size);
        std::uint64_t previous = 0;
        for (std::uint32_t k = 0; k < size; ++k) {
            const std::uint32_t delta = r.varint(field);
            if (k > 0 && delta == 0) r.fail(field + " is not strictly ascending");
            const std::uint64_t id = previous + delta;
            if (id >= tree.triangle_count) {
                r.fail(field + " holds id " + std::to_string(id) + ", not below the " +
                       std::to_string(tree.triangle_count) + " triangles");
            }
            list.push_back(static_cast<std::uint32_t>(id));
            previous = id;
        }
    }
    r.finish();

    // Lists are distinct (equal sets are stored once).
    std::vector<std::uint32_t> order(count);
    for (std::uint32_t l = 0; l < count; ++l) order[l] = l;
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return tree.lists[a] < tree.lists[b] || (tree.lists[a] == tree.lists[b] && a < b);
    });
    for (std::size_t k = 1; k < order.size(); ++k) {
        if (tree.lists[order[k - 1]] == tree.lists[order[k]]) {
            r.fail("lists " + std::to_string(order[k - 1]) + " and " + std::to_string(order[k]) +
                   " are equal");
        }
    }
    for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
        const Node& node = tree.nodes[i];
        if (node.leaf() && node.list >= count) {
            throw_bad_input(source, "inconsistent TREE section: node " + std::to_string(i) +
                                        "'s list " + std::to_string(node.list) +
                                        " is out of range (" + std::to_string(count) + " lists)");
        }
    }
}

}  // namespace

std::string encode_rc5d(const Tree5D& tree, std::string_view program_version) {
    Writer w;
    w.bytes(std::string_view(kMagic, kMagicSize));
    w.u32(kRc5dFormatVersion);
    w.section(kTagHeader, header_payload(tree, program_version));
    w.section(kTagTree, tree_payload(tree));
    w.section(kTagLists, lists_payload(tree));
    w.section(kTagEnd, {});
    return w.take();
}

std::string encode_rc5d(const Tree5D& tree) { return encode_rc5d(tree, kVersionString); }

Rc5dContents decode_rc5d_contents(std::string_view bytes, const std::string& source,
                                  std::optional<std::uint64_t> expected_scene_hash) {
    Rc5dContents out;
    SectionReader sections(bytes, source);
    sections.start();
    read_header(sections.section(kTagHeader), source, out, expected_scene_hash);
    const std::string_view tree = sections.section(kTagTree);
    const std::string_view lists = sections.section(kTagLists);
    const std::string_view end = sections.section(kTagEnd);
    if (!end.empty()) {
        throw_bad_input(source, "inconsistent end marker: it has " + std::to_string(end.size()) +
                                    " bytes, not 0");
    }
    sections.finish();
    read_tree(tree, source, out.tree);
    read_lists(lists, source, out.tree);
    return out;
}

Tree5D decode_rc5d(std::string_view bytes, const std::string& source) {
    return std::move(decode_rc5d_contents(bytes, source).tree);
}

void write_rc5d(const std::filesystem::path& path, const Tree5D& tree) {
    write_file_atomic(path, std::string_view(encode_rc5d(tree)));
}

Tree5D load_rc5d(const std::filesystem::path& path,
                 std::optional<std::uint64_t> expected_scene_hash) {
    const std::string bytes = read_file(path);
    return std::move(decode_rc5d_contents(bytes, path.string(), expected_scene_hash).tree);
}

}  // namespace rc5d::kdtree5d
