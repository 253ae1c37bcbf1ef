# The installed package as another renderer uses it (tests/CMakeLists.txt):
# `cmake --install` of this build into WORK_DIR/prefix, examples/ configured
# and built against it through find_package(rc5d), and the example run on a
# small rooms scene that the installed rc5d-cpu makes and preprocesses.
# Everything is written under WORK_DIR.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DGENERATOR=...
#         -DBUILD_TYPE=... -DCXX_COMPILER=... -DCXX_FLAGS=... -DLINKER_FLAGS=...
#         -P install_test.cmake
cmake_minimum_required(VERSION 3.25)
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
    if(NOT ${var})
        message(FATAL_ERROR "install_test.cmake: -D${var}=... is required")
    endif()
endforeach()

# run(EXPECT RC OUT VAR COMMAND ...): runs the command, fails the test with
# its output unless it exits with RC, and leaves stdout in VAR.
function(run)
    cmake_parse_arguments(PARSE_ARGV 0 arg "" "EXPECT;OUT" "COMMAND")
    execute_process(COMMAND ${arg_COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                    ERROR_VARIABLE err)
    if(NOT rc STREQUAL arg_EXPECT)
        list(JOIN arg_COMMAND " " shown)
        message(FATAL_ERROR "`${shown}` exited with ${rc}, expected ${arg_EXPECT}\n"
                            "stdout:\n${out}\nstderr:\n${err}")
    endif()
    if(arg_OUT)
        set(${arg_OUT} "${out}" PARENT_SCOPE)
        set(${arg_OUT}_ERR "${err}" PARENT_SCOPE)
    endif()
endfunction()

function(expect_match text regex what)
    if(NOT text MATCHES "${regex}")
        message(FATAL_ERROR "${what}: no match for '${regex}' in:\n${text}")
    endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

# Install ----------------------------------------------------------------------
# cmake --install always writes install_manifest.txt into the build folder;
# a real install's manifest (what `xargs rm < install_manifest.txt` takes
# away) is put back as it was, and none is left where there was none.
set(manifest ${BUILD_DIR}/install_manifest.txt)
if(EXISTS ${manifest})
    file(COPY_FILE ${manifest} ${WORK_DIR}/install_manifest.before)
endif()
run(EXPECT 0 COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
if(EXISTS ${WORK_DIR}/install_manifest.before)
    file(RENAME ${WORK_DIR}/install_manifest.before ${manifest})
else()
    file(REMOVE ${manifest})
endif()
foreach(file include/rc5d/rc5d.h include/rc5d/common/version.h include/rc5d/common/ray.h
             include/rc5d/kdtree5d/shoot.h include/rc5d/tracer/hit.h bin/rc5d-cpu)
    if(NOT EXISTS ${prefix}/${file})
        message(FATAL_ERROR "the install has no ${file}")
    endif()
endforeach()
# Only the command: no test, benchmark, fuzz target or example.
file(GLOB installed_programs RELATIVE ${prefix}/bin ${prefix}/bin/*)
if(NOT installed_programs STREQUAL "rc5d-cpu")
    message(FATAL_ERROR "bin/ should hold rc5d-cpu alone, not: ${installed_programs}")
endif()
file(GLOB_RECURSE installed_tests ${prefix}/*test* ${prefix}/*bench* ${prefix}/*fuzz*
                                  ${prefix}/*gtest* ${prefix}/*rc5d_shoot*)
if(installed_tests)
    message(FATAL_ERROR "tests or examples were installed: ${installed_tests}")
endif()
# A relocatable package names no path of the source or build tree.
file(GLOB package_files ${prefix}/lib*/cmake/rc5d/*.cmake ${prefix}/lib/*/cmake/rc5d/*.cmake)
if(NOT package_files)
    message(FATAL_ERROR "the install has no lib/cmake/rc5d/")
endif()
foreach(file IN LISTS package_files)
    file(READ ${file} text)
    foreach(tree ${SOURCE_DIR} ${BUILD_DIR})
        string(FIND "${text}" "${tree}" at)
        if(NOT at EQUAL -1)
            message(FATAL_ERROR "${file} names ${tree}")
        endif()
    endforeach()
endforeach()

# The example against the package -------------------------------------------------
set(example_build ${WORK_DIR}/examples)
run(EXPECT 0 COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples -B ${example_build}
    -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
file(STRINGS ${example_build}/CMakeCache.txt found_at REGEX "^rc5d_DIR:")
expect_match("${found_at}" "^rc5d_DIR:PATH=${prefix}/" "find_package(rc5d) took another package")
run(EXPECT 0 COMMAND ${CMAKE_COMMAND} --build ${example_build} -j1)
set(shoot ${example_build}/rc5d_shoot)

# A small scene and its tree, from the installed command.
set(scene ${WORK_DIR}/rooms.obj)
set(tree ${WORK_DIR}/rooms.rc5d)
run(EXPECT 0 COMMAND ${prefix}/bin/rc5d-cpu gen rooms --rooms 1x1 -o ${scene})
run(EXPECT 0 COMMAND ${prefix}/bin/rc5d-cpu build ${scene} -o ${tree} --max-depth 4 --quiet)

# The picture of view 0: 64 x 24 rays, in a closed room nearly all of them hit.
run(EXPECT 0 OUT out COMMAND ${shoot} ${scene} ${tree} ${WORK_DIR}/rooms.views 0)
expect_match("${out}" "rooms.obj: [1-9][0-9]* triangles" "the scene line")
expect_match("${out}" "\n\\|[^\n]*[.:=+*#%@-][^\n]*\\|\n" "the picture")
expect_match("${out}" "rays 1536  hits [0-9]+  triangle tests/ray [0-9.]+" "the stats line")
string(REGEX MATCH "hits ([0-9]+)" hits "${out}")
if(CMAKE_MATCH_1 LESS 1000)
    message(FATAL_ERROR "only ${CMAKE_MATCH_1} of 1536 rays hit the closed room:\n${out}")
endif()

# One ray from view 0's eye along its direction.
file(STRINGS ${WORK_DIR}/rooms.views view_lines REGEX "^[^#]")
list(GET view_lines 0 view)
string(REGEX REPLACE "[ \t]+" ";" view "${view}")
list(SUBLIST view 0 6 ray)
run(EXPECT 0 OUT out COMMAND ${shoot} ${scene} ${tree} --ray ${ray})
expect_match("${out}" "hit triangle [0-9]+ at t [0-9]" "the one ray")

# Bad input: exit status 2 and the library's message naming the input.
run(EXPECT 2 OUT out COMMAND ${shoot} ${scene} ${scene} ${WORK_DIR}/rooms.views)
expect_match("${out_ERR}" "^rc5d_shoot: [^\n]*rooms.obj" "a scene given as its tree")
run(EXPECT 2 OUT out COMMAND ${shoot} ${WORK_DIR}/missing.obj ${tree} ${WORK_DIR}/rooms.views)
expect_match("${out_ERR}" "missing.obj" "a missing scene")
run(EXPECT 2 OUT out COMMAND ${shoot} ${scene} ${tree} --ray 0 0 0 1 x 0)
expect_match("${out_ERR}" "not a finite number: 'x'" "a bad --ray")
message(STATUS "install_test: the installed package builds the example, which shoots")
