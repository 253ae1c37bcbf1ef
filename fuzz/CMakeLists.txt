# libFuzzer targets for every loader of outside data (the `fuzz` preset:
# clang, with AddressSanitizer and UndefinedBehaviorSanitizer). Crashers
# they find become regression tests in tests/.
add_executable(fuzz_obj fuzz_obj.cpp)
target_link_libraries(fuzz_obj PRIVATE rc5d_scene)
add_executable(fuzz_views fuzz_views.cpp)
target_link_libraries(fuzz_views PRIVATE rc5d_scene)
foreach(target fuzz_obj fuzz_views)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
