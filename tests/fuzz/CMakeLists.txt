# --- fuzzing (issue 17): libFuzzer targets, their seed corpora and their regression inputs ---
# Each target is one LLVMFuzzerTestOneInput in tests/fuzz/fuzz_<name>.cpp. Two builds of each:
#   test_fuzz_<name>   every build: a GoogleTest that runs the target on every committed input
#                      (corpus/<name>/ and regressions/<name>/, the crashes found and fixed), so
#                      that a normal CTest run (release and asan) replays them; label unit;
#   fuzz_<name>        with FORGETWIN_FUZZ (clang; preset `fuzz`): the libFuzzer program, and a
#                      CTest `fuzz_smoke_<name>` running it for FORGETWIN_FUZZ_SMOKE_SECONDS (30)
#                      from the seed corpus with a fixed libFuzzer seed (so that a CI run is
#                      reproducible; the 10-minute campaigns of the notes use random seeds; new
#                      inputs go to the build tree, never the sources);
#                      label fuzz-smoke.
set(FUZZ_TARGETS press_csv case_toml material_toml lcm_log twin_measurement twin_messages)
set(FUZZ_LIBS_press_csv ft_presslog)
set(FUZZ_LIBS_case_toml ft_case)
set(FUZZ_LIBS_material_toml ft_case)
set(FUZZ_LIBS_lcm_log ft_presslog)
set(FUZZ_LIBS_twin_measurement ft_twin ft_case)
set(FUZZ_LIBS_twin_messages ft_monitor)
set(FORGETWIN_FUZZ_SMOKE_SECONDS 30 CACHE STRING "Seconds each fuzz-smoke test fuzzes")

if(FORGETWIN_FUZZ)
  add_custom_target(fuzz)
endif()
foreach(name IN LISTS FUZZ_TARGETS)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  forgetwin_add_test(NAME test_fuzz_${name}
    SOURCES fuzz_${name}.cpp replay_inputs_test.cpp
    LIBS ${FUZZ_LIBS_${name}} forgetwin_strict LABELS unit)
  target_compile_definitions(test_fuzz_${name} PRIVATE
    FUZZ_SUITE=FuzzInputs_${name} FUZZ_CORPUS_DIR="${corpus}" FUZZ_REGRESSIONS_DIR="${regressions}")
  if(FORGETWIN_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${FUZZ_LIBS_${name}} forgetwin_strict)
    target_compile_definitions(fuzz_${name} PRIVATE FORGETWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz fuzz_${name})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
    file(MAKE_DIRECTORY ${work}/corpus ${work}/artifacts)
    set(inputs ${corpus})
    if(EXISTS ${regressions})
      list(APPEND inputs ${regressions})
    endif()
    add_test(NAME fuzz_smoke_${name}
      COMMAND fuzz_${name} -seed=1 -max_total_time=${FORGETWIN_FUZZ_SMOKE_SECONDS} -rss_limit_mb=2048
        -timeout=60 -artifact_prefix=${work}/artifacts/ -print_final_stats=1
        ${work}/corpus ${inputs})
    set_tests_properties(fuzz_smoke_${name} PROPERTIES LABELS fuzz-smoke
      TIMEOUT 300)
  endif()
endforeach()
# --- end fuzzing ---
