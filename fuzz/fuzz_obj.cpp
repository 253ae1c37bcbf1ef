// libFuzzer target for the OBJ loader: any bytes either load as a scene or
// are refused with rc5d::Error (kBadInput); nothing else may happen (no
// crash, no other exception, no sanitizer report, no hang).
//   cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_obj
//   build/fuzz/fuzz/fuzz_obj -max_total_time=300 fuzz/corpus/obj
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/check.h"
#include "common/error.h"
#include "scene/obj.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try {
        const rc5d::scene::Scene scene = rc5d::scene::parse_obj(bytes, "fuzz.obj");
        // What loaded is a consistent scene.
        for (std::uint32_t id = 0; id < scene.triangle_count(); ++id) {
            for (const std::uint32_t index : scene.triangles()[id]) {
                RC5D_CHECK_LT(index, scene.positions().size());
            }
        }
    } catch (const rc5d::Error& e) {
        RC5D_CHECK(e.kind() == rc5d::ErrorKind::kBadInput);
    }
    return 0;
}
