#include "visibility/sampling.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "common/check.h"
#include "common/error.h"
#include "common/flat_map.h"
#include "visibility/box_overlap.h"

namespace rc5d::visibility {

namespace {

// Area-samples never sample directions parallel to their side (DESIGN.md,
// Samples). Where a side across the u (or v) axis meets the cell's
// rectangle at u = 0, the quad-tree still has a corner there; it samples
// u = ±kParallelInset instead (a fixed direction, about 0.014 degrees off
// the side, so that a parent's and a child's corners there coincide and are
// inherited), or half the way to the range's other end when the range is
// narrower than that.
constexpr double kParallelInset = 0x1p-12;

bool is_power_of_two(int n) { return n > 0 && std::has_single_bit(unsigned(n)); }

[[noreturn]] void bad_field(const char* field, const std::string& problem) {
    throw_bad_input("sampling config", std::string(field) + " " + problem);
}

double side_plane(const glm::dvec3& lo, const glm::dvec3& hi, BoxSide side) {
    return side.high ? hi[side.axis] : lo[side.axis];
}

bool has_side(const Cell5D::ExitSides& sides, BoxSide side) {
    return std::find(sides.begin(), sides.end(), side) != sides.end();
}

// The directions of the cell's rectangle that leave the box through `side`
// (the closed range; u = 0 on a side across u is parallel to it).
struct DirectionRange {
    double u0, u1, v0, v1;
};
DirectionRange directions_through(const Cell5D& cell, BoxSide side) {
    DirectionRange r{cell.u0, cell.u1, cell.v0, cell.v1};
    if (side.axis == cell.face.u_axis()) {
        if (side.high) {
            r.u0 = std::max(r.u0, 0.0);
        } else {
            r.u1 = std::min(r.u1, 0.0);
        }
    } else if (side.axis == cell.face.v_axis()) {
        if (side.high) {
            r.v0 = std::max(r.v0, 0.0);
        } else {
            r.v1 = std::min(r.v1, 0.0);
        }
    }
    return r;
}

// A direction coordinate that is 0 on a side across its axis, moved inside.
double off_parallel(double x, double lo, double hi, bool high) {
    if (x != 0.0) return x;
    return high ? std::min(kParallelInset, hi * 0.5) : -std::min(kParallelInset, -lo * 0.5);
}

// The addresses of the above: positions, the clamp and the inset in integers.

// Position k of 2^depth equal steps over `d` (tile_bound's point).
DyadicPoint dyadic_position(DyadicInterval d, int depth, int k) {
    return dyadic_point(d.level + std::uint32_t(depth), (d.index << depth) + std::uint64_t(k));
}

// directions_through's clamp of one direction coordinate: only a root's
// [-1, 1] straddles 0 (every other dyadic interval has 0 outside or at an
// end), and the clamp keeps its half [0, 1] or [-1, 0].
DyadicInterval dyadic_through(DyadicInterval d, bool across, bool high) {
    if (across && d.level == 0) return {1, high ? 1u : 0u};
    return d;
}

// off_parallel's inset: 0 on a side across the coordinate (0 is (1, 1) in
// [-1, 1]) lies at the lower (high side) or upper end of a range [0, 2^(1-L)]
// or [-2^(1-L), 0] of level L, and moves to ±min(2^-12, 2^-L) = ±2^-m,
// m = max(12, L), whose address in [-1, 1] is (m + 1, 2^m ± 1).
static_assert(kParallelInset == 0x1p-12);
DyadicPoint dyadic_off_parallel(DyadicPoint x, DyadicInterval range, bool high) {
    if (x != DyadicPoint{1, 1}) return x;
    const std::uint32_t m = std::max(12u, range.level);
    return {m + 1, high ? (std::uint64_t{1} << m) + 1 : (std::uint64_t{1} << m) - 1};
}

// The quad-tree over one surface ------------------------------------------------------

template <typename Sample>
struct Corner {
    std::shared_ptr<const Sample> sample;
    std::span<const raster::ItemCount> items;  // the sample's, which it keeps alive
};

// Paper 3.3.1: the four corners first, then a quad splits while its corners
// disagree by more than the threshold and the depth allows. `make(i, j)`
// gives the sample at integer position (i, j), 0 <= i, j <= 2^depth.
template <typename Sample, typename Make>
class QuadTree {
public:
    QuadTree(int depth, double threshold, Make make)
        : depth_(depth), threshold_(threshold), make_(std::move(make)) {}

    void run() { refine(0, 0, 1 << depth_, 0); }
    // The corners sampled, by (i, j) ascending; once, after run().
    struct Sampled {
        int i, j;
        Corner<Sample> corner;
    };
    [[nodiscard]] std::vector<Sampled> take_corners() {
        std::vector<std::pair<std::uint64_t, Corner<Sample>>> items = corners_.take_items();
        std::sort(items.begin(), items.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        std::vector<Sampled> out;
        out.reserve(items.size());
        for (auto& [key, c] : items) {
            out.push_back({int(key >> 32), int(key & 0xFFFFFFFFu), std::move(c)});
        }
        return out;
    }
    [[nodiscard]] int max_level() const { return max_level_; }

private:
    // (i, j) as one key whose order is (i, j)'s (both non-negative).
    static std::uint64_t key(int i, int j) {
        return std::uint64_t(std::uint32_t(i)) << 32 | std::uint32_t(j);
    }
    // The index of the corner at (i, j), sampled at the first request.
    std::size_t at(int i, int j) {
        const std::uint64_t k = key(i, j);
        if (const std::size_t index = corners_.index_of(k); index != corners_.npos) return index;
        Corner<Sample> c;
        c.sample = make_(i, j);
        c.items = c.sample->items();
        return corners_.emplace(k, std::move(c)).first;
    }

    void refine(int i0, int j0, int size, int level) {
        max_level_ = std::max(max_level_, level);
        // Indices, not references: a corner sampled here may grow the table.
        const std::array<std::size_t, 4> c = {at(i0, j0), at(i0 + size, j0), at(i0, j0 + size),
                                              at(i0 + size, j0 + size)};
        if (size == 1) return;
        std::array<CornerItems, 4> items;
        for (std::size_t k = 0; k < 4; ++k) {
            const Corner<Sample>& corner = corners_.value(c[k]);
            items[k] = {corner.items, corner.sample->weight_per_pixel()};
        }
        if (quad_error(items) <= threshold_) return;
        const int half = size / 2;
        refine(i0, j0, half, level + 1);
        refine(i0 + half, j0, half, level + 1);
        refine(i0, j0 + half, half, level + 1);
        refine(i0 + half, j0 + half, half, level + 1);
    }

    int depth_;
    double threshold_;
    Make make_;
    FlatMap<std::uint64_t, Corner<Sample>> corners_;
    int max_level_ = 0;
};

template <typename Sample, typename Make>
QuadTree<Sample, Make> make_quad_tree(int depth, double threshold, Make make) {
    return QuadTree<Sample, Make>(depth, threshold, std::move(make));
}

// Where the cell's samples come from: the inherited ones where they sit
// where the quad-trees ask, else the source; point-samples shared by two
// sides (an origin on the box's edge) are taken once.
class CellSampler {
public:
    CellSampler(const Cell5D& cell, const InheritedSamples& inherited, const SamplingConfig& config,
                SampleSource& source, const glm::dvec3& root_lo, const glm::dvec3& root_hi,
                CandidateStats& stats)
        : cell_(cell),
          config_(config),
          source_(source),
          root_lo_(root_lo),
          root_hi_(root_hi),
          stats_(stats),
          resolution_(config.resolution_at(cell_depth(cell))) {
        for (const auto& p : inherited.points) {
            if (p->u0() == cell.u0 && p->u1() == cell.u1 && p->v0() == cell.v0 &&
                p->v1() == cell.v1 && p->view().face == cell.face) {
                inherited_points_.emplace(point_key(p->view().origin), p);
            }
        }
        for (const auto& a : inherited.areas) {
            const BoxSide s = a->side();
            const int p = (s.axis + 1) % 3, q = (s.axis + 2) % 3;
            const auto ub = a->grid().u_bounds(), vb = a->grid().v_bounds();
            const double plane = side_plane(a->view().box_lo, a->view().box_hi, s);
            if (a->view().face == cell.face && plane == side_plane(cell.lo, cell.hi, s) &&
                ub.front() == cell.lo[p] && ub.back() == cell.hi[p] && vb.front() == cell.lo[q] &&
                vb.back() == cell.hi[q]) {
                inherited_areas_.emplace(area_key(s, a->view().u, a->view().v), a);
            }
        }
    }

    std::shared_ptr<const PointSample> point(BoxSide side, int depth, int i, int j) {
        const int n = side.axis, p = (n + 1) % 3, q = (n + 2) % 3;
        PointSampleSpec spec;
        spec.origin[n] = side_plane(cell_.lo, cell_.hi, side);
        spec.origin[p] = tile_bound(cell_.lo[p], cell_.hi[p], i, 1 << depth);
        spec.origin[q] = tile_bound(cell_.lo[q], cell_.hi[q], j, 1 << depth);
        const CoordKey k = point_key(spec.origin);
        if (const auto* taken = taken_points_.find(k)) return *taken;
        PointSampleAddress address;
        address.origin[std::size_t(n)] =
            side.high ? dyadic_point(cell_.address[n].level, cell_.address[n].index + 1)
                      : dyadic_point(cell_.address[n].level, cell_.address[n].index);
        address.origin[std::size_t(p)] = dyadic_position(cell_.address[p], depth, i);
        address.origin[std::size_t(q)] = dyadic_position(cell_.address[q], depth, j);
        address.u = cell_.address[int(Dim::kU)];
        address.v = cell_.address[int(Dim::kV)];
        std::shared_ptr<const PointSample> sample;
        if (const auto* inherited = inherited_points_.find(k)) {
            sample = *inherited;
            ++stats_.point_samples_reused;
        } else {
            spec.face = cell_.face;
            spec.u0 = cell_.u0;
            spec.u1 = cell_.u1;
            spec.v0 = cell_.v0;
            spec.v1 = cell_.v1;
            spec.root_lo = root_lo_;
            spec.root_hi = root_hi_;
            spec.width = spec.height = resolution_;
            spec.tiles_u = spec.tiles_v = config_.tiles;
            sample = source_.point(spec, address);
            ++stats_.point_samples_taken;
        }
        taken_points_.emplace(k, sample);
        return sample;
    }

    std::shared_ptr<const AreaSample> area(BoxSide side, int depth, int i, int j) {
        const DirectionRange r = directions_through(cell_, side);
        double u = tile_bound(r.u0, r.u1, i, 1 << depth);
        double v = tile_bound(r.v0, r.v1, j, 1 << depth);
        const bool across_u = side.axis == cell_.face.u_axis();
        const bool across_v = side.axis == cell_.face.v_axis();
        if (across_u) u = off_parallel(u, r.u0, r.u1, side.high);
        if (across_v) v = off_parallel(v, r.v0, r.v1, side.high);
        if (const auto* inherited = inherited_areas_.find(area_key(side, u, v))) {
            ++stats_.area_samples_reused;
            return *inherited;
        }
        AreaSampleSpec spec;
        spec.box_lo = cell_.lo;
        spec.box_hi = cell_.hi;
        spec.side = side;
        spec.face = cell_.face;
        spec.u = u;
        spec.v = v;
        spec.root_lo = root_lo_;
        spec.root_hi = root_hi_;
        spec.width = spec.height = resolution_;
        spec.tiles_x = spec.tiles_y = config_.tiles;
        AreaSampleAddress address;
        for (int k = 0; k < 3; ++k) address.box[std::size_t(k)] = cell_.address[k];
        const DyadicInterval du = dyadic_through(cell_.address[int(Dim::kU)], across_u, side.high);
        const DyadicInterval dv = dyadic_through(cell_.address[int(Dim::kV)], across_v, side.high);
        address.u = dyadic_position(du, depth, i);
        address.v = dyadic_position(dv, depth, j);
        if (across_u) address.u = dyadic_off_parallel(address.u, du, side.high);
        if (across_v) address.v = dyadic_off_parallel(address.v, dv, side.high);
        ++stats_.area_samples_taken;
        return source_.area(spec, address);
    }

private:
    // Keys compare the coordinates exactly, as ==: their bits, with -0 as 0.
    using CoordKey = std::array<std::uint64_t, 3>;
    static std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x + 0.0); }
    static CoordKey point_key(const glm::dvec3& origin) {
        return {bits(origin.x), bits(origin.y), bits(origin.z)};
    }
    static CoordKey area_key(BoxSide side, double u, double v) {
        return {std::uint64_t(side.axis) << 1 | std::uint64_t(side.high), bits(u), bits(v)};
    }

    const Cell5D& cell_;
    const SamplingConfig& config_;
    SampleSource& source_;
    glm::dvec3 root_lo_, root_hi_;
    CandidateStats& stats_;
    int resolution_;
    FlatMap<CoordKey, std::shared_ptr<const PointSample>> inherited_points_, taken_points_;
    FlatMap<CoordKey, std::shared_ptr<const AreaSample>> inherited_areas_;
};

// The triangles of the render set that overlap the cell's origin box.
std::vector<std::uint32_t> box_overlaps(const scene::Scene& scene, const Cell5D& cell,
                                        std::span<const std::uint32_t> render_set) {
    std::vector<std::uint32_t> ids;
    for (const std::uint32_t id : render_set) {
        const auto v = scene.vertices(id);
        if (triangle_overlaps_box(v[0], v[1], v[2], cell.lo, cell.hi)) ids.push_back(id);
    }
    return ids;
}

// The first witness of every item the samples saw that does not overlap the
// box: samples in CellSamples order, a sample's tiles row-major, a tile's
// entries in order, so the first entry met for an id is its witness.
// `state` holds, per triangle id, kInBox, kSeen or kUnseen (every id this
// cell's samples can show is below its size); a lookup per entry instead of
// a list of every entry sorted afterwards: a cell's samples hold hundreds of
// thousands of entries for about a thousand distinct ids.
enum : std::uint8_t { kUnseen = 0, kInBox = 1, kSeen = 2 };
template <typename Sample>
void collect_witnesses(const Sample& sample, bool area, std::uint32_t index,
                       std::vector<std::uint8_t>& state, std::vector<Witness>& out) {
    const TileGrid& grid = sample.grid();
    for (int ty = 0; ty < grid.window().rows; ++ty) {
        for (int tx = 0; tx < grid.window().columns; ++tx) {
            for (const SampleEntry& e : grid.tile(tx, ty)) {
                RC5D_DCHECK_LT(e.id, state.size());
                if (state[e.id] != kUnseen) continue;
                state[e.id] = kSeen;
                out.push_back(Witness{e.id, sample.pixel_ray(e.i, e.j), area, index, e.i, e.j});
            }
        }
    }
}

}  // namespace

// Addresses ---------------------------------------------------------------------

DyadicPoint dyadic_point(std::uint32_t level, std::uint64_t index) {
    while (level > 0 && index % 2 == 0) {
        index /= 2;
        --level;
    }
    return {level, index};
}

// Configuration -----------------------------------------------------------------

void SamplingConfig::validate() const {
    if (sample_depth < 0 || sample_depth > 10) bad_field("sample_depth", "must be 0..10");
    if (min_sample_depth < 0 || min_sample_depth > sample_depth) {
        bad_field("min_sample_depth", "must be 0..sample_depth");
    }
    if (sample_depth_fall < 1) bad_field("sample_depth_fall", "must be at least 1");
    if (!is_power_of_two(tiles) || tiles > 64) bad_field("tiles", "must be a power of two, 1..64");
    if (!is_power_of_two(resolution) || resolution < tiles ||
        resolution > raster::kMaxViewportSize) {
        bad_field("resolution", "must be a power of two from tiles to 4096");
    }
    if (!is_power_of_two(min_resolution) || min_resolution < tiles || min_resolution > resolution) {
        bad_field("min_resolution", "must be a power of two from tiles to resolution");
    }
    if (resolution_fall < 1) bad_field("resolution_fall", "must be at least 1");
    if (!(error_threshold >= 0.0 && error_threshold <= 1.0)) {
        bad_field("error_threshold", "must be in [0, 1]");
    }
    if (point_depth < 0) bad_field("point_depth", "must be at least 0");
    if (minor_depth_drop < 0) bad_field("minor_depth_drop", "must be at least 0");
}

int SamplingConfig::sample_depth_at(int cell_depth) const {
    return std::max(min_sample_depth, sample_depth - cell_depth / sample_depth_fall);
}

int SamplingConfig::point_depth_at(int cell_depth) const {
    const int s = sample_depth_at(cell_depth);
    return cell_depth >= point_depth ? s : std::max(0, s - minor_depth_drop);
}

int SamplingConfig::area_depth_at(int cell_depth) const {
    const int s = sample_depth_at(cell_depth);
    return cell_depth < point_depth ? s : std::max(0, s - minor_depth_drop);
}

int SamplingConfig::resolution_at(int cell_depth) const {
    const int halvings = std::min(cell_depth / resolution_fall, 30);
    return std::max(min_resolution, resolution >> halvings);
}

int cell_depth(const Cell5D& cell) {
    int depth = 0;
    for (const DyadicInterval& d : cell.address) depth += int(d.level);
    return depth;
}

// Inheritance ---------------------------------------------------------------------------

InheritedSamples inherit(const CellSamples& parent, const Cell5D& child) {
    InheritedSamples out;
    const Cell5D::ExitSides sides = child.exit_sides();
    // An origin on the box's edge is held once per side; keep it once.
    FlatMap<std::uint64_t, bool> kept;  // by address
    const auto address = [](const HeldPointSample& h) {
        return std::uint64_t(reinterpret_cast<std::uintptr_t>(h.sample.get()));
    };
    for (const HeldPointSample& held : parent.points) {
        if (kept.find(address(held)) != nullptr) continue;
        const PointSample& s = *held.sample;
        const BoxSide side = held.key.side;
        const int n = side.axis, p = (n + 1) % 3, q = (n + 2) % 3;
        const glm::dvec3& o = s.view().origin;
        // 3.3.1: a spatial split keeps the origins on the child's sides.
        if (!has_side(sides, side) || o[n] != side_plane(child.lo, child.hi, side) ||
            o[p] < child.lo[p] || o[p] > child.hi[p] || o[q] < child.lo[q] || o[q] > child.hi[q]) {
            continue;
        }
        kept.emplace(address(held), true);
        if (s.u0() == child.u0 && s.u1() == child.u1 && s.v0() == child.v0 && s.v1() == child.v1) {
            out.points.push_back(held.sample);
        } else if (auto r =
                       s.restricted(child.u0, child.u1, child.v0, child.v1, &out.restriction)) {
            out.points.push_back(std::make_shared<const PointSample>(std::move(*r)));
        } else {
            ++out.angular_refusals;
        }
    }
    for (const HeldAreaSample& held : parent.areas) {
        const AreaSample& s = *held.sample;
        const BoxSide side = s.side();
        const double u = s.view().u, v = s.view().v;
        // 3.3.2: an angular split keeps the directions inside the child's
        // rectangle.
        if (!has_side(sides, side) || u < child.u0 || u > child.u1 || v < child.v0 ||
            v > child.v1 ||
            side_plane(s.view().box_lo, s.view().box_hi, side) !=
                side_plane(child.lo, child.hi, side)) {
            continue;
        }
        const int p = (side.axis + 1) % 3, q = (side.axis + 2) % 3;
        const auto ub = s.grid().u_bounds(), vb = s.grid().v_bounds();
        if (ub.front() == child.lo[p] && ub.back() == child.hi[p] && vb.front() == child.lo[q] &&
            vb.back() == child.hi[q]) {
            out.areas.push_back(held.sample);
        } else if (auto r = s.restricted(child.lo, child.hi, &out.restriction)) {
            out.areas.push_back(std::make_shared<const AreaSample>(std::move(*r)));
        } else {
            ++out.spatial_refusals;
        }
    }
    return out;
}

// Sources -------------------------------------------------------------------------------

std::shared_ptr<const PointSample> RenderingSampleSource::point(const PointSampleSpec& spec,
                                                                const PointSampleAddress&) {
    return std::make_shared<const PointSample>(
        PointSample::render(renderer_, items_, spec, scratch_));
}

std::shared_ptr<const AreaSample> RenderingSampleSource::area(const AreaSampleSpec& spec,
                                                              const AreaSampleAddress&) {
    return std::make_shared<const AreaSample>(
        AreaSample::render(renderer_, items_, spec, scratch_));
}

// The error measure ---------------------------------------------------------------------

// Nirenstein et al. 2001 with the paper's weights (footnote 2, 3.3.2):
//
//     Err = 1 - min_{i=1..4} w_i(s_1 ∩ s_2 ∩ s_3 ∩ s_4) / w_i(s_i)
//     w_i(X) = weight_per_pixel(s_i) * sum_{x in X} pixels_i(x)
//
// where s_i is the set of items corner sample i saw and pixels_i(x) the
// number of its pixels that show x; a corner that saw nothing counts
// w_i(∩) / w_i(s_i) as 1 (it agrees with any quad whose others saw nothing
// too, and then ∩ is empty for them: Err = 1 when only some saw something).
// Within one ratio the weight cancels; it is kept so that the measure reads
// as the paper's and stays right should corners of different weights ever be
// pooled.
double quad_error(std::span<const CornerItems, 4> corners) {
    // The intersection: ids every corner saw (lists ascending), the
    // smallest list first, so that it starts (and stays) short.
    std::size_t smallest = 0;
    for (std::size_t k = 1; k < 4; ++k) {
        if (corners[k].items.size() < corners[smallest].items.size()) smallest = k;
    }
    std::vector<std::uint32_t> common;
    common.reserve(corners[smallest].items.size());
    for (const raster::ItemCount& c : corners[smallest].items) common.push_back(c.id);
    for (std::size_t k = 0; k < 4 && !common.empty(); ++k) {
        if (k == smallest) continue;
        std::size_t kept = 0;
        auto it = corners[k].items.begin();
        for (const std::uint32_t id : common) {
            while (it != corners[k].items.end() && it->id < id) ++it;
            if (it != corners[k].items.end() && it->id == id) common[kept++] = id;
        }
        common.resize(kept);
    }
    double least = 1.0;
    for (const CornerItems& c : corners) {
        double all = 0.0, shared = 0.0;
        // Both ascending: one walk finds which of c's items are common.
        auto in = common.begin();
        for (const raster::ItemCount& item : c.items) {
            all += double(item.pixels);
            while (in != common.end() && *in < item.id) ++in;
            if (in != common.end() && *in == item.id) shared += double(item.pixels);
        }
        if (all == 0.0) continue;
        least = std::min(least, (c.weight_per_pixel * shared) / (c.weight_per_pixel * all));
    }
    return 1.0 - least;
}

// Candidate sets ---------------------------------------------------------------------------

CandidateSet candidate_set(const scene::Scene& scene, const Cell5D& cell,
                           std::span<const std::uint32_t> render_set,
                           const InheritedSamples& inherited, const SamplingConfig& config,
                           SampleSource& source, const glm::dvec3& root_lo,
                           const glm::dvec3& root_hi) {
    const auto start = std::chrono::steady_clock::now();
    config.validate();
    RC5D_CHECK(std::is_sorted(render_set.begin(), render_set.end()));
    CandidateSet out;
    out.stats.restriction_refusals = inherited.restriction.refused;
    const std::vector<std::uint32_t> in_box = box_overlaps(scene, cell, render_set);
    out.box_overlaps = in_box.size();

    // 3.3.2: the mix of kinds and their depths by cell depth.
    const int depth = cell_depth(cell);
    const int point_depth = config.point_depth_at(depth);
    const int area_depth = config.area_depth_at(depth);
    CellSampler sampler(cell, inherited, config, source, root_lo, root_hi, out.stats);
    for (const BoxSide side : cell.exit_sides()) {
        auto points = make_quad_tree<PointSample>(
            point_depth, config.error_threshold,
            [&, side](int i, int j) { return sampler.point(side, point_depth, i, j); });
        points.run();
        for (auto& c : points.take_corners()) {
            out.samples.points.push_back(
                {std::move(c.corner.sample), {side, point_depth, c.i, c.j}});
        }
        auto areas = make_quad_tree<AreaSample>(
            area_depth, config.error_threshold,
            [&, side](int i, int j) { return sampler.area(side, area_depth, i, j); });
        areas.run();
        for (auto& c : areas.take_corners()) {
            out.samples.areas.push_back({std::move(c.corner.sample), {side, area_depth, c.i, c.j}});
        }
        out.stats.max_sample_depth =
            std::max({out.stats.max_sample_depth, points.max_level(), areas.max_level()});
    }

    // The union, each seen item with its first witness.
    std::vector<std::uint8_t> state(scene.triangle_count(), kUnseen);
    for (const std::uint32_t id : in_box) state[id] = kInBox;
    for (std::size_t k = 0; k < out.samples.points.size(); ++k) {
        collect_witnesses(*out.samples.points[k].sample, false, std::uint32_t(k), state,
                          out.witnesses);
    }
    for (std::size_t k = 0; k < out.samples.areas.size(); ++k) {
        collect_witnesses(*out.samples.areas[k].sample, true, std::uint32_t(k), state,
                          out.witnesses);
    }
    std::sort(out.witnesses.begin(), out.witnesses.end(),
              [](const Witness& a, const Witness& b) { return a.id < b.id; });
    out.ids.reserve(in_box.size() + out.witnesses.size());
    std::vector<std::uint32_t> seen_ids;
    seen_ids.reserve(out.witnesses.size());
    for (const Witness& w : out.witnesses) seen_ids.push_back(w.id);
    std::merge(in_box.begin(), in_box.end(), seen_ids.begin(), seen_ids.end(),
               std::back_inserter(out.ids));
    out.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

CandidateSet candidate_set(const scene::Scene& scene, const Cell5D& cell,
                           std::span<const std::uint32_t> render_set,
                           const InheritedSamples& inherited, const SamplingConfig& config,
                           raster::Renderer& renderer, const glm::dvec3& root_lo,
                           const glm::dvec3& root_hi) {
    const raster::ItemSet items(scene, render_set);
    RenderingSampleSource source(renderer, items);
    return candidate_set(scene, cell, render_set, inherited, config, source, root_lo, root_hi);
}

}  // namespace rc5d::visibility
