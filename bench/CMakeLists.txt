add_executable(bench_collision bench_collision.cpp)
target_link_libraries(bench_collision PRIVATE grainscale::grainscale grainscale_warnings)
target_compile_definitions(bench_collision PRIVATE
  GRAINSCALE_REFERENCE_CSV="${PROJECT_SOURCE_DIR}/tests/data/collision_reference.csv")
# The baseline inside bench_collision calls CVODE directly.
target_link_libraries(bench_collision PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                      SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)

add_executable(bench_accuracy bench_accuracy.cpp)
target_link_libraries(bench_accuracy PRIVATE grainscale::grainscale grainscale_warnings)
target_include_directories(bench_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/src)

add_executable(bench_plan bench_plan.cpp)
target_link_libraries(bench_plan PRIVATE grainscale::grainscale grainscale_warnings)
target_compile_definitions(bench_plan PRIVATE GRAINSCALE_CLI="$<TARGET_FILE:grainscale_cli>"
                           GRAINSCALE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(bench_plan grainscale_cli)
