find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(grainscale_test_main OBJECT test_main.cpp)
target_link_libraries(grainscale_test_main PUBLIC Catch2::Catch2)

# CTest labels (ctest -L / -LE): `slow` (over about 10 s on an idle machine), `statistical` (a
# chi^2 check of one realisation of a chaotic flow, so tied to the release build's floating-point
# results; .ci/run's asan stage excludes it), `lammps` (runs the lmp executable). A Catch2 test case
# carries its labels as tags "[label:NAME]" (tests/catch_labels.cmake turns them into LABELS);
# other tests get them with set_tests_properties below.
set(grainscale_test_labels slow statistical lammps)
string(JOIN "," grainscale_test_labels_csv ${grainscale_test_labels})

# grainscale_add_test(NAME): tests/test_NAME.cpp -> executable test_NAME, one CTest case per
# Catch2 test case. A case that calls GRAINSCALE_SKIP (tests/skip.hpp) is reported as skipped.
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
  catch_discover_tests(test_${name} TEST_PREFIX "${name}: " PROPERTIES SKIP_REGULAR_EXPRESSION "GRAINSCALE_SKIPPED:")
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/test_${name}_labels.cmake)
  add_custom_command(TARGET test_${name} POST_BUILD
    BYPRODUCTS ${labels_file}
    COMMAND ${CMAKE_COMMAND} -D TEST_EXECUTABLE=$<TARGET_FILE:test_${name}> -D "TEST_PREFIX=${name}: "
            -D "LABELS=${grainscale_test_labels_csv}" -D CTEST_FILE=${labels_file}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/catch_labels.cmake
    VERBATIM)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_${name}_labels_include.cmake
       "if(EXISTS \"${labels_file}\")\n  include(\"${labels_file}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/test_${name}_labels_include.cmake)
endfunction()

grainscale_add_test(contact)
grainscale_add_test(limits)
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
# Database faults: truncated, locked during an import, kill -9 mid-import (the child is the CLI).
grainscale_add_test(database_faults)
target_link_libraries(test_database_faults PRIVATE SQLite::SQLite3)
# Output safety: atomic writes, refusing to overwrite without --force.
grainscale_add_test(output_safety)
# Numerical stress: randomised wide-range parameters through collide and scale (fixed seeds).
grainscale_add_test(numerical_stress)
grainscale_add_test(units)
grainscale_add_test(numeric_format)
grainscale_add_test(effects)
grainscale_add_test(scene)
grainscale_add_test(similarity)
grainscale_add_test(ranking)
target_link_libraries(test_ranking PRIVATE SQLite::SQLite3)
grainscale_add_test(plan_limits)
# Terminal safety: control characters escaped in text output (CLI and the helper).
grainscale_add_test(terminal_text)

# The bad-input corpus (tests/bad_inputs/README.md): every case runs the real CLI and must exit
# with the expected code (2 unless its .expect says "exit N") and print every fragment of its
# .expect file (which names the field, JSON pointer or flag). Each case gets a scratch directory
# that holds its user database.
set(bad_inputs ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs)
set(bad_input_scratch ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs)
function(grainscale_add_bad_input kind name)
  add_test(NAME "bad_input: ${kind}/${name}"
           COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:grainscale_cli> -DEXPECT_RC=2
                   -DEXPECT_FILE=${bad_inputs}/${kind}/${name}.expect -DINPUTS=${bad_inputs}
                   -DSCRATCH=${bad_input_scratch}/${kind}/${name} ${ARGN}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.cmake)
endfunction()
# Scenes: `grainscale scale NAME.json`.
file(GLOB cases CONFIGURE_DEPENDS ${bad_inputs}/scenes/*.json)
foreach(file IN LISTS cases)
  get_filename_component(name ${file} NAME_WE)
  grainscale_add_bad_input(scenes ${name} "-DARGS=scale ${file}")
endforeach()
# Material imports: a user database with one seed row, then `materials import NAME.csv|json`;
# afterwards the database must still hold exactly the seed row (all rows or none).
set(seed_db "materials --db @DIR@/user.db")
file(GLOB cases CONFIGURE_DEPENDS ${bad_inputs}/imports/*.csv ${bad_inputs}/imports/*.json)
foreach(file IN LISTS cases)
  get_filename_component(name ${file} NAME_WE)
  get_filename_component(ext ${file} LAST_EXT)
  grainscale_add_bad_input(imports ${name}
    "-DBEFORE_ARGS=${seed_db} add --name seed --category polymer --youngs 3e9 --poisson 0.37 --density 1190 --source fixture"
    "-DARGS=${seed_db} import ${file}"
    "-DAFTER_ARGS=${seed_db} list --origin user --json" "-DAFTER_EXPECT=\"count\": 1")
endforeach()
# Flag sets: NAME.args holds the arguments of one grainscale run.
file(GLOB cases CONFIGURE_DEPENDS ${bad_inputs}/flags/*.args)
foreach(file IN LISTS cases)
  get_filename_component(name ${file} NAME_WE)
  grainscale_add_bad_input(flags ${name} -DARGS_FILE=${file})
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

# The installable package (cmake/install.cmake): `cmake --install` into a prefix inside the build
# tree, then a fresh project (tests/package_consumer/, one source file) configured, built and run
# against it with find_package(grainscale CONFIG REQUIRED), the way fmt's find-package test works.
# Not in sanitizer builds: the installed library would carry the instrumentation into the consumer;
# the release build is the one whose package is checked.
if(NOT GRAINSCALE_SANITIZE)
  set(package_prefix ${CMAKE_CURRENT_BINARY_DIR}/package_prefix)
  add_test(NAME "package: cmake --install into a prefix"
           COMMAND ${CMAKE_COMMAND} -D BUILD_DIR=${PROJECT_BINARY_DIR} -D PREFIX=${package_prefix} -D CONFIG=$<CONFIG>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/install.cmake)
  set_tests_properties("package: cmake --install into a prefix" PROPERTIES FIXTURES_SETUP grainscale_package)
  set(consumer_options -DCMAKE_PREFIX_PATH=${package_prefix} -DEXPECTED_PREFIX=${package_prefix}
      -DEXPECTED_VERSION=${PROJECT_VERSION} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DCMAKE_BUILD_TYPE=$<CONFIG>)
  add_test(NAME "package: find_package(grainscale) from a fresh project builds and runs"
           COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer
                   ${CMAKE_CURRENT_BINARY_DIR}/package_consumer
                   --build-generator ${CMAKE_GENERATOR} --build-makeprogram ${CMAKE_MAKE_PROGRAM}
                   --build-options ${consumer_options}
                   --test-command package_consumer)
  set_tests_properties("package: find_package(grainscale) from a fresh project builds and runs" PROPERTIES
                       FIXTURES_REQUIRED grainscale_package PASS_REGULAR_EXPRESSION "package consumer: ok")
endif()
# The include graph points only down the layers (scripts/check_include_layers.sh, issue 14).
add_test(NAME include_layers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_include_layers.sh ${PROJECT_SOURCE_DIR})
# The one range check and InputError::field() (include/grainscale/validation.hpp).
grainscale_add_test(validation)
