# Bad input, systematically (docs/bad_input.md): one fuzz entry per reader of user files, the
# corpus replay that ctest runs in every build, and the libFuzzer binaries (HPMSEIS_FUZZ=ON).
add_library(hpmseis_fuzz_entries entries.cpp)
target_link_libraries(hpmseis_fuzz_entries PUBLIC hpmseis_core
                      PRIVATE hpmseis_scene hpmseis_geometry hpmseis_warnings)

add_executable(fuzz_replay replay.cpp)
target_link_libraries(fuzz_replay PRIVATE hpmseis_fuzz_entries hpmseis_warnings)

set(FUZZ_TARGETS scene profile gmsh)
if(HPMSEIS_FUZZ)
  foreach(t IN LISTS FUZZ_TARGETS)
    add_executable(fuzz_${t} libfuzzer_main.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE HPMSEIS_FUZZ_ENTRY=${t})
    target_link_libraries(fuzz_${t} PRIVATE hpmseis_fuzz_entries hpmseis_warnings)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The regression test: every committed input (seeds, minimised fuzz finds, regression-* files
# of fixed crashes) must be accepted or refused with an InputError, each within 10 s of CPU time
# (replay.cpp: CPU, not wall time, so a busy machine does not fail it; the slowest takes 0.16 s).
if(HPMSEIS_BUILD_TESTS)
  cmake_language(DEFER CALL hpmseis_require_test_timeouts)
  foreach(t IN LISTS FUZZ_TARGETS)
    add_test(NAME fuzz.corpus_${t}
             COMMAND fuzz_replay ${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz.corpus_${t} PROPERTIES LABELS fuzz TIMEOUT 300
                         ENVIRONMENT OMP_WAIT_POLICY=passive)
  endforeach()
endif()
