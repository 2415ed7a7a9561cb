# --- twin (twin/): validation, ram filter, strokes, fields, the core, the LCM node, forge-twin ---
set(TWIN_TEST_LIBS ft_twin ft_presslog ft_case forgetwin_strict)
forgetwin_add_test(NAME test_twin_validator SOURCES input_validator_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_ram_filter SOURCES ram_filter_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_stroke_tracker SOURCES stroke_tracker_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_field_sampler SOURCES field_sampler_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_cycle_timing SOURCES cycle_timing_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_core SOURCES twin_core_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_estimator SOURCES estimator_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_model SOURCES twin_model_test.cpp
  LIBS ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_node SOURCES twin_node_test.cpp
  LIBS ft_twin_node ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_twin_checkpoint SOURCES checkpoint_test.cpp
  LIBS ft_twin_node ${TWIN_TEST_LIBS} LABELS unit)
# Makes its own private network namespace for udpm (skips where it cannot).
forgetwin_add_test(NAME test_twin_node_udpm SOURCES twin_node_udpm_test.cpp
  LIBS ft_twin_node ${TWIN_TEST_LIBS} LABELS unit)
forgetwin_add_test(NAME test_forge_twin_cli SOURCES forge_twin_cli_test.cpp
  LIBS forgetwin_strict GTest::gmock LABELS integration)
target_compile_definitions(test_forge_twin_cli PRIVATE FORGE_TWIN="$<TARGET_FILE:forge-twin>")
add_dependencies(test_forge_twin_cli forge-twin)

# Live test with lcm-logplayer / lcm-logger in a private network namespace (exit 77: skipped).
add_executable(twin_live_check twin_live_check.cpp)
target_link_libraries(twin_live_check PRIVATE ft_twin ft_presslog ft_case lcm_transport
  forgetwin_strict)
add_test(NAME twin_live_lcm_tools
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/twin_live_test.sh
    $<TARGET_FILE:forge-twin> $<TARGET_FILE:forge-log-convert> $<TARGET_FILE:twin_live_check>
    ${CMAKE_CURRENT_SOURCE_DIR}/data/twin-673K.toml
    ${PROJECT_SOURCE_DIR}/tests/data/press-logs/axial-7075-673K-2.54mm_s.csv
    ${CMAKE_CURRENT_BINARY_DIR}/live)
set_tests_properties(twin_live_lcm_tools PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
# Restart: forge-twin killed with SIGKILL mid-stroke and resumed (issue 17), same namespace rule.
add_test(NAME twin_restart_sigkill
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/twin_restart_test.sh
    $<TARGET_FILE:forge-twin> $<TARGET_FILE:forge-log-convert> $<TARGET_FILE:twin_live_check>
    ${CMAKE_CURRENT_SOURCE_DIR}/data/twin-673K.toml
    ${PROJECT_SOURCE_DIR}/cases/axial-673K-2.54mm_s-tabulated.toml
    ${PROJECT_SOURCE_DIR}/tests/data/press-logs/axial-7075-673K-2.54mm_s.csv
    ${CMAKE_CURRENT_BINARY_DIR}/restart)
set_tests_properties(twin_restart_sigkill PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
# Flood: 10x the 673 K log's 100 Hz for 30 s into the README's twin case (label long: about 35 s
# of both cores each): 1000 messages a second 1 ms of press time apart (a DAQ sending 10x as
# often), and 10 ms apart (a backlog arriving 10x fast: the twin cannot keep up and LCM's queue
# drops, counted).
foreach(flood IN ITEMS rate speed)
  set(press_period 0)
  if(flood STREQUAL "speed")
    set(press_period 0.01)
  endif()
  add_test(NAME twin_flood_10x_${flood}_long
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/twin_flood_test.sh
      $<TARGET_FILE:forge-twin> $<TARGET_FILE:twin_live_check>
      ${PROJECT_SOURCE_DIR}/cases/axial-673K-2.54mm_s-tabulated-implicit.toml 1000
      ${CMAKE_CURRENT_BINARY_DIR}/flood-${flood} ${press_period})
  set_tests_properties(twin_flood_10x_${flood}_long PROPERTIES
    LABELS long SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
# Soak (label long): 10,000 strokes of the nominal log with the faulty one every 10th, through
# TwinNode on memq; then 1,000 strokes ending just below 2^62 us, whose strokes must hash the same.
# The test case at 2 particles across (tests/twin/data/twin-673K-2across.toml): the 4-across one
# takes 0.27 s a stroke (45 minutes for 10,000), the README's twin case 1.15 s (3.2 hours).
add_executable(twin_soak twin_soak.cpp)
target_link_libraries(twin_soak PRIVATE ft_twin_node ft_presslog ft_case forgetwin_strict)
set(SOAK_ARGS ${CMAKE_CURRENT_SOURCE_DIR}/data/twin-673K-2across.toml
  ${PROJECT_SOURCE_DIR}/tests/data/press-logs/axial-7075-673K-2.54mm_s.csv
  ${PROJECT_SOURCE_DIR}/tests/data/press-logs/axial-7075-673K-2.54mm_s-faulty.csv)
add_test(NAME twin_soak_10000_strokes_long
  COMMAND twin_soak ${SOAK_ARGS} ${CMAKE_CURRENT_BINARY_DIR}/soak.lcmlog 10000 10 0
    write:${CMAKE_CURRENT_BINARY_DIR}/soak-hashes.txt)
# 2^62 - 1000 x 10 s - 10 s: the last stroke ends 14 s before 2^62 us (the validator's limit).
add_test(NAME twin_soak_near_2_62_long
  COMMAND twin_soak ${SOAK_ARGS} ${CMAKE_CURRENT_BINARY_DIR}/soak-2-62.lcmlog 1000 10
    4611686008417387904 compare:${CMAKE_CURRENT_BINARY_DIR}/soak-hashes.txt)
set_tests_properties(twin_soak_10000_strokes_long PROPERTIES LABELS long TIMEOUT 1800
  FIXTURES_SETUP soak_hashes)
set_tests_properties(twin_soak_near_2_62_long PROPERTIES LABELS long TIMEOUT 600
  FIXTURES_REQUIRED soak_hashes)
add_custom_target(twin_live_test_deps DEPENDS forge-twin forge-log-convert twin_live_check)

# Benchmark (its source sits with the other benchmarks in tests/bench/).
forgetwin_add_benchmark(NAME bench_twin SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/twin_bench.cpp
  LIBS ft_twin_node ft_presslog ft_case forgetwin_strict
  SMOKE_ARGS "--benchmark_filter=BM_TwinCycle/100/|BM_TwinGap/0/100000")
if(TARGET bench_twin)  # benchmarks are off in the sanitizer build
  target_compile_definitions(bench_twin PRIVATE FORGETWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# --- end twin ---
