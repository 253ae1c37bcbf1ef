# cmake --install: the static libraries, their headers, the rc5d-cpu command
# and the CMake package (find_package(rc5d), docs/library.md). Included from
# the top CMakeLists.txt when RC5D_INSTALL is on (the default at top level);
# tests, benchmarks, fuzz targets and examples install nothing.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(rc5d_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/rc5d)
set(rc5d_modules common scene raster tracer visibility kdtree5d eval)

# Headers keep their module paths ("kdtree5d/shoot.h") under include/rc5d/,
# the include directory rc5d_options gives installed targets; the facade is
# include/rc5d/rc5d.h, reached through include/ as <rc5d/rc5d.h>.
foreach(module IN LISTS rc5d_modules)
    set_target_properties(rc5d_${module} PROPERTIES EXPORT_NAME ${module})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/ DESTINATION include/rc5d/${module}
            FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/common/generated/common/version.h DESTINATION include/rc5d/common)
install(FILES ${PROJECT_SOURCE_DIR}/include/rc5d/rc5d.h DESTINATION include/rc5d)

install(TARGETS rc5d rc5d_options rc5d_common rc5d_scene rc5d_raster rc5d_tracer rc5d_visibility
                rc5d_kdtree5d rc5d_eval
        EXPORT rc5dTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS rc5d-cpu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT rc5dTargets NAMESPACE rc5d:: DESTINATION ${rc5d_package_dir})

# The static libraries' link interfaces name their private dependencies too
# ($<LINK_ONLY:...>), so the package config finds each one this build used;
# the OpenGL backends are recorded by the definitions raster/ publishes.
get_target_property(rc5d_raster_definitions rc5d_raster INTERFACE_COMPILE_DEFINITIONS)
set(RC5D_WITH_EGL OFF)
set(RC5D_WITH_OSMESA OFF)
if("RC5D_HAVE_EGL" IN_LIST rc5d_raster_definitions)
    set(RC5D_WITH_EGL ON)
endif()
if("RC5D_HAVE_OSMESA" IN_LIST rc5d_raster_definitions)
    set(RC5D_WITH_OSMESA ON)
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rc5dConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/rc5dConfig.cmake
                              INSTALL_DESTINATION ${rc5d_package_dir})
# 0.x: a minor version may change the API and the .rc5d format.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rc5dConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rc5dConfig.cmake ${PROJECT_BINARY_DIR}/rc5dConfigVersion.cmake
        DESTINATION ${rc5d_package_dir})
