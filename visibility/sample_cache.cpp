#include "visibility/sample_cache.h"

#include <algorithm>
#include <type_traits>
#include <utility>

#include "common/check.h"
#include "common/flat_map.h"

namespace rc5d::visibility {

namespace {

// Key words ---------------------------------------------------------------------------------

std::uint64_t point_word(DyadicPoint p) {
    RC5D_CHECK_LE(p.level, 63u);
    RC5D_CHECK_LE(p.index, std::uint64_t{1} << p.level);
    return p.index << (63 - p.level);
}

std::uint64_t interval_word(DyadicInterval d) {
    RC5D_CHECK_LE(d.level, 62u);
    RC5D_CHECK_LT(d.index, std::uint64_t{1} << d.level);
    return (std::uint64_t{1} << d.level) | d.index;
}

std::uint64_t header_word(bool area, DirectionFace face, BoxSide side, int width, int height,
                          int tiles_u, int tiles_v) {
    RC5D_CHECK(width >= 1 && width <= 8192 && height >= 1 && height <= 8192);
    RC5D_CHECK(tiles_u >= 1 && tiles_u <= 128 && tiles_v >= 1 && tiles_v <= 128);
    return std::uint64_t(area) | std::uint64_t(face.face) << 1 |
           (area ? std::uint64_t(side.axis) << 4 | std::uint64_t(side.high) << 6 : 0) |
           std::uint64_t(width - 1) << 8 | std::uint64_t(height - 1) << 21 |
           std::uint64_t(tiles_u - 1) << 34 | std::uint64_t(tiles_v - 1) << 41;
}

// The spec a key stands for: a hit checks that the floats agree (they are a
// function of the key; a difference is a bug in the addresses).
bool same_spec(const PointSampleSpec& a, const PointSampleSpec& b) {
    return a.origin == b.origin && a.face == b.face && a.u0 == b.u0 && a.u1 == b.u1 &&
           a.v0 == b.v0 && a.v1 == b.v1 && a.root_lo == b.root_lo && a.root_hi == b.root_hi &&
           a.width == b.width && a.height == b.height && a.tiles_u == b.tiles_u &&
           a.tiles_v == b.tiles_v;
}
bool same_spec(const AreaSampleSpec& a, const AreaSampleSpec& b) {
    return a.box_lo == b.box_lo && a.box_hi == b.box_hi && a.side == b.side && a.face == b.face &&
           a.u == b.u && a.v == b.v && a.root_lo == b.root_lo && a.root_hi == b.root_hi &&
           a.width == b.width && a.height == b.height && a.tiles_x == b.tiles_x &&
           a.tiles_y == b.tiles_y;
}

// Cells, for telling hits within a branch from hits across branches.
struct CellId {
    DirectionFace face;
    std::array<DyadicInterval, kDims> address{};
};

bool is_ancestor_or_self(const CellId& a, const CellId& b) {
    if (a.face != b.face) return false;
    for (int k = 0; k < kDims; ++k) {
        const DyadicInterval x = a.address[std::size_t(k)], y = b.address[std::size_t(k)];
        if (x.level > y.level || (y.index >> (y.level - x.level)) != x.index) return false;
    }
    return true;
}

}  // namespace

SampleKey sample_key(const PointSampleSpec& spec, const PointSampleAddress& address) {
    SampleKey key;
    key.words[0] =
        header_word(false, spec.face, {}, spec.width, spec.height, spec.tiles_u, spec.tiles_v);
    for (int k = 0; k < 3; ++k)
        key.words[std::size_t(k) + 1] = point_word(address.origin[std::size_t(k)]);
    key.words[4] = interval_word(address.u);
    key.words[5] = interval_word(address.v);
    return key;
}

SampleKey sample_key(const AreaSampleSpec& spec, const AreaSampleAddress& address) {
    SampleKey key;
    key.words[0] = header_word(true, spec.face, spec.side, spec.width, spec.height, spec.tiles_x,
                               spec.tiles_y);
    for (int k = 0; k < 3; ++k)
        key.words[std::size_t(k) + 1] = interval_word(address.box[std::size_t(k)]);
    key.words[4] = point_word(address.u);
    key.words[5] = point_word(address.v);
    return key;
}

std::size_t SampleCache::KeyHash::operator()(const SampleKey& key) const {
    return std::size_t(hash_words(key.words.data(), key.words.size()));
}

// Entries -----------------------------------------------------------------------------------

struct SampleCache::Entry {
    SampleKey key;
    std::shared_ptr<const PointSample> point;  // one of point and area
    std::shared_ptr<const AreaSample> area;
    PointSampleSpec point_spec;
    AreaSampleSpec area_spec;
    std::shared_ptr<const std::vector<std::uint32_t>> render_set;  // R, ascending
    std::vector<std::uint32_t> visible;                            // V, ascending
    std::size_t bytes = 0;
    std::size_t refs = 0;  // pins and Holds
    std::vector<CellId> takers;

    [[nodiscard]] const void* sample() const {
        return point ? static_cast<const void*>(point.get()) : area.get();
    }
};

namespace {

CellId cell_id(const Cell5D& cell) { return {cell.face, cell.address}; }

}  // namespace

SampleCache::SampleCache(const glm::dvec3& root_lo, const glm::dvec3& root_hi,
                         const SampleCacheConfig& config)
    : root_lo_(root_lo), root_hi_(root_hi), config_(config) {}

SampleCache::~SampleCache() = default;

SampleCacheStats SampleCache::stats() const {
    const std::lock_guard lock(mutex_);
    return stats_;
}

void SampleCache::count_refusals(const InheritedSamples& inherited) {
    const std::lock_guard lock(mutex_);
    stats_.angular_refusals += inherited.angular_refusals;
    stats_.spatial_refusals += inherited.spatial_refusals;
}

SampleCache::Entry* SampleCache::find_serving(const SampleKey& key, Source& source,
                                              bool* key_held) {
    const auto it = entries_.find(key);
    if (it == entries_.end()) return nullptr;
    if (key_held != nullptr) *key_held = true;
    for (const std::unique_ptr<Entry>& e : it->second) {
        if (source.serves(*e)) return e.get();
    }
    return nullptr;
}

void SampleCache::insert(std::unique_ptr<Entry> entry) {
    stats_.bytes += entry->bytes;
    stats_.peak_bytes = std::max(stats_.peak_bytes, stats_.bytes);
    ++stats_.entries;
    by_sample_.emplace(entry->sample(), entry.get());
    entries_[entry->key].push_back(std::move(entry));
}

void SampleCache::unref(Entry* entry) {
    RC5D_CHECK_GT(entry->refs, 0u);
    if (--entry->refs != 0) return;
    stats_.bytes -= entry->bytes;
    --stats_.entries;
    by_sample_.erase(entry->sample());
    const auto it = entries_.find(entry->key);
    RC5D_CHECK(it != entries_.end());
    auto& list = it->second;
    list.erase(std::find_if(list.begin(), list.end(),
                            [&](const std::unique_ptr<Entry>& e) { return e.get() == entry; }));
    if (list.empty()) entries_.erase(it);
}

// Holds -------------------------------------------------------------------------------------

SampleCache::Hold::Hold(Hold&& other) noexcept
    : cache_(std::exchange(other.cache_, nullptr)), entries_(std::move(other.entries_)) {
    other.entries_.clear();
}

SampleCache::Hold& SampleCache::Hold::operator=(Hold&& other) noexcept {
    if (this != &other) {
        release();
        cache_ = std::exchange(other.cache_, nullptr);
        entries_ = std::move(other.entries_);
        other.entries_.clear();
    }
    return *this;
}

void SampleCache::Hold::release() {
    if (cache_ != nullptr && !entries_.empty()) {
        const std::lock_guard lock(cache_->mutex_);
        for (Entry* e : entries_) cache_->unref(e);
    }
    entries_.clear();
    cache_ = nullptr;
}

// Sources -----------------------------------------------------------------------------------

SampleCache::Source::Source(SampleCache& cache, const Cell5D& cell,
                            std::span<const std::uint32_t> render_set, const raster::ItemSet& items,
                            raster::Renderer& renderer)
    : cache_(cache), cell_(cell), render_set_(render_set), items_(items), renderer_(renderer) {
    RC5D_DCHECK(std::is_sorted(render_set.begin(), render_set.end()));
}

SampleCache::Source::~Source() { unpin_all(); }

void SampleCache::Source::unpin_all() {
    if (pins_.empty()) return;
    const std::lock_guard lock(cache_.mutex_);
    for (Entry* e : pins_) cache_.unref(e);
    pins_.clear();
}

// V ⊆ R' ⊆ R (the header comment).
bool SampleCache::Source::serves(const Entry& entry) {
    const std::vector<std::uint32_t>& r = *entry.render_set;
    if (render_set_.size() > r.size()) return false;
    for (const std::uint32_t id : entry.visible) {
        if (!std::binary_search(render_set_.begin(), render_set_.end(), id)) return false;
    }
    if (entry.render_set == own_set_) return true;
    for (const auto& [set, subset] : subset_) {
        if (set == entry.render_set) return subset;
    }
    const bool subset = std::includes(r.begin(), r.end(), render_set_.begin(), render_set_.end());
    subset_.emplace_back(entry.render_set, subset);
    return subset;
}

template <typename Sample, typename Spec>
std::shared_ptr<const Sample> SampleCache::Source::request(const Spec& spec, const SampleKey& key) {
    RC5D_CHECK(spec.root_lo == cache_.root_lo_ && spec.root_hi == cache_.root_hi_);
    const CellId me = cell_id(cell_);
    constexpr bool kPoint = std::is_same_v<Sample, PointSample>;
    const auto take = [&](Entry* e) -> std::shared_ptr<const Sample> {
        ++e->refs;
        pins_.push_back(e);
        e->takers.push_back(me);
        if constexpr (kPoint) {
            RC5D_CHECK(same_spec(spec, e->point_spec));
            return e->point;
        } else {
            RC5D_CHECK(same_spec(spec, e->area_spec));
            return e->area;
        }
    };
    bool key_held = false;
    if (cache_.config_.enabled) {
        const std::lock_guard lock(cache_.mutex_);
        ++cache_.stats_.requests;
        if (Entry* e = cache_.find_serving(key, *this, &key_held)) {
            const bool within =
                std::any_of(e->takers.begin(), e->takers.end(),
                            [&](const CellId& c) { return is_ancestor_or_self(c, me); });
            ++(within ? cache_.stats_.hits_within_branch : cache_.stats_.hits_across_branches);
            return take(e);
        }
    }
    auto sample = std::make_shared<const Sample>(Sample::render(renderer_, items_, spec, scratch_));
    if (!cache_.config_.enabled) {
        const std::lock_guard lock(cache_.mutex_);
        ++cache_.stats_.requests;
        ++cache_.stats_.renders;
        return sample;
    }
    if (!own_set_) {
        own_set_ = std::make_shared<const std::vector<std::uint32_t>>(render_set_.begin(),
                                                                      render_set_.end());
    }
    auto entry = std::make_unique<Entry>();
    entry->key = key;
    if constexpr (kPoint) {
        entry->point = sample;
        entry->point_spec = spec;
    } else {
        entry->area = sample;
        entry->area_spec = spec;
    }
    entry->render_set = own_set_;
    entry->visible.reserve(sample->items().size());
    for (const raster::ItemCount& c : sample->items()) entry->visible.push_back(c.id);
    entry->bytes = sample->bytes();

    const std::lock_guard lock(cache_.mutex_);
    ++cache_.stats_.renders;
    if (key_held) ++cache_.stats_.rule_misses;
    // Another cell may have rendered the same sample meanwhile: keep one.
    if (Entry* e = cache_.find_serving(key, *this, nullptr)) {
        ++cache_.stats_.duplicate_renders;
        return take(e);
    }
    Entry* e = entry.get();
    cache_.insert(std::move(entry));
    return take(e);
}

std::shared_ptr<const PointSample> SampleCache::Source::point(const PointSampleSpec& spec,
                                                              const PointSampleAddress& address) {
    return request<PointSample>(spec, sample_key(spec, address));
}

std::shared_ptr<const AreaSample> SampleCache::Source::area(const AreaSampleSpec& spec,
                                                            const AreaSampleAddress& address) {
    return request<AreaSample>(spec, sample_key(spec, address));
}

SampleCache::Hold SampleCache::Source::hold(const CellSamples& samples) {
    Hold hold;
    hold.cache_ = &cache_;
    std::vector<const void*> seen;
    seen.reserve(samples.points.size() + samples.areas.size());
    for (const HeldPointSample& h : samples.points) seen.push_back(h.sample.get());
    for (const HeldAreaSample& h : samples.areas) seen.push_back(h.sample.get());
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    const CellId me = cell_id(cell_);
    const std::lock_guard lock(cache_.mutex_);
    for (const void* s : seen) {
        const auto it = cache_.by_sample_.find(s);
        if (it == cache_.by_sample_.end()) continue;  // restricted, or not through the cache
        Entry* e = it->second;
        ++e->refs;
        e->takers.push_back(me);
        hold.entries_.push_back(e);
    }
    for (Entry* e : pins_) cache_.unref(e);
    pins_.clear();
    return hold;
}

SampleCache::CellResult SampleCache::candidate_set(const scene::Scene& scene, const Cell5D& cell,
                                                   std::span<const std::uint32_t> render_set,
                                                   const InheritedSamples& inherited,
                                                   const SamplingConfig& config,
                                                   raster::Renderer& renderer) {
    count_refusals(inherited);
    const raster::ItemSet items(scene, render_set);
    Source source(*this, cell, render_set, items, renderer);
    CellResult out;
    out.set = visibility::candidate_set(scene, cell, render_set, inherited, config, source,
                                        root_lo_, root_hi_);
    out.hold = source.hold(out.set.samples);
    return out;
}

}  // namespace rc5d::visibility
