# app/: the rc5d-cpu command. The executable lands at build/<preset>/rc5d-cpu.
add_executable(rc5d-cpu
    build_command.cpp
    cell_command.cpp
    cli.cpp
    contact_sheet.cpp
    eval_command.cpp
    gen_command.cpp
    info_command.cpp
    main.cpp
    render_command.cpp
    sampling_options.cpp
    tree_report.cpp)
target_link_libraries(rc5d-cpu PRIVATE rc5d_eval rc5d_kdtree5d rc5d_raster rc5d_tracer rc5d_visibility
                                       CLI11::CLI11 nlohmann_json::nlohmann_json)
# TBB's scalable allocator in place of malloc for the whole process: a build
# makes and frees millions of small sample lists from every thread, and
# glibc's malloc took a quarter of a two-thread build's time (perf).
# Not under the sanitizers, whose own malloc must stay in place.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    target_link_libraries(rc5d-cpu PRIVATE TBB::tbbmalloc_proxy)
endif()
set_target_properties(rc5d-cpu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Embree, where installed, is the competitor whose rays per second eval
# reports beside ours (eval/embree_scene.h); the libraries never need it.
find_package(embree 3 QUIET)
if(embree_FOUND)
    target_compile_definitions(rc5d-cpu PRIVATE RC5D_HAVE_EMBREE)
    target_link_libraries(rc5d-cpu PRIVATE embree)
endif()
