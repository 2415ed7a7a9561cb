# replay/: replaying logged press data, accuracy checks, calibration.
