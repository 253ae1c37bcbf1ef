# raster/: item-buffer renderers. SoftRenderer (ours: deterministic, SIMD
# through Highway with run-time dispatch) and the same requests through
# OpenGL, one drawer (GlItemDrawer) under two context APIs: EglRenderer where
# EGL is found (libegl-dev, libgl-dev), OsmesaRenderer where libosmesa6-dev is.
find_package(hwy REQUIRED)
pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
find_package(OpenGL QUIET COMPONENTS EGL OpenGL)

add_library(rc5d_raster
    detail/soft_common.cpp
    detail/soft_kernels.cpp
    item_buffer.cpp
    item_set.cpp
    renderer.cpp
    soft_renderer.cpp
    view.cpp)
target_link_libraries(rc5d_raster PUBLIC rc5d_scene PRIVATE hwy::hwy)
# Every instruction set Highway can target here, and a portable one
# (Highway 1.0.3 builds HWY_SCALAR beside the x86 targets, not EMU128), so
# that tests can hold each against the others. Not the
# scalable ones (SVE, RVV): the kernels keep vectors in arrays and structs,
# which sizeless types do not allow. The per-target parts in
# detail/*-inl.h (front end, rasteriser) are compiled through it.
set_source_files_properties(detail/soft_kernels.cpp PROPERTIES
    COMPILE_DEFINITIONS "HWY_COMPILE_ALL_ATTAINABLE;HWY_DISABLED_TARGETS=(HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128|HWY_RVV)")

# The drawer calls OpenGL only through the context API's GetProcAddress, so
# it needs GL's headers but links no GL library itself.
if(OpenGL_EGL_FOUND OR OSMESA_FOUND)
    target_sources(rc5d_raster PRIVATE gl_item_drawer.cpp detail/mesa_env.cpp)
endif()

if(OpenGL_EGL_FOUND)
    message(STATUS "EGL found: the egl backend is built")
    target_sources(rc5d_raster PRIVATE egl_context.cpp egl_renderer.cpp)
    target_link_libraries(rc5d_raster PRIVATE OpenGL::EGL)
    target_compile_definitions(rc5d_raster PUBLIC RC5D_HAVE_EGL)
else()
    message(STATUS "EGL not found: no egl backend (apt install libegl-dev libgl-dev)")
endif()

if(OSMESA_FOUND)
    message(STATUS "OSMesa ${OSMESA_VERSION} found: the osmesa backend is built")
    target_sources(rc5d_raster PRIVATE osmesa_context.cpp osmesa_renderer.cpp)
    target_link_libraries(rc5d_raster PRIVATE PkgConfig::OSMESA)
    target_compile_definitions(rc5d_raster PUBLIC RC5D_HAVE_OSMESA)
else()
    message(STATUS "OSMesa not found: no osmesa backend (apt install libosmesa6-dev)")
endif()
