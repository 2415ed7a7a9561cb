# The heap guard's own tests (the guard itself is ft_heap_guard, built in tests/CMakeLists.txt).
forgetwin_add_test(NAME test_heap_guard SOURCES heap_guard_test.cpp LIBS Eigen3::Eigen LABELS unit)
