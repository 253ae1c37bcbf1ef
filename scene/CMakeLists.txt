# scene/: what is about scenes. The Scene itself, the OBJ and views files,
# the pinhole camera and the procedural `rooms` scene.
add_library(rc5d_scene
    camera.cpp
    obj.cpp
    rooms.cpp
    scene.cpp
    views.cpp)
target_link_libraries(rc5d_scene
    PUBLIC rc5d_common
    PRIVATE tinyobjloader::tinyobjloader PkgConfig::XXHASH)
