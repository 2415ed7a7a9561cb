# Tests mirror the source tree. Every test binary links the heap guard (tests/support), which
# interposes operator new/delete and malloc/free so that a test can prove a loop allocation-free.
add_library(ft_heap_guard STATIC support/heap_guard.cpp)
target_include_directories(ft_heap_guard PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_heap_guard PUBLIC forgetwin_strict GTest::gtest)

# forgetwin_add_test(NAME n SOURCES s... [LIBS l...] [LABELS unit|verification|integration|long]
#                    [TIMEOUT seconds])
# Test suites whose name ends in "Long" (e.g. PressModelLong) get the label `long` instead: the
# fine resolutions and big cases that CI leaves out (ctest -L long runs them).
function(forgetwin_add_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} ft_heap_guard GTest::gtest_main)
  target_compile_definitions(${ARG_NAME} PRIVATE
    FORGETWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FORGETWIN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  # The sanitizer build runs no `verification` test (scripts/test.sh: long numerical runs of code
  # the unit tests cover), so it does not build their binaries either (`ninja <name>` still can).
  if(FORGETWIN_SANITIZE AND ARG_LABELS STREQUAL "verification")
    set_target_properties(${ARG_NAME} PROPERTIES EXCLUDE_FROM_ALL TRUE)
    return()
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${ARG_NAME}
    TEST_FILTER "-*Long.*"
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(${ARG_NAME}
    TEST_FILTER "*Long.*"
    PROPERTIES LABELS long TIMEOUT 3600
    DISCOVERY_TIMEOUT 60)
endfunction()

# forgetwin_add_benchmark(NAME n SOURCES s... [LIBS l...] [SMOKE_ARGS a...]): a Google Benchmark
# binary, also run once on a tiny size under the bench-smoke label so that it cannot rot.
# With FORGETWIN_BENCHMARKS off (the sanitizer build) the target still exists, so that callers
# may set its properties, but it is not built and has no smoke test.
function(forgetwin_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;SMOKE_ARGS" ${ARGN})
  if(NOT FORGETWIN_BENCHMARKS)
    add_executable(${ARG_NAME} EXCLUDE_FROM_ALL ${ARG_SOURCES})
    target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} benchmark::benchmark)
    return()
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  add_test(NAME ${ARG_NAME}_smoke COMMAND ${ARG_NAME} ${ARG_SMOKE_ARGS})
  set_tests_properties(${ARG_NAME}_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)
endfunction()

foreach(dir support solver msgs twin replay monitor bench fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
