# kdtree5d/: the 5D ray-space tree (paper section 3): its subdivision, the
# .rc5d file and ray classification.
add_library(rc5d_kdtree5d
    build.cpp
    classify.cpp
    file.cpp)
target_link_libraries(rc5d_kdtree5d PUBLIC rc5d_visibility TBB::tbb PRIVATE PkgConfig::XXHASH)
