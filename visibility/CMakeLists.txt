# visibility/: which triangles a ray of a 5D cell can hit first (the paper's
# sections 3.2.3 and 3.3): the triangles that overlap the cell's origin box,
# and what point- and area-samples of its exit faces see.
add_library(rc5d_visibility
    box_overlap.cpp
    root_box.cpp
    sample.cpp
    sample_cache.cpp
    sampling.cpp)
target_link_libraries(rc5d_visibility PUBLIC rc5d_raster rc5d_tracer)
