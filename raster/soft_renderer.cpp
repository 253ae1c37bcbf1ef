#include "raster/soft_renderer.h"

#include "raster/detail/soft_common.h"
#include "raster/detail/soft_kernels.h"

namespace rc5d::raster {

struct SoftRenderer::Scratch {
    detail::Framebuffer framebuffer;
    detail::FrontEndScratch front_end;
};

SoftRenderer::SoftRenderer(const SoftConfig& config)
    : config_(config), scratch_(std::make_unique<Scratch>()) {}

SoftRenderer::~SoftRenderer() = default;

void SoftRenderer::render(const ItemSet& items, const View& view, ItemBuffer& out) {
    const detail::ViewConstants constants(view);
    scratch_->framebuffer.take_ids_from(out);
    scratch_->framebuffer.reset(view.width, view.height);
    scratch_->front_end.stats = SoftStats{.triangles = items.size()};
    if (config_.simd) {
        detail::render_dispatch(items, constants, scratch_->framebuffer, scratch_->front_end);
        detail::resolve_dispatch(scratch_->framebuffer, out);
    } else {
        detail::render_reference(items, constants, scratch_->framebuffer);
        detail::resolve(scratch_->framebuffer, out);
    }
}

const SoftStats& SoftRenderer::last_stats() const { return scratch_->front_end.stats; }

std::vector<SoftRenderer::Target> SoftRenderer::simd_targets() {
    std::vector<Target> targets;
    for (const detail::SimdTarget& t : detail::compiled_targets())
        targets.push_back({t.bits, t.name});
    return targets;
}

void SoftRenderer::force_simd_target(std::int64_t bits) { detail::force_target(bits); }

}  // namespace rc5d::raster
