# Install rules and the CMake package (included from the top-level CMakeLists.txt):
#   <prefix>/lib/libgrainscale.a, <prefix>/include/grainscale/*.hpp (with the generated
#   version.hpp), <prefix>/bin/grainscale, and <prefix>/lib/cmake/grainscale/ with
#   grainscale-config.cmake, grainscale-config-version.cmake, grainscale-targets.cmake and
#   FindUDUNITS2.cmake. A consumer does find_package(grainscale CONFIG REQUIRED) and links
#   grainscale::grainscale; tests/package_consumer/ is that consumer, run by CTest.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GRAINSCALE_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/grainscale" CACHE PATH
    "Where `cmake --install` puts grainscale-config.cmake (relative to the prefix)")

install(TARGETS grainscale EXPORT grainscale-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/grainscale ${PROJECT_BINARY_DIR}/include/grainscale
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development
        FILES_MATCHING PATTERN "*.hpp")
install(TARGETS grainscale_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)

install(EXPORT grainscale-targets NAMESPACE grainscale:: FILE grainscale-targets.cmake
        DESTINATION ${GRAINSCALE_INSTALL_CMAKEDIR} COMPONENT development)
# Versions and components as the top-level find_package calls ask for them.
string(JOIN " " GRAINSCALE_SUNDIALS_COMPONENTS_LIST ${GRAINSCALE_SUNDIALS_COMPONENTS})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/grainscale-config.cmake.in
                              ${PROJECT_BINARY_DIR}/grainscale-config.cmake
                              INSTALL_DESTINATION ${GRAINSCALE_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API, so only the same MAJOR.MINOR is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/grainscale-config-version.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/grainscale-config.cmake ${PROJECT_BINARY_DIR}/grainscale-config-version.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindUDUNITS2.cmake
        DESTINATION ${GRAINSCALE_INSTALL_CMAKEDIR} COMPONENT development)
