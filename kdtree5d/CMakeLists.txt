# kdtree5d/: the 5D ray-space tree (paper section 3): its subdivision, the
# .rc5d file, ray classification and 5D ray shooting.
add_library(rc5d_kdtree5d
    build.cpp
    classify.cpp
    file.cpp
    shoot.cpp)
target_link_libraries(rc5d_kdtree5d PUBLIC rc5d_visibility rc5d_tracer TBB::tbb PRIVATE PkgConfig::XXHASH)
