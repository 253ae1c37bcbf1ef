# The examples of using rc5d-cpu as a library (docs/library.md). A project of
# its own, built against the installed package:
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=/where/rc5d/is/installed
# and, from the top CMakeLists.txt, against the in-tree targets, so that the
# project's own build compiles it (RC5D_BUILD_EXAMPLES).
cmake_minimum_required(VERSION 3.25)
project(rc5d-examples LANGUAGES CXX)

if(NOT TARGET rc5d::rc5d)
    find_package(rc5d 0.1 REQUIRED)
endif()

add_executable(rc5d_shoot shoot.cpp)
target_link_libraries(rc5d_shoot PRIVATE rc5d::rc5d)
