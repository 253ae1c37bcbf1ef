# libFuzzer targets for every loader of outside data (the `fuzz` preset:
# clang, with AddressSanitizer and UndefinedBehaviorSanitizer). Crashers
# they find become regression tests in tests/.
add_executable(fuzz_obj fuzz_obj.cpp)
target_link_libraries(fuzz_obj PRIVATE rc5d_scene)
add_executable(fuzz_views fuzz_views.cpp)
target_link_libraries(fuzz_views PRIVATE rc5d_scene)
# The .rc5d file needs only common/: its source is compiled in rather than
# linking rc5d_kdtree5d, whose dependencies (the tracer) need not build with
# this preset's compiler for the loader to be fuzzed.
add_executable(fuzz_rc5d fuzz_rc5d.cpp ${PROJECT_SOURCE_DIR}/kdtree5d/file.cpp)
target_link_libraries(fuzz_rc5d PRIVATE rc5d_common PkgConfig::XXHASH)
foreach(target fuzz_obj fuzz_views fuzz_rc5d)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
