// Internal to the OpenGL backends: process-wide settings for Mesa, made once
// before its first context reads them.
#pragma once

namespace rc5d::raster::detail {

// Sets GALLIUM_DRIVER=llvmpipe (where Mesa falls back to software, llvmpipe
// rather than softpipe) and LP_NUM_THREADS=0 (llvmpipe renders in the
// calling thread, about 3x faster than 1 for small buffers), each unless the
// user set it; and raises glibc's mmap and trim thresholds (256 and
// 512 MiB), so that llvmpipe does not map and unmap its large per-frame
// buffers every time: freed memory then stays with the process.
void configure_mesa_once();

}  // namespace rc5d::raster::detail
