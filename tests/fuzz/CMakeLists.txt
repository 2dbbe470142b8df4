# libFuzzer targets (GRAINSCALE_FUZZ=ON, clang only; `cmake --preset fuzz`). Each target fuzzes one
# input path against the contract in fuzz_contract.hpp. Seed corpora: corpus/<target>/.
# Run one:   build/fuzz/tests/fuzz/fuzz_scene -max_total_time=60 -timeout=10 NEW_DIR tests/fuzz/corpus/scene
# (libFuzzer adds what it finds to the first directory; keep the committed corpus as the second.)
set(GRAINSCALE_FUZZ_TARGETS scene materials units collision)
foreach(name IN LISTS GRAINSCALE_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE grainscale::grainscale grainscale_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# Replays each committed corpus (no mutation): a crash that was fixed stays fixed.
enable_testing()
foreach(name IN LISTS GRAINSCALE_FUZZ_TARGETS)
  add_test(NAME "fuzz corpus: ${name}"
           COMMAND fuzz_${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endforeach()
