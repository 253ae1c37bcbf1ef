# kdtree5d/: the 5D ray-space tree (paper section 3): its subdivision, the
# .rc5d file and ray classification.
add_library(rc5d_kdtree5d
    file.cpp)
target_link_libraries(rc5d_kdtree5d PUBLIC rc5d_visibility PRIVATE PkgConfig::XXHASH)
