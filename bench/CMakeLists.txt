# Google Benchmark programs. Each prints its figures and, after the table,
# the ratio of every competitor to our baseline measured in the same run.
find_package(benchmark REQUIRED)
find_package(embree 3 QUIET)

add_library(rc5d_bench_support INTERFACE)
target_compile_definitions(rc5d_bench_support INTERFACE RC5D_SCENES_DIR="${RC5D_SCENES_DIR}")
target_include_directories(rc5d_bench_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rc5d_bench_support INTERFACE rc5d_options benchmark::benchmark)

add_executable(bvh_bench bvh_bench.cpp)
target_link_libraries(bvh_bench PRIVATE rc5d_bench_support rc5d_tracer)
if(embree_FOUND)
    message(STATUS "Embree ${embree_VERSION} found: benchmarks compare against it")
    target_compile_definitions(bvh_bench PRIVATE RC5D_HAVE_EMBREE)
    target_link_libraries(bvh_bench PRIVATE embree)
else()
    message(STATUS "Embree 3 not found: benchmarks run without it (apt install libembree-dev)")
endif()

add_executable(raster_bench raster_bench.cpp)
target_link_libraries(raster_bench PRIVATE rc5d_bench_support rc5d_raster rc5d_tracer)
if(embree_FOUND)
    target_compile_definitions(raster_bench PRIVATE RC5D_HAVE_EMBREE)
    target_link_libraries(raster_bench PRIVATE embree)
endif()

add_executable(visibility_bench visibility_bench.cpp)
target_link_libraries(visibility_bench PRIVATE rc5d_bench_support rc5d_visibility)

add_executable(shoot_bench shoot_bench.cpp)
target_link_libraries(shoot_bench PRIVATE rc5d_bench_support rc5d_kdtree5d)
if(embree_FOUND)
    target_compile_definitions(shoot_bench PRIVATE RC5D_HAVE_EMBREE)
    target_link_libraries(shoot_bench PRIVATE embree)
endif()

add_executable(kdtree5d_bench kdtree5d_bench.cpp)
target_link_libraries(kdtree5d_bench PRIVATE rc5d_bench_support rc5d_kdtree5d rc5d_scene)
