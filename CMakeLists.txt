cmake_minimum_required(VERSION 3.25)
project(grainscale VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Similarity scaling of granular systems to lab size")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Default the build type only for a top-level single-config build: a parent project that adds
# grainscale with add_subdirectory or FetchContent keeps its own CMAKE_BUILD_TYPE.
set(GRAINSCALE_IS_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
get_property(grainscale_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(PROJECT_IS_TOP_LEVEL AND NOT grainscale_multi_config AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)  # FindUDUNITS2.cmake

# The generated version header (include/grainscale/version.hpp.in): the version is written once,
# in project() above; the CLI's --version and the Python module's __version__ read it.
configure_file(include/grainscale/version.hpp.in ${PROJECT_BINARY_DIR}/include/grainscale/version.hpp @ONLY)
option(GRAINSCALE_BUILD_TESTS "Build the test suite" ${GRAINSCALE_IS_TOP_LEVEL})
option(GRAINSCALE_BUILD_BENCH "Build the benchmarks (not run by the tests)" ${GRAINSCALE_IS_TOP_LEVEL})
option(GRAINSCALE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(GRAINSCALE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; implies GRAINSCALE_SANITIZE)" OFF)
if(GRAINSCALE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRAINSCALE_FUZZ=ON needs clang++ (libFuzzer): use the fuzz preset "
                        "(cmake --preset fuzz), or -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  set(GRAINSCALE_SANITIZE ON)
endif()

# The library's dependencies; cmake/install.cmake writes the same versions and components into
# the installed grainscale-config.cmake (find_dependency).
set(GRAINSCALE_SUNDIALS_MIN_VERSION 6.4)
set(GRAINSCALE_SUNDIALS_COMPONENTS cvode arkode nvecserial sunlinsoldense sunmatrixdense sunnonlinsolfixedpoint)
set(GRAINSCALE_NLOPT_MIN_VERSION 2.7)
set(GRAINSCALE_NLOHMANN_JSON_MIN_VERSION 3.11)
set(GRAINSCALE_SQLITE3_MIN_VERSION 3.40)
find_package(SUNDIALS ${GRAINSCALE_SUNDIALS_MIN_VERSION} REQUIRED COMPONENTS ${GRAINSCALE_SUNDIALS_COMPONENTS})
find_package(NLopt ${GRAINSCALE_NLOPT_MIN_VERSION} REQUIRED)
find_package(nlohmann_json ${GRAINSCALE_NLOHMANN_JSON_MIN_VERSION} REQUIRED)
find_package(SQLite3 ${GRAINSCALE_SQLITE3_MIN_VERSION} REQUIRED)
find_package(UDUNITS2 REQUIRED)  # cmake/FindUDUNITS2.cmake
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)

# The Python module (python/, docs/python.md): on by default where pybind11 and the Python headers
# are found. Off in the asan and fuzz presets: an ASan-instrumented extension cannot be loaded into
# an uninstrumented python3.
# Debian's python3 (where python3-numpy, -pytest and -matplotlib install) rather than the first
# python3 on PATH, which may be a pyenv or virtualenv interpreter without them.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
set(grainscale_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(grainscale_python_default ON)
endif()
option(GRAINSCALE_PYTHON "Build the Python module grainscale (pybind11; python/)" ${grainscale_python_default})
if(GRAINSCALE_PYTHON AND NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "GRAINSCALE_PYTHON=ON needs pybind11 and the Python headers: "
                      "apt-get install pybind11-dev python3-pybind11 python3-dev (scripts/setup.sh does)")
endif()

add_library(grainscale_warnings INTERFACE)
target_compile_options(grainscale_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(GRAINSCALE_SANITIZE)
  target_compile_options(grainscale_warnings INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(grainscale_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(GRAINSCALE_FUZZ)
  # Coverage instrumentation for libFuzzer in every target; only the fuzz targets link its main().
  target_compile_options(grainscale_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()

add_subdirectory(src)
add_subdirectory(cli)
include(cmake/install.cmake)

if(GRAINSCALE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRAINSCALE_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(GRAINSCALE_PYTHON)
  add_subdirectory(python)  # after enable_testing(): it registers the Python tests
endif()
if(GRAINSCALE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
