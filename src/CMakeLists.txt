add_library(grainscale
  numeric_format.cpp
  contact.cpp
  collision.cpp
  units.cpp
  effects.cpp
  scene.cpp
  similarity.cpp
)

# UDUNITS-2 (libudunits2-dev) has no CMake package: find its header and library directly.
find_path(UDUNITS2_INCLUDE_DIR udunits2.h PATH_SUFFIXES udunits2 REQUIRED)
find_library(UDUNITS2_LIBRARY udunits2 REQUIRED)
set(GRAINSCALE_UDUNITS2_XML "/usr/share/xml/udunits/udunits2.xml" CACHE FILEPATH
    "UDUNITS-2 unit database (UDUNITS2_XML_PATH overrides it at run time)")
add_library(grainscale::grainscale ALIAS grainscale)
target_include_directories(grainscale
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainscale
  PRIVATE grainscale_warnings
          SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared
          NLopt::nlopt SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_include_directories(grainscale SYSTEM PRIVATE ${UDUNITS2_INCLUDE_DIR})
target_link_libraries(grainscale PRIVATE ${UDUNITS2_LIBRARY})
target_compile_definitions(grainscale PRIVATE GRAINSCALE_UDUNITS2_XML="${GRAINSCALE_UDUNITS2_XML}")
target_compile_features(grainscale PUBLIC cxx_std_17)
