# tracer/: exact ray shooting (watertight triangle test, binned-SAH BVH,
# naive loop), primary-ray pictures and image output. Later: 5D shooting and
# the evaluation of the paper's Tables 3 and 4.
add_library(rc5d_tracer
    bvh.cpp
    image.cpp
    naive.cpp
    ray_sets.cpp
    render.cpp)
target_include_directories(rc5d_tracer SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(rc5d_tracer
    PUBLIC rc5d_scene TBB::tbb
    PRIVATE PkgConfig::XXHASH)
