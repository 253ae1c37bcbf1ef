// A hash map for small integer keys (one or a few 64-bit words) that a hot
// loop looks up thousands of times: the entries sit in one vector in the
// order they were inserted, and an open-addressing table of indices into it
// finds them with linear probing. A build's quad-trees look up each sample
// of a cell several times (about 4,500 lookups among 1,000 samples per cell
// at depth 13 of the paper's trial 2), where std::map's pointer chasing
// took 12% of the build.
//
// Only insertion and lookup: nothing is erased. An entry's index (its place
// in insertion order) never changes; pointers to values stay valid until the
// next insertion.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "common/check.h"

namespace rc5d {

// A hash of 64-bit words (each word stirred in turn, then finalised as in
// SplitMix64), good enough for keys that differ in a few low or high bits.
[[nodiscard]] inline std::uint64_t hash_words(const std::uint64_t* words, std::size_t count) {
    std::uint64_t h = 0x9E3779B97F4A7C15u;
    for (std::size_t k = 0; k < count; ++k) {
        h ^= words[k] + 0x9E3779B97F4A7C15u + (h << 6) + (h >> 2);
        h = (h ^ (h >> 31)) * 0xBF58476D1CE4E5B9u;
    }
    return h ^ (h >> 29);
}

// Keys: std::uint64_t or std::array<std::uint64_t, N>.
template <typename Key>
struct FlatKey;
template <>
struct FlatKey<std::uint64_t> {
    static std::uint64_t hash(std::uint64_t key) { return hash_words(&key, 1); }
};
template <std::size_t N>
struct FlatKey<std::array<std::uint64_t, N>> {
    static std::uint64_t hash(const std::array<std::uint64_t, N>& key) {
        return hash_words(key.data(), N);
    }
};

template <typename Key, typename Value>
class FlatMap {
public:
    using Item = std::pair<Key, Value>;

    [[nodiscard]] std::size_t size() const { return items_.size(); }
    [[nodiscard]] bool empty() const { return items_.empty(); }
    // The entries in insertion order.
    [[nodiscard]] const std::vector<Item>& items() const { return items_; }
    // Leaves the map empty, its entries (in insertion order) moved out.
    [[nodiscard]] std::vector<Item> take_items() {
        std::vector<Item> out = std::move(items_);
        clear();
        return out;
    }

    void clear() {
        items_.clear();
        slots_.clear();
    }

    static constexpr std::size_t npos = ~std::size_t{0};

    // The index of the entry under `key`, or npos.
    [[nodiscard]] std::size_t index_of(const Key& key) const {
        if (slots_.empty()) return npos;
        const std::size_t mask = slots_.size() - 1;
        for (std::size_t s = FlatKey<Key>::hash(key) & mask;; s = (s + 1) & mask) {
            const std::uint32_t index = slots_[s];
            if (index == kEmpty) return npos;
            if (items_[index].first == key) return index;
        }
    }
    // The value under `key`, or nullptr.
    [[nodiscard]] Value* find(const Key& key) {
        const std::size_t index = index_of(key);
        return index == npos ? nullptr : &items_[index].second;
    }
    [[nodiscard]] Value& value(std::size_t index) { return items_[index].second; }

    // Inserts `value` under `key` unless the key is there; returns the
    // index of the entry under the key and whether it was inserted.
    std::pair<std::size_t, bool> emplace(const Key& key, Value value) {
        if (2 * (items_.size() + 1) > slots_.size()) {
            rehash(std::max<std::size_t>(16, slots_.size() * 2));
        }
        const std::size_t mask = slots_.size() - 1;
        std::size_t s = FlatKey<Key>::hash(key) & mask;
        for (;; s = (s + 1) & mask) {
            const std::uint32_t index = slots_[s];
            if (index == kEmpty) break;
            if (items_[index].first == key) return {index, false};
        }
        RC5D_CHECK_LT(items_.size(), std::size_t{kEmpty});
        slots_[s] = std::uint32_t(items_.size());
        items_.emplace_back(key, std::move(value));
        return {items_.size() - 1, true};
    }

private:
    static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;

    // `size` slots (a power of two), every entry placed again.
    void rehash(std::size_t size) {
        slots_.assign(size, kEmpty);
        const std::size_t mask = size - 1;
        for (std::size_t k = 0; k < items_.size(); ++k) {
            std::size_t s = FlatKey<Key>::hash(items_[k].first) & mask;
            while (slots_[s] != kEmpty) s = (s + 1) & mask;
            slots_[s] = std::uint32_t(k);
        }
    }

    std::vector<Item> items_;
    std::vector<std::uint32_t> slots_;  // kEmpty or an index into items_
};

}  // namespace rc5d
