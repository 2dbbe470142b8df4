find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(grainscale_test_main OBJECT test_main.cpp)
target_link_libraries(grainscale_test_main PUBLIC Catch2::Catch2)

# grainscale_add_test(NAME): tests/test_NAME.cpp -> executable test_NAME, one CTest case per
# Catch2 test case.
function(grainscale_add_test name)
  add_executable(test_${name} test_${name}.cpp)
  target_link_libraries(test_${name} PRIVATE grainscale::grainscale grainscale_test_main nlohmann_json::nlohmann_json
                        grainscale_warnings Catch2::Catch2)
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${name} PRIVATE
    GRAINSCALE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    GRAINSCALE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
    GRAINSCALE_CLI="$<TARGET_FILE:grainscale_cli>")
  add_dependencies(test_${name} grainscale_cli)
  catch_discover_tests(test_${name} TEST_PREFIX "${name}: ")
endfunction()

grainscale_add_test(contact)
grainscale_add_test(collision)
grainscale_add_test(master_curve)
grainscale_add_test(verlet)
grainscale_add_test(accuracy)
target_link_libraries(test_accuracy PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_accuracy grainscale_cli)
grainscale_add_test(cli_collide)
grainscale_add_test(lammps)
grainscale_add_test(lammps_deck)
grainscale_add_test(simulate_cli)
grainscale_add_test(materials)
# The tests inspect user databases directly (journal mode, a second connection holding a lock).
target_link_libraries(test_materials PRIVATE SQLite::SQLite3)
grainscale_add_test(materials_cli)
target_link_libraries(test_materials_cli PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json)
add_dependencies(test_materials_cli grainscale_cli)
grainscale_add_test(units)
grainscale_add_test(effects)
grainscale_add_test(scene)
grainscale_add_test(similarity)

# Bad scenes: each tests/bad_scenes/NAME.json must exit 2 with NAME.expect's fragment (which
# names the JSON pointer) in the message.
file(GLOB bad_scenes CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad_scenes/*.json)
foreach(scene IN LISTS bad_scenes)
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME "bad_scene: ${name}"
           COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:grainscale_cli> "-DARGS=scale ${scene}"
                   -DEXPECT_RC=2 -DEXPECT_FILE=${CMAKE_CURRENT_SOURCE_DIR}/bad_scenes/${name}.expect
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.cmake)
endforeach()

# Every shipped example runs (table and JSON output).
file(GLOB examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.json)
foreach(scene IN LISTS examples)
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME "example: ${name}" COMMAND grainscale_cli scale ${scene})
  add_test(NAME "example: ${name} --json" COMMAND grainscale_cli scale ${scene} --json)
  add_test(NAME "example: ${name} plan" COMMAND grainscale_cli plan ${scene} --format markdown)
endforeach()
grainscale_add_test(scale_cli)
target_link_libraries(test_scale_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_scale_cli grainscale_cli)
grainscale_add_test(matcher)
grainscale_add_test(plan_cli)
target_compile_definitions(test_plan_cli PRIVATE GRAINSCALE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
grainscale_add_test(calibration)
grainscale_add_test(fit_damping_cli)
target_link_libraries(test_fit_damping_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_fit_damping_cli grainscale_cli)
