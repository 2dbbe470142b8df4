# A downstream project of the installed grainscale package (cmake/install.cmake): CTest installs
# the build into <build>/tests/package_prefix and builds this project against it with
# find_package(grainscale CONFIG REQUIRED) (tests/CMakeLists.txt, "package: ..." tests).
cmake_minimum_required(VERSION 3.25)
project(grainscale_package_consumer LANGUAGES CXX)

find_package(grainscale CONFIG REQUIRED)
if(NOT grainscale_VERSION STREQUAL EXPECTED_VERSION)
  message(FATAL_ERROR "found grainscale ${grainscale_VERSION} in ${grainscale_DIR}, expected ${EXPECTED_VERSION}")
endif()
# The package must come from the install tree under test, not from another grainscale on the machine.
if(DEFINED EXPECTED_PREFIX AND NOT grainscale_DIR MATCHES "^${EXPECTED_PREFIX}/")
  message(FATAL_ERROR "found grainscale in ${grainscale_DIR}, expected it under ${EXPECTED_PREFIX}")
endif()
message(STATUS "grainscale ${grainscale_VERSION} from ${grainscale_DIR}")

add_executable(package_consumer main.cpp)
target_link_libraries(package_consumer PRIVATE grainscale::grainscale)
target_compile_definitions(package_consumer PRIVATE EXPECTED_VERSION="${EXPECTED_VERSION}")
