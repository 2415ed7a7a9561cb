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
