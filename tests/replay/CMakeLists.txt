# --- presslog (replay/presslog): CSV reader, message conversion, LCM logs, forge-log-convert ---
forgetwin_add_test(NAME test_presslog SOURCES presslog_test.cpp
  LIBS ft_presslog lcm_transport forgetwin_strict GTest::gmock LABELS unit)
forgetwin_add_test(NAME test_forge_log_convert SOURCES forge_log_convert_test.cpp
  LIBS ft_presslog forgetwin_strict GTest::gmock LABELS integration)
target_compile_definitions(test_forge_log_convert PRIVATE
  FORGE_LOG_CONVERT="$<TARGET_FILE:forge-log-convert>")
add_dependencies(test_forge_log_convert forge-log-convert)
# --- end presslog ---
# --- calibrate (replay/calibrate): flow-curve reader, flow-law fits, TOML block, forge-calibrate ---
forgetwin_add_test(NAME test_calibrate SOURCES calibrate_test.cpp
  LIBS ft_calibrate forgetwin_strict LABELS unit)
target_compile_definitions(test_calibrate PRIVATE
  FORGE_CALIBRATE="$<TARGET_FILE:forge-calibrate>")
add_dependencies(test_calibrate forge-calibrate)
# --- end calibrate ---
