// Adaptive sampling of a cell's exit sides and the candidate set of one
// cell (paper 3.3, after Nirenstein et al. 2001; DESIGN.md, Candidate sets
// and Samples).
//
// Each exit side is sampled twice over, by a quad-tree each:
//   point-samples: origins on the side, each seeing the cell's whole
//     direction rectangle (3.3.1);
//   area-samples: directions of the cell's rectangle (those that leave
//     through the side), each seeing the whole side (3.3.2).
// A quad-tree samples the four corners of its surface first and splits a
// quad while its four corner samples disagree by more than the error
// threshold and the sample depth allows; corners are shared between
// neighbouring quads, keyed by integer quad-tree coordinates.
//
// Determinism (DESIGN.md). A cell's result is a pure function of the scene,
// the cell, the render set, the samples it inherits and the config. What a
// child inherits follows from the parent's samples and the child's bounds
// alone (inherit()), never from what a cache holds, so whether a sample is
// restricted or rendered anew is decided by the tree. Every sample request
// goes through a SampleSource, behind which a cache can sit: it must return
// exactly what a render of the spec with the render set would give (a
// sample rendered with a set R whose items are V is that sample for any set
// R' with V ⊆ R' ⊆ R).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "common/ray.h"
#include "common/ray_space.h"
#include "raster/item_buffer.h"
#include "raster/item_set.h"
#include "raster/renderer.h"
#include "scene/scene.h"
#include "visibility/sample.h"

namespace rc5d::visibility {

// Configuration -----------------------------------------------------------------

// The sampling knobs (DESIGN.md, Samples; the command line's sampling
// options). The schedule over cell depth d (the number of splits from the
// root, the sum of the cell's address levels):
//   sample depth  S(d) = max(min_sample_depth, sample_depth - d / sample_depth_fall)
//   resolution    W(d) = max(min_resolution, resolution >> (d / resolution_fall))
//   the dominant kind (area-samples while d < point_depth, point-samples
//   from there on) samples to S(d), the other to max(0, S(d) - minor_depth_drop).
// With the defaults: area-samples to depth 2 and point-samples to depth 1
// at 64 x 64 pixels for cell depths 0..11; point-samples to 1 and
// area-samples to 0 (the corners) at 32 x 32 for 12..23; both to 0 below,
// 16 x 16 down to 35, then 8 x 8. They come from measuring false exclusion
// against sampling time on cells of depths 0..10 in the rooms scene, oa_dm1
// and the teapot
// (CandidateSetLong.FalseExclusionAgainstTimeTable in
// tests/visibility/candidate_set_long_check.cpp): resolution and sample
// depth matter most, the error threshold little at these depths (corners
// far apart rarely agree within it, so quads mostly split to the depth
// allowed); deep sampling is another matter (see error_threshold).
struct SamplingConfig {
    // S at the root: at most (2^S + 1)^2 samples of each kind on a side.
    // Paper Table 1 uses 6 with a GPU; 2 keeps a CPU build's renders per
    // cell near sixty while the measured false exclusion stays well below
    // 0.5% (3 cuts it by more than half for 2.5 times the renders).
    int sample_depth = 2;
    // The least S any cell samples to: 0 still takes the four corners.
    int min_sample_depth = 0;
    // Cell levels per step down of S (3.3.2: no deeper than the parent).
    // Falling every 6 levels gave three times the measured false exclusion
    // (cells of depths 6..10 then sample shallower and coarser).
    int sample_depth_fall = 12;
    // Pixels per side of a sample at the root (a power of two, at least
    // tiles, at most raster::kMaxViewportSize). 64 measured less than half of
    // 32's false exclusion (small triangles fall between 32's pixels) for
    // twice the time; 128 halves it again for 2.5 times the time.
    int resolution = 64;
    // The least resolution (a power of two, at least tiles).
    int min_resolution = 8;
    // Cell levels per halving of the resolution (3.3.2: children need no
    // higher resolution than their parent).
    int resolution_fall = 12;
    // Tiles per side of a sample's grid (paper 3.2.3: a child keeps the
    // tiles inside it): 4 lets two splits of a dimension restrict before
    // a render.
    int tiles = 4;
    // Err above which a quad splits (Nirenstein et al.'s threshold): the
    // share of a corner sample's weighted pixels whose items not all four
    // corners saw. The paper leaves it to the user. At the default sample
    // depth 0.3 instead of 0.1 saves little (oa_dm5, cell depth 10: 1.3
    // times as fast) and can cost much (the classify test's small scene at
    // 32 px: 1.9% of random rays miss their first hit, against 0.54%). At
    // the paper's sample depth 6 (cell depth 10, strategy size, --threads 2;
    // `rc5d-cpu eval` of primary, diffuse and random rays over each scene's
    // views; oa_dm1, oa_dm2, oa_dm5, islandctf, the teapot and 2 x 2 rooms)
    // 0.3 builds 2.2 to 3.9 times as fast as 0.1 (0.2: 1.7 to 2.6 times),
    // rendering 0.38 to 0.58 of the samples, and the share of wrong first
    // hits rises 1.1 to 5.7 times on average but stays at most 0.12% on
    // every scene and kind of ray, 0.31% in the worst view (0.1: 0.063% and
    // 0.21%): what 0.1 renders beyond 0.3 there is mostly area-samples (89%
    // on oa_dm5) in quads whose corners agree on 70 to 90% of their pixels. So
    // scripts/reproduce-paper.sh builds the paper's trials with 0.3.
    double error_threshold = 0.1;
    // Cell depth from which point-samples dominate (3.3.2: area-samples
    // near the root, where sides are large, point-samples deeper down).
    // Area-samples measured better than point-samples at every depth up
    // to 10; 12 hands over where sample depth and resolution first fall.
    int point_depth = 12;
    // How much shallower the other kind samples.
    int minor_depth_drop = 1;

    // Throws kBadInput naming the field when a value is out of range.
    void validate() const;

    // The schedule above.
    [[nodiscard]] int sample_depth_at(int cell_depth) const;
    [[nodiscard]] int point_depth_at(int cell_depth) const;
    [[nodiscard]] int area_depth_at(int cell_depth) const;
    [[nodiscard]] int resolution_at(int cell_depth) const;
};

// The number of splits from its root that made `cell`.
[[nodiscard]] int cell_depth(const Cell5D& cell);

// Samples a cell holds ----------------------------------------------------------------

// Where a sample sits in its side's quad-tree: integer coordinates (i, j)
// over 2^level + 1 positions per axis (along the side's axes
// (side.axis + 1) % 3 and (side.axis + 2) % 3 for point-samples, along u
// and v of the directions that leave through the side for area-samples).
struct QuadKey {
    BoxSide side;
    int level = 0;
    int i = 0, j = 0;
    friend bool operator==(const QuadKey&, const QuadKey&) = default;
};

struct HeldPointSample {
    std::shared_ptr<const PointSample> sample;
    QuadKey key;  // in the quad-tree of the cell that took or kept it
};
struct HeldAreaSample {
    std::shared_ptr<const AreaSample> sample;
    QuadKey key;
};

// The samples a cell's candidate set used, in a fixed order (exit sides in
// exit_sides() order, keys ascending), for its children.
struct CellSamples {
    std::vector<HeldPointSample> points;
    std::vector<HeldAreaSample> areas;
};

// What a child keeps of its parent's samples (paper 3.2.3): those its bounds
// do not cross, restricted to its rectangle (point-samples, after an angular
// split) or its side (area-samples, after a spatial split) where the bounds
// are tile bounds; the others are refused and rendered again when needed
// (3.3.1). Keys are left as the parent's: the child looks samples up by
// where they are (origin or direction), not by key.
struct InheritedSamples {
    std::vector<std::shared_ptr<const PointSample>> points;
    std::vector<std::shared_ptr<const AreaSample>> areas;
    RestrictionStats restriction;  // both kinds
    // Of restriction.refused: point-samples an angular split cut (3.3.1) and
    // area-samples a spatial split cut (3.3.2), each a render the child may
    // have to make again.
    std::size_t angular_refusals = 0, spatial_refusals = 0;
};

// A function of the parent's samples and the child's bounds only.
[[nodiscard]] InheritedSamples inherit(const CellSamples& parent, const Cell5D& child);

// Sample addresses ----------------------------------------------------------------------

// A point of a root's interval after `level` midpoint splits: root_lo +
// index * (root width) / 2^level, 0 <= index <= 2^level, in lowest terms
// (index odd, or level 0), so that one point has one address whichever
// cell's quad-tree reached it. Its double value is a function of the
// address alone: every bound and quad-tree position is made by the same
// midpoints (Cell5D::split, tile_bound) from the root's bounds.
struct DyadicPoint {
    std::uint32_t level = 0;
    std::uint64_t index = 0;
    friend constexpr bool operator==(DyadicPoint, DyadicPoint) = default;
};
// (level, index) in lowest terms.
[[nodiscard]] DyadicPoint dyadic_point(std::uint32_t level, std::uint64_t index);

// The integer twins of a sample spec's coordinates, so that a cache keys
// samples without floating point (DESIGN.md, Conventions: dyadic bounds let
// samples be found again).
struct PointSampleAddress {
    std::array<DyadicPoint, 3> origin{};
    DyadicInterval u, v;  // the direction rectangle: the cell's
};
struct AreaSampleAddress {
    std::array<DyadicInterval, 3> box{};  // the cell's origin box
    DyadicPoint u, v;                     // the direction, after the parallel inset
};

// Where samples come from ---------------------------------------------------------------

// One place every sample request goes through, so that a cache can sit
// behind it (paper 3.2.3). Implementations must return what a render of the
// spec with the render set would (see the header comment). The address is
// the spec's coordinates in integers; a spec's floats follow from it.
class SampleSource {
public:
    virtual ~SampleSource() = default;
    [[nodiscard]] virtual std::shared_ptr<const PointSample> point(
        const PointSampleSpec& spec, const PointSampleAddress& address) = 0;
    [[nodiscard]] virtual std::shared_ptr<const AreaSample> area(
        const AreaSampleSpec& spec, const AreaSampleAddress& address) = 0;
};

// Renders every request with one renderer and one item set; not shared
// between threads (one per task).
class RenderingSampleSource final : public SampleSource {
public:
    RenderingSampleSource(raster::Renderer& renderer, const raster::ItemSet& items)
        : renderer_(renderer), items_(items) {}
    [[nodiscard]] std::shared_ptr<const PointSample> point(const PointSampleSpec& spec,
                                                           const PointSampleAddress&) override;
    [[nodiscard]] std::shared_ptr<const AreaSample> area(const AreaSampleSpec& spec,
                                                         const AreaSampleAddress&) override;

private:
    raster::Renderer& renderer_;
    const raster::ItemSet& items_;
    raster::ItemBuffer scratch_;
};

// Candidate sets ----------------------------------------------------------------------------

struct CandidateStats {
    std::size_t point_samples_taken = 0;  // requested from the source
    std::size_t area_samples_taken = 0;
    std::size_t point_samples_reused = 0;  // inherited from the parent
    std::size_t area_samples_reused = 0;
    std::size_t restriction_refusals = 0;  // inherited samples the child's bounds cut off tiles
    int max_sample_depth = 0;              // the deepest quad-tree level reached
    double seconds = 0.0;                  // wall time of the call (varies between runs)
};

// A ray of the cell whose first hit, among the render set, a sample saw to
// be `id`: the pixel ray of the first sample (in CellSamples order) and the
// first pixel of it that saw the id.
struct Witness {
    std::uint32_t id = kNoItem;
    Ray ray;
    // Which sample saw it (samples.areas[sample] when area, else
    // samples.points[sample]) and the pixel, in its window's coordinates.
    bool area = false;
    std::uint32_t sample = 0;
    std::int32_t i = 0, j = 0;
};

struct CandidateSet {
    std::vector<std::uint32_t> ids;  // ascending
    std::size_t box_overlaps = 0;    // how many of ids overlap the cell's origin box
    // One per candidate that does not overlap the box, ids ascending.
    std::vector<Witness> witnesses;
    CellSamples samples;
    CandidateStats stats;
};

// Paper 3.3: the triangles of `render_set` (ids ascending: the parent's
// candidates, or every triangle at a root) that overlap the cell's origin
// box, united with everything the samples of its exit sides see, rendering
// `render_set` only. `root_lo`, `root_hi` are the scene's root box (the
// samples' planes depend on it). Samples come from `inherited` where one
// sits where the quad-trees ask, else from `source`. Safe to call from many
// threads at once, each with its own source.
[[nodiscard]] CandidateSet candidate_set(const scene::Scene& scene, const Cell5D& cell,
                                         std::span<const std::uint32_t> render_set,
                                         const InheritedSamples& inherited,
                                         const SamplingConfig& config, SampleSource& source,
                                         const glm::dvec3& root_lo, const glm::dvec3& root_hi);

// The same, rendering through `renderer` (builds the render set's ItemSet).
[[nodiscard]] CandidateSet candidate_set(const scene::Scene& scene, const Cell5D& cell,
                                         std::span<const std::uint32_t> render_set,
                                         const InheritedSamples& inherited,
                                         const SamplingConfig& config, raster::Renderer& renderer,
                                         const glm::dvec3& root_lo, const glm::dvec3& root_hi);

// The error of a quad (the exact formula is in sampling.cpp): 0 when its
// corners saw the same items, up to 1. Each corner is its list of
// (id, pixels), ids ascending, and its weight per pixel.
struct CornerItems {
    std::span<const raster::ItemCount> items;
    double weight_per_pixel = 1.0;
};
[[nodiscard]] double quad_error(std::span<const CornerItems, 4> corners);

}  // namespace rc5d::visibility
