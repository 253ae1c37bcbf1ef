# GoogleTest suite: one binary per module, registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that read ../shared/scenes find them here; they skip with a visible
# message when the folder is absent (the project must run without it).
add_library(rc5d_test_support INTERFACE)
target_compile_definitions(rc5d_test_support INTERFACE
    RC5D_SCENES_DIR="${RC5D_SCENES_DIR}")
target_include_directories(rc5d_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rc5d_test_support INTERFACE rc5d_options GTest::gtest GTest::gtest_main)

# rc5d_add_test_binary(NAME LABEL unit|differential|long TIMEOUT SECONDS
#                      SOURCES ...): one GoogleTest binary, each of its tests
# registered with CTest under the label, with the timeout (seconds, on
# this 2-core machine with the other test running beside it).
#   unit          quick checks against hand-computed values and brute force
#   differential  one implementation held against another (the rasteriser
#                 against exact ray casting and OpenGL)
#   long          opt-in checks of minutes (-DRC5D_LONG_TESTS=ON)
# The quick tier: ctest --preset release -L unit
function(rc5d_add_test_binary name)
    cmake_parse_arguments(PARSE_ARGV 1 arg "" "LABEL;TIMEOUT" "SOURCES")
    if(NOT arg_LABEL OR NOT arg_TIMEOUT OR NOT arg_SOURCES)
        message(FATAL_ERROR "rc5d_add_test_binary(${name}): LABEL, TIMEOUT and SOURCES are required")
    endif()
    add_executable(${name} ${arg_SOURCES})
    target_link_libraries(${name} PRIVATE rc5d_test_support)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "RC5D_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp"
                                    LABELS ${arg_LABEL} TIMEOUT ${arg_TIMEOUT})
endfunction()

rc5d_add_test_binary(common_tests LABEL unit TIMEOUT 60 SOURCES
    common/flat_map_test.cpp
    common/ray_space_test.cpp)
target_link_libraries(common_tests PRIVATE rc5d_common)

rc5d_add_test_binary(scene_tests LABEL unit TIMEOUT 120 SOURCES
    scene/obj_test.cpp
    scene/rooms_test.cpp
    scene/scene_test.cpp
    scene/views_test.cpp)
target_link_libraries(scene_tests PRIVATE rc5d_scene)

rc5d_add_test_binary(tracer_tests LABEL unit TIMEOUT 180 SOURCES
    tracer/bvh_test.cpp
    tracer/exact_reference_test.cpp
    tracer/ray_sets_test.cpp
    tracer/simd4_test.cpp
    tracer/watertight_test.cpp
    tracer/watertight4_test.cpp)
target_link_libraries(tracer_tests PRIVATE rc5d_tracer PkgConfig::XXHASH)

rc5d_add_test_binary(visibility_tests LABEL unit TIMEOUT 180 SOURCES
    visibility/box_overlap_test.cpp
    visibility/candidate_set_test.cpp
    visibility/sample_cache_test.cpp
    visibility/sample_test.cpp)
target_link_libraries(visibility_tests PRIVATE rc5d_visibility)

rc5d_add_test_binary(kdtree5d_tests LABEL unit TIMEOUT 300 SOURCES
    kdtree5d/build_test.cpp
    kdtree5d/classify_test.cpp
    kdtree5d/file_test.cpp
    kdtree5d/shoot_test.cpp)
target_link_libraries(kdtree5d_tests PRIVATE rc5d_kdtree5d PkgConfig::XXHASH)
# The file tests read the fuzz target's committed seed corpus.
target_compile_definitions(kdtree5d_tests PRIVATE RC5D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rc5d_add_test_binary(eval_tests LABEL unit TIMEOUT 300 SOURCES eval/eval_test.cpp)
target_link_libraries(eval_tests PRIVATE rc5d_eval)

# The command line as a process.
rc5d_add_test_binary(app_tests LABEL unit TIMEOUT 120 SOURCES app/cli_test.cpp)
target_compile_definitions(app_tests PRIVATE RC5D_CPU_EXE="$<TARGET_FILE:rc5d-cpu>")
add_dependencies(app_tests rc5d-cpu)
# The cell command's results are held against the library's.
target_link_libraries(app_tests PRIVATE rc5d_kdtree5d rc5d_visibility nlohmann_json::nlohmann_json)

# The long checks, opt-in: -DRC5D_LONG_TESTS=ON.
if(RC5D_LONG_TESTS)
    rc5d_add_test_binary(long_checks LABEL long TIMEOUT 3600 SOURCES
        tracer/bvh_long_check.cpp
        visibility/candidate_set_long_check.cpp)
    target_link_libraries(long_checks PRIVATE rc5d_tracer rc5d_visibility)
endif()

rc5d_add_test_binary(raster_tests LABEL unit TIMEOUT 180 SOURCES
    raster/soft_renderer_test.cpp
    raster/view_test.cpp)
target_link_libraries(raster_tests PRIVATE rc5d_raster rc5d_tracer)

rc5d_add_test_binary(raster_differential_tests LABEL differential TIMEOUT 300 SOURCES
    raster/comparison_test.cpp
    raster/gl_differential_test.cpp)
target_link_libraries(raster_differential_tests PRIVATE rc5d_raster rc5d_tracer)

# Candidate sets with SoftRenderer against the OpenGL backends.
rc5d_add_test_binary(visibility_differential_tests LABEL differential TIMEOUT 300 SOURCES
    visibility/backend_test.cpp)
target_link_libraries(visibility_differential_tests PRIVATE rc5d_visibility)

# The installed package, as another renderer uses it: examples/ built
# against `cmake --install` of this build (tests/install/install_test.cmake).
if(RC5D_INSTALL)
    add_test(NAME Install.ExampleBuildsAndShootsAgainstPackage
             COMMAND ${CMAKE_COMMAND}
                     -DBUILD_DIR=${PROJECT_BINARY_DIR}
                     -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/tmp/install_package
                     -DGENERATOR=${CMAKE_GENERATOR}
                     -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                     -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                     "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                     "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
    set_tests_properties(Install.ExampleBuildsAndShootsAgainstPackage PROPERTIES
                         LABELS unit TIMEOUT 240)
endif()
