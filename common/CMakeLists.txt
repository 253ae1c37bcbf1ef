# common/: the base every module stands on. Errors and checks, file input
# and output, text parsing helpers, random numbers, Aabb and Ray, and the
# paper's ray space (ray_space.h: direction faces, 5D cells, box entry).
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version.h @ONLY)

add_library(rc5d_common
    check.cpp
    error.cpp
    file_io.cpp
    ray_space.cpp
    text.cpp)
# Installed, version.h sits beside the other common/ headers (cmake/install.cmake).
target_include_directories(rc5d_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
target_link_libraries(rc5d_common PUBLIC rc5d_options glm::glm)
