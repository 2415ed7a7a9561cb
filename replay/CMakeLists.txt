# replay/: replaying logged press data, accuracy checks, calibration.
add_subdirectory(presslog)
add_subdirectory(calibrate)
add_subdirectory(forge_replay)
