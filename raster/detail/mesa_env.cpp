#include "raster/detail/mesa_env.h"

#include <malloc.h>

#include <cstdlib>
#include <mutex>

namespace rc5d::raster::detail {

void configure_mesa_once() {
    static std::once_flag once;
    std::call_once(once, [] {
        ::setenv("GALLIUM_DRIVER", "llvmpipe", /*overwrite=*/0);
        ::setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
        ::mallopt(M_MMAP_THRESHOLD, 256 << 20);
        ::mallopt(M_TRIM_THRESHOLD, 512 << 20);
    });
}

}  // namespace rc5d::raster::detail
