# --- presslog (replay/presslog): CSV reader, message conversion, LCM logs, forge-log-convert ---
forgetwin_add_test(NAME test_presslog SOURCES presslog_test.cpp
  LIBS ft_presslog lcm_transport forgetwin_strict GTest::gmock LABELS unit)
forgetwin_add_test(NAME test_forge_log_convert SOURCES forge_log_convert_test.cpp
  LIBS ft_presslog forgetwin_strict GTest::gmock LABELS integration)
target_compile_definitions(test_forge_log_convert PRIVATE
  FORGE_LOG_CONVERT="$<TARGET_FILE:forge-log-convert>")
add_dependencies(test_forge_log_convert forge-log-convert)
forgetwin_add_test(NAME test_forge_log_synth SOURCES forge_log_synth_test.cpp
  LIBS ft_presslog forgetwin_strict GTest::gmock LABELS integration)
target_compile_definitions(test_forge_log_synth PRIVATE
  FORGE_LOG_SYNTH="$<TARGET_FILE:forge-log-synth>")
add_dependencies(test_forge_log_synth forge-log-synth)
# --- end presslog ---
# --- calibrate (replay/calibrate): flow-curve reader, flow-law fits, TOML block, forge-calibrate ---
forgetwin_add_test(NAME test_calibrate SOURCES calibrate_test.cpp
  LIBS ft_calibrate forgetwin_strict LABELS unit)
target_compile_definitions(test_calibrate PRIVATE
  FORGE_CALIBRATE="$<TARGET_FILE:forge-calibrate>")
add_dependencies(test_calibrate forge-calibrate)
forgetwin_add_test(NAME test_cross_validation SOURCES cross_validation_test.cpp
  LIBS ft_calibrate ft_case forgetwin_strict LABELS unit)
target_compile_definitions(test_cross_validation PRIVATE
  FORGE_CALIBRATE="$<TARGET_FILE:forge-calibrate>")
add_dependencies(test_cross_validation forge-calibrate)
# --- end calibrate ---
# --- forge_replay (replay/forge_replay): the twin replayed over press logs, accuracy, report ---
forgetwin_add_test(NAME test_forge_replay SOURCES forge_replay_test.cpp
  LIBS ft_replay ft_presslog ft_case forgetwin_strict LABELS verification)
forgetwin_add_test(NAME test_fixed_golden_replay SOURCES fixed_golden_replay_test.cpp
  LIBS ft_replay ft_presslog ft_case forgetwin_strict LABELS unit)
# The same golden from forge-replay-golden (replay_golden_main.cpp), the replay without LCM's
# library and SUNDIALS: linked with this build's libraries (replay_golden_this_build), and built
# from the sources by each compiler of cmake/BitIdentityProbes.cmake, aarch64 included.
set(REPLAY_GOLDEN_ARGS
  --case ${PROJECT_SOURCE_DIR}/cases/axial-673K-2.54mm_s-tabulated-fixed.toml
  --log ${PROJECT_SOURCE_DIR}/tests/data/press-logs/axial-7075-673K-2.54mm_s.csv --until 2
  --compare ${PROJECT_SOURCE_DIR}/tests/golden/replay-673K-first2s-fixed-predictions.csv)
add_executable(forge-replay-golden replay_golden_main.cpp)
target_link_libraries(forge-replay-golden PRIVATE ft_replay ft_case forgetwin_strict)
add_test(NAME replay_golden_this_build COMMAND forge-replay-golden ${REPLAY_GOLDEN_ARGS})
set_tests_properties(replay_golden_this_build PROPERTIES LABELS verification TIMEOUT 300)
if(NOT FORGETWIN_SANITIZE)
  # The probe's headers from outside the project, each under its own root, so that no host
  # system header reaches the aarch64 compiler (-isystem /usr/include would).
  set(REPLAY_GOLDEN_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/replay-golden-include)
  file(MAKE_DIRECTORY ${REPLAY_GOLDEN_INCLUDE})
  find_path(FORGETWIN_TOML_ROOT toml++/toml.h REQUIRED)
  find_path(FORGETWIN_JSON_ROOT nlohmann/json.hpp REQUIRED)
  file(CREATE_LINK ${LCM_INCLUDE_DIR}/lcm ${REPLAY_GOLDEN_INCLUDE}/lcm SYMBOLIC)
  file(CREATE_LINK ${FORGETWIN_TOML_ROOT}/toml++ ${REPLAY_GOLDEN_INCLUDE}/toml++ SYMBOLIC)
  file(CREATE_LINK ${FORGETWIN_JSON_ROOT}/nlohmann ${REPLAY_GOLDEN_INCLUDE}/nlohmann SYMBOLIC)
  get_target_property(REPLAY_GOLDEN_EIGEN Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  set(REPLAY_GOLDEN_SOURCES tests/replay/replay_golden_main.cpp
    solver/core/reference_model.cpp solver/core/thread_team.cpp
    solver/explicit/tlsph.cpp solver/explicit/ulsph.cpp
    solver/implicit/quasi_static.cpp solver/implicit/supernodal_ldlt.cpp
    solver/heat/thermal.cpp solver/press/press_model.cpp solver/scalar/model_units.cpp
    solver/sim/case.cpp solver/sim/material_toml.cpp
    twin/input_validator.cpp twin/ram_filter.cpp twin/stroke_tracker.cpp twin/field_sampler.cpp
    twin/cycle_timing.cpp twin/estimator.cpp twin/twin_model.cpp twin/twin_core.cpp
    replay/presslog/csv_reader.cpp replay/forge_replay/replay_run.cpp
    replay/forge_replay/outputs.cpp replay/forge_replay/accuracy.cpp)
  list(TRANSFORM REPLAY_GOLDEN_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
  file(GLOB_RECURSE REPLAY_GOLDEN_HEADERS ${PROJECT_SOURCE_DIR}/solver/*.hpp
    ${PROJECT_SOURCE_DIR}/twin/*.hpp ${PROJECT_SOURCE_DIR}/replay/*.hpp)
  forgetwin_probe_variants(PROBE forge-replay-golden SOURCES ${REPLAY_GOLDEN_SOURCES}
    FLAGS -I${PROJECT_SOURCE_DIR} -isystem ${REPLAY_GOLDEN_INCLUDE} -isystem ${REPLAY_GOLDEN_EIGEN}
      -isystem ${PROJECT_BINARY_DIR}/msgs/lcmtypes -fno-strict-aliasing
      -DFORGETWIN_WITHOUT_SUNDIALS
    DEPENDS ${REPLAY_GOLDEN_HEADERS} ${PROJECT_SOURCE_DIR}/tests/support/golden_text.hpp
    TARGETS ft_msgs_gen
    ARGS ${REPLAY_GOLDEN_ARGS})
  # Without SUNDIALS a case whose heat may take the CVODE path is refused, naming the case.
  add_test(NAME replay_golden_without_sundials_refuses_cvode
    COMMAND ${CMAKE_CURRENT_BINARY_DIR}/forge-replay-golden-gcc-O2/forge-replay-golden
      --case ${PROJECT_SOURCE_DIR}/cases/axial-673K-2.54mm_s-tabulated-implicit.toml
      --log ${PROJECT_SOURCE_DIR}/tests/data/press-logs/axial-7075-673K-2.54mm_s.csv --until 2)
  set_tests_properties(replay_golden_without_sundials_refuses_cvode PROPERTIES
    LABELS verification TIMEOUT 300 PASS_REGULAR_EXPRESSION
    "tabulated-implicit.toml: thermal: config path .* this build has no SUNDIALS")
endif()
# The estimator on the validation logs (issue 14): the frictionless check (verification) and the
# issue's targets on every log (EstimatorValidationLong: long).
forgetwin_add_test(NAME test_estimator_validation SOURCES estimator_validation_test.cpp
  LIBS ft_replay ft_presslog ft_case forgetwin_strict LABELS verification)
forgetwin_add_test(NAME test_forge_replay_cli SOURCES forge_replay_cli_test.cpp
  LIBS forgetwin_strict GTest::gmock LABELS integration)
target_compile_definitions(test_forge_replay_cli PRIVATE
  FORGE_REPLAY="$<TARGET_FILE:forge-replay>")
add_dependencies(test_forge_replay_cli forge-replay)
# Benchmark (its source sits with the other benchmarks in tests/bench/): the whole 673 K replay.
forgetwin_add_benchmark(NAME bench_replay SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/replay_bench.cpp
  LIBS ft_replay ft_case forgetwin_strict
  SMOKE_ARGS --benchmark_filter=BM_Replay673K/1/ --benchmark_min_time=0.001)
target_compile_definitions(bench_replay PRIVATE FORGETWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# --- end forge_replay ---
