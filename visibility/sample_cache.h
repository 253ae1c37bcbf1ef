// The sample cache (paper 3.2.3: "All requests for samples are directed
// through the cache. A sample is created if it does not already exist.
// Samples are eliminated from the cache when they are no longer needed."),
// shared by every cell of a build, so that a sample one branch of the tree
// rendered serves a neighbouring cell of another branch.
//
// Keys. Integers only: the sample's kind, face, resolution and tiles, and
// its coordinates as dyadic addresses within the root (SampleAddress in
// sampling.h). Words of SampleKey:
//   0: kind (bit 0: area), face (bits 1-3), side axis (4-5) and high (6)
//      for area-samples (0 for point-samples), width - 1 (8-20),
//      height - 1 (21-33), tiles_u - 1 (34-40), tiles_v - 1 (41-47);
//   point-samples: 1-3 the origin's x, y, z as points, 4-5 the direction
//      rectangle's u and v as intervals;
//   area-samples: 1-3 the origin box's x, y, z as intervals, 4-5 the
//      direction's u and v as points.
// A point (level, index) is the fixed-point fraction index * 2^(63 - level)
// of its root's interval (one value for one point, at any level); an
// interval (level, index) is the heap number 2^level + index. A
// point-sample's key leaves out the side: its render depends on the origin,
// not on which side the origin was sampled for, so the cells on either side
// of a splitting plane share the samples on it.
//
// The hit rule (DESIGN.md, Determinism). An entry is a sample rendered with
// a render set R (ids ascending) whose tiles saw the items V. A request with
// render set R' takes it only when V ⊆ R' ⊆ R, checked directly: every id of
// V by binary search in R', and R' ⊆ R by binary search of R' in R (once per
// requesting cell and R, remembered). It is exact: each pixel shows the
// least (depth, id) of the triangles of the set that cover it, a choice no
// other triangle of the set changes. A pixel that shows w ∈ V under R shows
// w under R' (w ∈ R', and every triangle of R' is in R, so none beats w); a
// pixel empty under R is covered by no triangle of R, so by none of R'. Each
// pixel is the same, and so are the tile lists and witnesses built from
// them. The spec's floats are a function of the key (DyadicPoint), which a
// hit checks. So a build gets the same samples whether or not, and from
// whom, a request hit: which requests hit may depend on timing, the results
// never do. Otherwise the request renders, and the render becomes another
// entry under the same key.
//
// Freeing (reference counts from the cells that hold them). A cell computes
// its candidate set through a Source, which pins every entry it returns;
// Source::hold then gives a Hold: one reference on every entry among the
// samples the cell's CandidateSet keeps (requested or inherited), to be
// released when the cell's children have inherited what they need (or at
// once for a leaf). An entry is freed when its last reference goes; what
// was returned stays valid (shared_ptr) as long as a cell keeps it.
//
// Threads. Any number of Sources may run at once from TBB tasks, each with
// its own renderer and item set. One mutex guards the entries; renders run
// outside it, so two cells that miss on one key at once may both render:
// the second keeps the entry the first inserted when it serves it (the two
// are equal by the rule), and counts a duplicate render.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <unordered_map>
#include <vector>

#include <glm/vec3.hpp>

#include "common/ray_space.h"
#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/renderer.h"
#include "scene/scene.h"
#include "visibility/sample.h"
#include "visibility/sampling.h"

namespace rc5d::visibility {

struct SampleCacheConfig {
    // When false every request renders and nothing is kept (Holds are
    // empty): the reference a build with the cache must equal.
    bool enabled = true;
};

struct SampleCacheStats {
    std::size_t requests = 0;  // point and area requests through the cache
    // Hits whose entry an ancestor of the requesting cell (or the cell
    // itself) rendered, took or held: reuse within a branch that inherit()
    // did not already give.
    std::size_t hits_within_branch = 0;
    std::size_t hits_across_branches = 0;  // every other hit (paper 3.2.3)
    std::size_t renders = 0;               // requests that rendered
    std::size_t rule_misses = 0;           // of renders: the key was held, V ⊆ R' ⊆ R was not
    std::size_t duplicate_renders = 0;     // of renders: a concurrent miss kept the other's
    // Restrictions inherit() refused (InheritedSamples), each a sample the
    // child may render again: after angular splits (point-samples) and
    // spatial splits (area-samples).
    std::size_t angular_refusals = 0, spatial_refusals = 0;
    std::size_t entries = 0;     // held now
    std::size_t bytes = 0;       // the held samples' bytes() now
    std::size_t peak_bytes = 0;  // the most bytes held at once
};

// Integer key of a sample (the layout is in the header comment).
struct SampleKey {
    std::array<std::uint64_t, 6> words{};
    friend bool operator==(const SampleKey&, const SampleKey&) = default;
};
[[nodiscard]] SampleKey sample_key(const PointSampleSpec& spec, const PointSampleAddress& address);
[[nodiscard]] SampleKey sample_key(const AreaSampleSpec& spec, const AreaSampleAddress& address);

class SampleCache {
    struct Entry;

public:
    class Source;

    // One cell's references on the cache's entries (the header comment).
    // Move-only; releases them when destroyed unless released before. It
    // must not outlive its cache.
    class Hold {
    public:
        Hold() = default;
        Hold(Hold&& other) noexcept;
        Hold& operator=(Hold&& other) noexcept;
        Hold(const Hold&) = delete;
        Hold& operator=(const Hold&) = delete;
        ~Hold() { release(); }
        void release();
        [[nodiscard]] std::size_t size() const { return entries_.size(); }

    private:
        friend class Source;
        SampleCache* cache_ = nullptr;
        std::vector<Entry*> entries_;
    };

    // The SampleSource of one cell's candidate_set call: `render_set` (ids
    // ascending) is the cell's, `items` its ItemSet, `renderer` this
    // thread's. All must outlive the Source; one thread uses it at a time.
    class Source final : public SampleSource {
    public:
        Source(SampleCache& cache, const Cell5D& cell, std::span<const std::uint32_t> render_set,
               const raster::ItemSet& items, raster::Renderer& renderer);
        Source(const Source&) = delete;
        Source& operator=(const Source&) = delete;
        ~Source() override;

        [[nodiscard]] std::shared_ptr<const PointSample> point(
            const PointSampleSpec& spec, const PointSampleAddress& address) override;
        [[nodiscard]] std::shared_ptr<const AreaSample> area(
            const AreaSampleSpec& spec, const AreaSampleAddress& address) override;

        // The cell's references on the entries among `samples` (its
        // CandidateSet's), and the pins of what it requested let go.
        [[nodiscard]] Hold hold(const CellSamples& samples);

    private:
        friend class SampleCache;
        template <typename Sample, typename Spec>
        std::shared_ptr<const Sample> request(const Spec& spec, const SampleKey& key);
        bool serves(const Entry& entry);
        void unpin_all();

        SampleCache& cache_;
        Cell5D cell_;
        std::span<const std::uint32_t> render_set_;
        const raster::ItemSet& items_;
        raster::Renderer& renderer_;
        raster::ItemBuffer scratch_;
        std::shared_ptr<const std::vector<std::uint32_t>> own_set_;  // made at the first render
        // R' ⊆ R, by R, for the entries this cell looked at (the shared_ptr
        // keeps R's address from being reused while remembered).
        std::vector<std::pair<std::shared_ptr<const std::vector<std::uint32_t>>, bool>> subset_;
        std::vector<Entry*> pins_;
    };

    // `root_lo`, `root_hi`: the scene's root box, which every spec must carry.
    SampleCache(const glm::dvec3& root_lo, const glm::dvec3& root_hi,
                const SampleCacheConfig& config = {});
    ~SampleCache();
    SampleCache(const SampleCache&) = delete;
    SampleCache& operator=(const SampleCache&) = delete;

    [[nodiscard]] const SampleCacheConfig& config() const { return config_; }
    [[nodiscard]] SampleCacheStats stats() const;

    // inherit()'s refusals, into the statistics.
    void count_refusals(const InheritedSamples& inherited);

    // A cell's candidate set with its samples through the cache, and the
    // cell's Hold on them.
    struct CellResult {
        CandidateSet set;
        Hold hold;
    };
    [[nodiscard]] CellResult candidate_set(const scene::Scene& scene, const Cell5D& cell,
                                           std::span<const std::uint32_t> render_set,
                                           const InheritedSamples& inherited,
                                           const SamplingConfig& config,
                                           raster::Renderer& renderer);

private:
    struct KeyHash {
        std::size_t operator()(const SampleKey& key) const;
    };

    // The first entry under `key` that serves `source` (V ⊆ R' ⊆ R);
    // `key_held` set when the key has entries. Under mutex_, as the others.
    Entry* find_serving(const SampleKey& key, Source& source, bool* key_held);
    void insert(std::unique_ptr<Entry> entry);
    void unref(Entry* entry);

    glm::dvec3 root_lo_, root_hi_;
    SampleCacheConfig config_;
    mutable std::mutex mutex_;
    std::unordered_map<SampleKey, std::vector<std::unique_ptr<Entry>>, KeyHash> entries_;
    std::unordered_map<const void*, Entry*> by_sample_;  // an entry by its sample's address
    SampleCacheStats stats_;
};

}  // namespace rc5d::visibility
