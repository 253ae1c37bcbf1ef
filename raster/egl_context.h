// An EGL context for GlItemDrawer: desktop OpenGL 3.3 or later, core
// profile, with no surface (EGL_KHR_surfaceless_context; the drawer has its
// own framebuffer object).
//
// Where it comes from: the device platform (EGL_EXT_platform_device), the
// way a GPU is reached without a display (the NVIDIA driver's EGL), when
// RC5D_EGL_DEVICE names a device (its index among eglQueryDevicesEXT's) or,
// without it, when a device other than Mesa's software one
// (EGL_MESA_device_software) exists (the first such); else Mesa's
// surfaceless platform (EGL_MESA_platform_surfaceless), which is llvmpipe
// where the machine has no GPU. A device platform that fails falls back to
// surfaceless, unless RC5D_EGL_DEVICE asked for it.
#pragma once

#include <memory>
#include <string>

namespace rc5d::raster {

class EglContext {
public:
    // Throws kFailure when no display or context can be had.
    EglContext();
    ~EglContext();
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;

    // Makes the context current on this thread, and no context current.
    void make_current();
    void release();
    // eglGetProcAddress (which returns core functions too:
    // EGL_KHR_get_all_proc_addresses).
    static void (*proc_address(const char* name))();
    // "device 1 (EGL_NV_device_cuda ...)" or "surfaceless".
    [[nodiscard]] const std::string& platform() const { return platform_; }

private:
    struct Handle;
    std::unique_ptr<Handle> handle_;
    std::string platform_;
};

}  // namespace rc5d::raster
