// Embree 3 as the competitor in the benchmarks and in rc5d-cpu eval (header
// only, so that the eval library itself does not need Embree): a scene built once from our
// Scene (or a subset of its triangles), single rays and 16-ray packets.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <span>
#include <vector>

#include "common/ray.h"
#include "scene/scene.h"

namespace rc5d::eval {

class EmbreeScene {
public:
    // The triangles `ids` of `s` (all when empty), hits reported by their
    // ids in `s`. Degenerate triangles are left to Embree, which skips them.
    // `device` is Embree's device configuration: "threads=1" (the
    // benchmarks' single-thread builds) makes Embree limit TBB's
    // parallelism to one thread for the whole process while the device
    // lives (a tbb::global_control of its own); "" leaves it alone.
    explicit EmbreeScene(const scene::Scene& s, std::span<const std::uint32_t> ids = {},
                         const char* device = "threads=1") {
        if (ids.empty()) {
            all_.resize(s.triangle_count());
            for (std::uint32_t i = 0; i < s.triangle_count(); ++i) all_[i] = i;
            ids = all_;
        }
        ids_.assign(ids.begin(), ids.end());
        device_ = rtcNewDevice(device);
        scene_ = rtcNewScene(device_);
        RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vertices = static_cast<float*>(
            rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                    3 * sizeof(float), s.positions().size()));
        for (std::size_t i = 0; i < s.positions().size(); ++i) {
            vertices[3 * i] = s.positions()[i].x;
            vertices[3 * i + 1] = s.positions()[i].y;
            vertices[3 * i + 2] = s.positions()[i].z;
        }
        auto* indices = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), ids_.size()));
        for (std::size_t i = 0; i < ids_.size(); ++i) {
            for (int k = 0; k < 3; ++k)
                indices[3 * i + std::size_t(k)] = s.triangles()[ids_[i]][std::size_t(k)];
        }
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(scene_, geometry);
        rtcReleaseGeometry(geometry);
        rtcCommitScene(scene_);
    }
    ~EmbreeScene() {
        rtcReleaseScene(scene_);
        rtcReleaseDevice(device_);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    [[nodiscard]] RTCScene handle() const { return scene_; }

    // The id of the nearest triangle, kNoItem for a miss (rtcIntersect1).
    [[nodiscard]] std::uint32_t closest(const Ray& ray) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh;
        rh.ray.org_x = ray.org.x;
        rh.ray.org_y = ray.org.y;
        rh.ray.org_z = ray.org.z;
        rh.ray.dir_x = ray.dir.x;
        rh.ray.dir_y = ray.dir.y;
        rh.ray.dir_z = ray.dir.z;
        rh.ray.tnear = ray.tmin;
        rh.ray.tfar = ray.tmax;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &context, &rh);
        return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? kNoItem : ids_[rh.hit.primID];
    }

    // Up to 16 coherent rays at once (rtcIntersect16); ids written to `out`.
    void closest16(const Ray* rays, int count, std::uint32_t* out) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        for (int k = 0; k < 16; ++k) {
            const Ray& ray = rays[k < count ? k : 0];
            valid[k] = k < count ? -1 : 0;
            rh.ray.org_x[k] = ray.org.x;
            rh.ray.org_y[k] = ray.org.y;
            rh.ray.org_z[k] = ray.org.z;
            rh.ray.dir_x[k] = ray.dir.x;
            rh.ray.dir_y[k] = ray.dir.y;
            rh.ray.dir_z[k] = ray.dir.z;
            rh.ray.tnear[k] = ray.tmin;
            rh.ray.tfar[k] = ray.tmax;
            rh.ray.time[k] = 0.0f;
            rh.ray.mask[k] = 0xFFFFFFFFu;
            rh.ray.id[k] = unsigned(k);
            rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, scene_, &context, &rh);
        for (int k = 0; k < count; ++k) {
            out[k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? kNoItem : ids_[rh.hit.primID[k]];
        }
    }

private:
    std::vector<std::uint32_t> all_;
    std::vector<std::uint32_t> ids_;
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
};

}  // namespace rc5d::eval
