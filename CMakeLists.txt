cmake_minimum_required(VERSION 3.25)
project(grainscale VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Similarity scaling of granular systems to lab size")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(GRAINSCALE_IS_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(GRAINSCALE_IS_TOP_LEVEL ON)
endif()
option(GRAINSCALE_BUILD_TESTS "Build the test suite" ${GRAINSCALE_IS_TOP_LEVEL})
option(GRAINSCALE_BUILD_BENCH "Build the benchmarks (not run by the tests)" ${GRAINSCALE_IS_TOP_LEVEL})
option(GRAINSCALE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense sunnonlinsolfixedpoint)
find_package(NLopt 2.7 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 3.40 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)

add_library(grainscale_warnings INTERFACE)
target_compile_options(grainscale_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(GRAINSCALE_SANITIZE)
  target_compile_options(grainscale_warnings INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(grainscale_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
add_subdirectory(cli)

if(GRAINSCALE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRAINSCALE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
