// A small deterministic random number generator (splitmix64). The same
// sequence on every platform and standard library, which the std::
// distributions do not promise: generated scenes, ray sets and test inputs
// depend only on their seeds.
#pragma once

#include <cstdint>

namespace rc5d {

class Rng {
public:
    explicit Rng(std::uint64_t seed) : state_(seed) {}

    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    // [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1p-53; }
    // [0, 1) with 24 random bits: exact in float as well as double.
    double uniform24() { return static_cast<double>(next() >> 40) * 0x1p-24; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    // 0 .. n-1, by multiply-shift rather than modulo: no bias towards small
    // values; unequal chances of at most n / 2^32, far below anything we measure.
    std::uint32_t below(std::uint32_t n) {
        return static_cast<std::uint32_t>(((next() >> 32) * std::uint64_t{n}) >> 32);
    }

    // An independent stream for part `which` of a seeded whole, so that a
    // change to one part does not reshuffle the others.
    [[nodiscard]] static Rng stream(std::uint64_t seed, std::uint64_t which) {
        Rng mixer(seed ^ (which * 0xD1B54A32D192ED03ull));
        return Rng(mixer.next());
    }

private:
    std::uint64_t state_;
};

}  // namespace rc5d
