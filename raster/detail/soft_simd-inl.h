// The vector types the SoftRenderer kernels share, and the size rule that
// both the front end and the drawing keep to.
//
// Per instruction set: included by soft_kernels.cpp, which Highway's
// foreach_target compiles once for each.
#if defined(RC5D_RASTER_DETAIL_SOFT_SIMD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef RC5D_RASTER_DETAIL_SOFT_SIMD_INL_H_
#undef RC5D_RASTER_DETAIL_SOFT_SIMD_INL_H_
#else
#define RC5D_RASTER_DETAIL_SOFT_SIMD_INL_H_
#endif

#include <hwy/highway.h>

#include "raster/detail/soft_common.h"

HWY_BEFORE_NAMESPACE();
namespace rc5d::raster::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;
using MI = hn::Mask<DI>;

// Boxes larger than this many pixels are drawn block by block.
constexpr int kBlockedArea = 2 * Framebuffer::kBlock * Framebuffer::kBlock;

}  // namespace HWY_NAMESPACE
}  // namespace rc5d::raster::detail
HWY_AFTER_NAMESPACE();

#endif  // RC5D_RASTER_DETAIL_SOFT_SIMD_INL_H_
