# CTest step "package: cmake --install into a prefix" (tests/CMakeLists.txt): a fresh install of
# the build tree BUILD_DIR into PREFIX, then a check that the package files are where
# find_package(grainscale CONFIG) looks for them.
#   cmake -D BUILD_DIR=... -D PREFIX=... -D CONFIG=... -P install.cmake
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}" --config "${CONFIG}"
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed: ${result}")
endif()
foreach(file lib/cmake/grainscale/grainscale-config.cmake lib/cmake/grainscale/grainscale-config-version.cmake
             lib/cmake/grainscale/grainscale-targets.cmake lib/cmake/grainscale/FindUDUNITS2.cmake
             lib/libgrainscale.a include/grainscale/version.hpp include/grainscale/collision.hpp bin/grainscale)
  if(NOT EXISTS "${PREFIX}/${file}")
    message(FATAL_ERROR "cmake --install did not create ${PREFIX}/${file}")
  endif()
endforeach()
message(STATUS "installed into ${PREFIX}")
