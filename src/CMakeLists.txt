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


# The material record, its CSV/JSON formats and its SQLite table: compiled once, used by the
# library and by the build step that creates and embeds the shipped database.
add_library(grainscale_material_rows OBJECT
  numeric_format.cpp
  csv.cpp
  sqlite_handles.cpp
  material.cpp
  material_formats.cpp
  material_table.cpp
  lab_data.cpp
  terminal_text.cpp
  validation.cpp
)
set_target_properties(grainscale_material_rows PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(grainscale_material_rows
  PUBLIC ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainscale_material_rows
  PRIVATE grainscale_warnings SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_compile_features(grainscale_material_rows PUBLIC cxx_std_17)

# Host tool: materials_db/{schema.sql,materials.csv} -> validated SQLite database -> C++ bytes.
add_executable(grainscale_embed_materials_db ${PROJECT_SOURCE_DIR}/tools/embed_materials_db.cpp
               $<TARGET_OBJECTS:grainscale_material_rows>)
target_include_directories(grainscale_embed_materials_db PRIVATE ${PROJECT_SOURCE_DIR}/include
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainscale_embed_materials_db PRIVATE grainscale_warnings SQLite::SQLite3)

set(GRAINSCALE_SHIPPED_DB_CPP ${CMAKE_CURRENT_BINARY_DIR}/shipped_materials_db.cpp)
add_custom_command(
  OUTPUT ${GRAINSCALE_SHIPPED_DB_CPP}
  COMMAND grainscale_embed_materials_db ${PROJECT_SOURCE_DIR}/materials_db ${GRAINSCALE_SHIPPED_DB_CPP}
  DEPENDS grainscale_embed_materials_db ${PROJECT_SOURCE_DIR}/materials_db/schema.sql
          ${PROJECT_SOURCE_DIR}/materials_db/materials.csv ${PROJECT_SOURCE_DIR}/materials_db/yield_strength.csv
          ${PROJECT_SOURCE_DIR}/materials_db/surface_energy.csv ${PROJECT_SOURCE_DIR}/materials_db/damping_fits.csv
          ${PROJECT_SOURCE_DIR}/materials_db/restitution.csv ${PROJECT_SOURCE_DIR}/materials_db/fluids.csv
  COMMENT "Building, validating and embedding the shipped materials database"
  VERBATIM)

# The embedded default scene of grainscale plan (compiled in, so it works from any directory).
set(GRAINSCALE_DEFAULT_PLAN_SCENE ${PROJECT_SOURCE_DIR}/examples/paper_example_plan.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GRAINSCALE_DEFAULT_PLAN_SCENE})
file(READ ${GRAINSCALE_DEFAULT_PLAN_SCENE} GRAINSCALE_DEFAULT_PLAN_SCENE_JSON)
set(GRAINSCALE_DEFAULT_PLAN_SCENE_NAME examples/paper_example_plan.json)
configure_file(default_plan_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_plan_scene.cpp @ONLY)

add_library(grainscale
  contact.cpp
  limits.cpp
  collision.cpp
  creep_manifold.cpp
  rk_table.cpp
  collision_report.cpp
  collision_reference.cpp
  master_curve.cpp
  ${GRAINSCALE_MASTER_CURVE_TABLE}
  verlet.cpp
  accuracy.cpp
  small_vector_ops.cpp
  lammps.cpp
  density_profile.cpp
  material_database.cpp
  ${GRAINSCALE_SHIPPED_DB_CPP}
  $<TARGET_OBJECTS:grainscale_material_rows>
  units.cpp
  effects.cpp
  scene.cpp
  resolver.cpp
  similarity.cpp
  matcher.cpp
  plan.cpp
  plan_limits.cpp
  report.cpp
  similarity_report.cpp
  material_reports.cpp
  calibration_report.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_plan_scene.cpp
  calibration.cpp
  calibration_data.cpp
  file_output.cpp
  input_file.cpp
  signal_cleanup.cpp
)
set_source_files_properties(${GRAINSCALE_MASTER_CURVE_TABLE} PROPERTIES HEADER_FILE_ONLY ON)
# Position-independent, so that the Python extension (a shared object, python/) can link it.
set_target_properties(grainscale PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(GRAINSCALE_UDUNITS2_XML "/usr/share/xml/udunits/udunits2.xml" CACHE FILEPATH
    "UDUNITS-2 unit database (UDUNITS2_XML_PATH overrides it at run time)")
add_library(grainscale::grainscale ALIAS grainscale)
target_include_directories(grainscale
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
# grainscale_warnings only while building: the installed static library's link interface names
# the dependencies below (cmake/grainscale-config.cmake.in finds each), not the build's flags.
target_link_libraries(grainscale
  PRIVATE $<BUILD_INTERFACE:grainscale_warnings>
          SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared
          NLopt::nlopt SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_link_libraries(grainscale PRIVATE UDUNITS2::udunits2)  # cmake/FindUDUNITS2.cmake
target_compile_definitions(grainscale PRIVATE GRAINSCALE_UDUNITS2_XML="${GRAINSCALE_UDUNITS2_XML}")
target_compile_features(grainscale PUBLIC cxx_std_17)

# Developer tool (not run by the build): refits materials_db/damping_fits.csv from
# materials_db/restitution.csv (tools/fit_shipped_damping.cpp).
add_executable(grainscale_fit_shipped_damping ${PROJECT_SOURCE_DIR}/tools/fit_shipped_damping.cpp)
target_include_directories(grainscale_fit_shipped_damping PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainscale_fit_shipped_damping PRIVATE grainscale grainscale_warnings)
