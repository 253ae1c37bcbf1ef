# eval/: the paper's Tables 3 and 4 (section 4): 5D ray shooting held
# against the exact reference, per view, and what each shooter costs.
add_library(rc5d_eval
    evaluate.cpp
    report.cpp)
target_link_libraries(rc5d_eval PUBLIC rc5d_kdtree5d rc5d_tracer nlohmann_json::nlohmann_json
                                PRIVATE TBB::tbb)
