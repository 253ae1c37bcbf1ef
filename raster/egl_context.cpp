#include "raster/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string_view>
#include <vector>

#include "common/error.h"
#include "raster/detail/mesa_env.h"

namespace rc5d::raster {

namespace {

bool has_word(const char* list, std::string_view word) {
    if (list == nullptr) return false;
    std::string_view rest(list);
    while (!rest.empty()) {
        const std::size_t space = rest.find(' ');
        if (rest.substr(0, space) == word) return true;
        if (space == std::string_view::npos) break;
        rest.remove_prefix(space + 1);
    }
    return false;
}

std::string egl_error() {
    char text[16];
    std::snprintf(text, sizeof text, "0x%04X", unsigned(eglGetError()));
    return text;
}

template <typename F>
F egl_function(const char* name) {
    return reinterpret_cast<F>(eglGetProcAddress(name));
}

struct DeviceChoice {
    EGLDeviceEXT device;
    int index;
    std::string extensions;
};

// The device RC5D_EGL_DEVICE names, else the first that is not software.
std::optional<DeviceChoice> choose_device(const char* client_extensions, const char* wanted) {
    if (!has_word(client_extensions, "EGL_EXT_platform_device") ||
        !has_word(client_extensions, "EGL_EXT_device_enumeration")) {
        if (wanted != nullptr) {
            throw_failure("RC5D_EGL_DEVICE",
                          "EGL here has no device platform (EGL_EXT_platform_device)");
        }
        return std::nullopt;
    }
    const auto query_devices = egl_function<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    const auto device_string =
        egl_function<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    if (query_devices == nullptr || device_string == nullptr) return std::nullopt;
    EGLint count = 0;
    if (!query_devices(0, nullptr, &count) || count <= 0) return std::nullopt;
    std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
    if (!query_devices(count, devices.data(), &count)) return std::nullopt;
    auto extensions_of = [&](int k) {
        const char* e = device_string(devices[std::size_t(k)], EGL_EXTENSIONS);
        return std::string(e != nullptr ? e : "");
    };
    if (wanted != nullptr) {
        char* end = nullptr;
        const long k = std::strtol(wanted, &end, 10);
        if (end == wanted || *end != '\0' || k < 0 || k >= count) {
            throw_failure("RC5D_EGL_DEVICE", "'" + std::string(wanted) +
                                                 "' is no device index (this EGL has " +
                                                 std::to_string(count) + ", from 0)");
        }
        return DeviceChoice{devices[std::size_t(k)], int(k), extensions_of(int(k))};
    }
    for (int k = 0; k < count; ++k) {
        const std::string e = extensions_of(k);
        if (!has_word(e.c_str(), "EGL_MESA_device_software"))
            return DeviceChoice{devices[std::size_t(k)], k, e};
    }
    return std::nullopt;
}

}  // namespace

struct EglContext::Handle {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
};

namespace {

// Initialises `display` and creates a core-profile context there; false
// (and nothing created) when either fails. `why` says what failed.
bool create_context(EGLDisplay display, EGLContext& context, std::string& why) {
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
        why = "cannot initialise the display";
        return false;
    }
    const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
    if (!has_word(extensions, "EGL_KHR_surfaceless_context")) {
        why = "the display has no EGL_KHR_surfaceless_context";
        return false;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        why = "the display has no desktop OpenGL";
        return false;
    }
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!has_word(extensions, "EGL_KHR_no_config_context")) {
        const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLint found = 0;
        if (!eglChooseConfig(display, want, &config, 1, &found) || found < 1) {
            why = "the display has no OpenGL config";
            return false;
        }
    }
    // Core 3.3 asks for at least that; drivers give their newest (4.5 and
    // later on llvmpipe and GPUs), which clip control needs.
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                 3,
                                 EGL_CONTEXT_MINOR_VERSION,
                                 3,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                 EGL_NONE};
    context = eglCreateContext(display, config, EGL_NO_CONTEXT, attributes);
    if (context == EGL_NO_CONTEXT) {
        why = "cannot create an OpenGL 3.3 core context (EGL error " + egl_error() + ")";
        return false;
    }
    return true;
}

}  // namespace

EglContext::EglContext() : handle_(std::make_unique<Handle>()) {
    detail::configure_mesa_once();
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const auto platform_display =
        egl_function<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    if (client == nullptr || platform_display == nullptr) {
        throw_failure("egl", "EGL here has no platform displays (EGL_EXT_platform_base)");
    }
    const char* wanted = std::getenv("RC5D_EGL_DEVICE");
    if (wanted != nullptr && *wanted == '\0') wanted = nullptr;
    std::string why;
    if (const auto device = choose_device(client, wanted)) {
        handle_->display = platform_display(EGL_PLATFORM_DEVICE_EXT, device->device, nullptr);
        if (create_context(handle_->display, handle_->context, why)) {
            platform_ = "device " + std::to_string(device->index) + " (" + device->extensions + ")";
            return;
        }
        if (wanted != nullptr) {
            throw_failure("RC5D_EGL_DEVICE",
                          "EGL device " + std::to_string(device->index) + ": " + why);
        }
    }
    if (!has_word(client, "EGL_MESA_platform_surfaceless")) {
        throw_failure("egl",
                      "EGL here has neither a usable device nor the surfaceless "
                      "platform (EGL_MESA_platform_surfaceless)");
    }
    handle_->display =
        platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (!create_context(handle_->display, handle_->context, why)) {
        throw_failure("egl", "surfaceless platform: " + why);
    }
    platform_ = "surfaceless";
}

// The display stays initialised: eglTerminate would end the other
// renderers' contexts on it too (one display per platform and device).
EglContext::~EglContext() {
    if (handle_->context != EGL_NO_CONTEXT) eglDestroyContext(handle_->display, handle_->context);
}

void EglContext::make_current() {
    if (!eglMakeCurrent(handle_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, handle_->context)) {
        throw_failure("egl", "cannot make the EGL context current (EGL error " + egl_error() + ")");
    }
}

void EglContext::release() {
    eglMakeCurrent(handle_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

void (*EglContext::proc_address(const char* name))() { return eglGetProcAddress(name); }

}  // namespace rc5d::raster
