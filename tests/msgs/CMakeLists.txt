# tests/msgs: the LCM types of msgs/ (encode/decode round trips, fingerprints, no allocation).
forgetwin_add_test(NAME test_msgs SOURCES msgs_test.cpp LIBS ft_msgs forgetwin_strict
  LABELS unit)
