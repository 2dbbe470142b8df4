add_library(grainscale
  numeric_format.cpp
  contact.cpp
  collision.cpp
  small_vector_ops.cpp
  lammps.cpp
  density_profile.cpp
)
add_library(grainscale::grainscale ALIAS grainscale)
target_include_directories(grainscale
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainscale
  PRIVATE grainscale_warnings
          SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared
          NLopt::nlopt SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_compile_features(grainscale PUBLIC cxx_std_17)
