cmake_minimum_required(VERSION 3.25)
project(rc5d-cpu VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "5D ray-space visibility preprocessing for ray shooting, on the CPU")

# Build settings ---------------------------------------------------------------
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RC5D_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(RC5D_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(RC5D_BUILD_BENCH "Build the Google Benchmark cases" ${PROJECT_IS_TOP_LEVEL})
option(RC5D_DEBUG_CHECKS "Turn RC5D_DCHECKs on (the debug and asan presets do)" OFF)
option(RC5D_FUZZ "Build the libFuzzer targets of the loaders (the fuzz preset, clang)" OFF)
option(RC5D_LONG_TESTS "Register the long checks (a million BVH rays and more) with CTest" OFF)
option(RC5D_BUILD_EXAMPLES "Build examples/ against the in-tree targets" ${PROJECT_IS_TOP_LEVEL})
option(RC5D_INSTALL "Generate the install rules and the rc5d CMake package" ${PROJECT_IS_TOP_LEVEL})
set(RC5D_SCENES_DIR "${PROJECT_SOURCE_DIR}/../shared/scenes" CACHE PATH
    "Folder with the shared third-party test scenes (tests skip them when absent)")

# Every target of the project gets these through rc5d_options. The warnings
# and -ffp-contract=off are ours alone ($<BUILD_INTERFACE>): a renderer that
# links the installed package keeps its own flags. The contraction flag
# matters where visibility is decided, and that happens in our compiled .cpp
# files, not in the consumer's (docs/library.md).
add_library(rc5d_options INTERFACE)
set(rc5d_own_flags
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    # Visibility decisions and file contents must not depend on whether the
    # compiler fused a multiply and an add (DESIGN.md, Determinism).
    -ffp-contract=off
    $<$<BOOL:${RC5D_WERROR}>:-Werror>)
target_compile_options(rc5d_options INTERFACE "$<BUILD_INTERFACE:${rc5d_own_flags}>")
target_compile_definitions(rc5d_options INTERFACE $<$<BOOL:${RC5D_DEBUG_CHECKS}>:RC5D_DEBUG_CHECKS>)
# Module headers are included by their folder ("kdtree5d/shoot.h").
# Installed, the module folders live under include/rc5d/, so that they do
# not land in the prefix's include/ itself.
target_include_directories(rc5d_options INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:include/rc5d>)
target_compile_features(rc5d_options INTERFACE cxx_std_20)
set_target_properties(rc5d_options PROPERTIES EXPORT_NAME options)

# Dependencies (Debian packages, installed by scripts/setup.sh) ---------------
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

# Modules, in DESIGN.md's data-flow order: each depends only on those above it.
add_subdirectory(common)
add_subdirectory(scene)
add_subdirectory(raster)
add_subdirectory(tracer)
add_subdirectory(visibility)
add_subdirectory(kdtree5d)
add_subdirectory(eval)
add_subdirectory(app)

# The library as another renderer sees it: rc5d::rc5d is what shooting rays
# through a .rc5d file needs (scene loading, the 5D tree, its file and
# VisibilityTree) with the facade header include/rc5d/rc5d.h.
add_library(rc5d INTERFACE)
target_link_libraries(rc5d INTERFACE rc5d_kdtree5d)
target_include_directories(rc5d INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
add_library(rc5d::rc5d ALIAS rc5d)

if(RC5D_INSTALL)
    include(cmake/install.cmake)
endif()
if(RC5D_BUILD_EXAMPLES)
    add_subdirectory(examples)
endif()

if(RC5D_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(RC5D_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(RC5D_FUZZ)
    add_subdirectory(fuzz)
endif()
