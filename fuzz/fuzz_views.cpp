// libFuzzer target for the views loader: any bytes either load as
// viewpoints that the camera accepts or are refused with rc5d::Error
// (kBadInput); nothing else may happen.
//   cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_views
//   build/fuzz/fuzz/fuzz_views -max_total_time=300 fuzz/corpus/views
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/check.h"
#include "common/error.h"
#include "scene/camera.h"
#include "scene/views.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        for (const rc5d::scene::Viewpoint& view : rc5d::scene::parse_views(bytes, "fuzz.views")) {
            // Every view loaded is one the checks pass and a camera can take.
            RC5D_CHECK(rc5d::scene::viewpoint_problem(view).empty());
            const rc5d::scene::PinholeCamera camera(view, 8, 6);
            (void)camera.ray(3, 2);
        }
    } catch (const rc5d::Error& e) {
        RC5D_CHECK(e.kind() == rc5d::ErrorKind::kBadInput);
    }
    return 0;
}
