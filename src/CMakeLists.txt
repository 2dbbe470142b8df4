# Build-time tool: writes the master curve table (see include/grainscale/master_curve.hpp).
add_executable(grainscale_master_curve_generator
  master_curve_generator.cpp
  collision_reference.cpp
  numeric_format.cpp
)
target_include_directories(grainscale_master_curve_generator PRIVATE
  ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainscale_master_curve_generator PRIVATE grainscale_warnings
  SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared Threads::Threads)
set(GRAINSCALE_MASTER_CURVE_TABLE ${CMAKE_CURRENT_BINARY_DIR}/master_curve_table.inc)
add_custom_command(
  OUTPUT ${GRAINSCALE_MASTER_CURVE_TABLE}
  COMMAND grainscale_master_curve_generator ${GRAINSCALE_MASTER_CURVE_TABLE}
  DEPENDS grainscale_master_curve_generator
  COMMENT "Generating the master curve table (reference CVODE solves at Chebyshev nodes)"
  VERBATIM)

add_library(grainscale
  numeric_format.cpp
  contact.cpp
  collision.cpp
  collision_reference.cpp
  master_curve.cpp
  ${GRAINSCALE_MASTER_CURVE_TABLE}
  verlet.cpp
  accuracy.cpp
  small_vector_ops.cpp
)
set_source_files_properties(${GRAINSCALE_MASTER_CURVE_TABLE} PROPERTIES HEADER_FILE_ONLY ON)
add_library(grainscale::grainscale ALIAS grainscale)
target_include_directories(grainscale
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(grainscale
  PRIVATE grainscale_warnings
          SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared
          NLopt::nlopt SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_compile_features(grainscale PUBLIC cxx_std_17)
