# scene/: the foundation. Errors and checks, file input/output, text
# formats (OBJ, views), the Scene itself, and the procedural `rooms` scene.
add_library(rc5d_scene
    camera.cpp
    check.cpp
    error.cpp
    file_io.cpp
    obj.cpp
    rooms.cpp
    scene.cpp
    text.cpp
    views.cpp)
target_link_libraries(rc5d_scene
    PUBLIC rc5d_options glm::glm
    PRIVATE tinyobjloader::tinyobjloader PkgConfig::XXHASH)
