// FlatMap (common/flat_map.h) against std::map: random insertions and
// lookups, keys crowded into few bits so that probes run long and the table
// grows many times; indices and insertion order as promised.
#include "common/flat_map.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "test_support.h"

namespace rc5d {
namespace {

using rc5d::testing::TestRng;

TEST(FlatMap, AgreesWithStdMapOnRandomInsertionsAndLookups) {
    TestRng rng(15);
    for (const std::uint32_t range : {4u, 100u, 5000u}) {
        FlatMap<std::uint64_t, int> flat;
        std::map<std::uint64_t, int> truth;
        std::vector<std::uint64_t> order;  // first insertions
        for (int step = 0; step < 20000; ++step) {
            // Keys that differ in their high bits only, or in their low ones.
            const std::uint64_t k = rng.below(range);
            const std::uint64_t key = step % 2 == 0 ? k << 40 : k;
            if (rng.below(2) == 0) {
                const auto [index, inserted] = flat.emplace(key, step);
                const auto [it, truth_inserted] = truth.emplace(key, step);
                ASSERT_EQ(inserted, truth_inserted);
                ASSERT_EQ(flat.value(index), it->second);
                if (inserted) order.push_back(key);
            } else {
                const int* found = flat.find(key);
                const auto it = truth.find(key);
                ASSERT_EQ(found != nullptr, it != truth.end()) << key;
                if (found != nullptr) {
                    ASSERT_EQ(*found, it->second);
                }
            }
        }
        ASSERT_EQ(flat.size(), truth.size());
        ASSERT_EQ(flat.items().size(), order.size());
        for (std::size_t k = 0; k < order.size(); ++k) {
            EXPECT_EQ(flat.items()[k].first, order[k]);  // insertion order
            EXPECT_EQ(flat.index_of(order[k]), k);       // an index never moves
        }
    }
}

TEST(FlatMap, ArrayKeysCompareEveryWord) {
    using Key = std::array<std::uint64_t, 3>;
    FlatMap<Key, int> flat;
    // Keys equal but for one word, in each place.
    const Key base{7, 8, 9};
    EXPECT_EQ(flat.emplace(base, 0).second, true);
    for (std::size_t w = 0; w < 3; ++w) {
        Key other = base;
        other[w] ^= 1;
        EXPECT_EQ(flat.find(other), nullptr);
        EXPECT_TRUE(flat.emplace(other, int(w) + 1).second);
        EXPECT_EQ(*flat.find(other), int(w) + 1);
    }
    EXPECT_EQ(flat.emplace(base, 5).second, false);  // the first value stays
    EXPECT_EQ(*flat.find(base), 0);
    EXPECT_EQ(flat.size(), 4u);
}

TEST(FlatMap, TakeItemsEmptiesTheMap) {
    FlatMap<std::uint64_t, int> flat;
    for (std::uint64_t k = 0; k < 100; ++k) flat.emplace(k * 17, int(k));
    const std::vector<std::pair<std::uint64_t, int>> items = flat.take_items();
    ASSERT_EQ(items.size(), 100u);
    for (std::size_t k = 0; k < items.size(); ++k) EXPECT_EQ(items[k].second, int(k));
    EXPECT_TRUE(flat.empty());
    EXPECT_EQ(flat.find(17), nullptr);
    EXPECT_EQ(flat.index_of(17), flat.npos);
    EXPECT_TRUE(flat.emplace(17, 1).second);  // usable again
    EXPECT_EQ(*flat.find(17), 1);
}

}  // namespace
}  // namespace rc5d
