# The bit-identity probes of the fixed-point scalar (issue 13): a probe is a small program whose
# output in fixed point must be the same bytes whatever compiler, optimisation level and CPU
# built it. forgetwin_probe_variants() builds a probe's sources outside CMake's toolchain with
# GCC -O0 and -O2, Clang -O2 and aarch64 GCC -O2 (run under qemu-user), and adds one test per
# build comparing its output with the golden file. Only in the release build (the sanitizer
# build's flags are not the probes' business).
#
# forgetwin_probe_variants(PROBE name SOURCES src... FLAGS flag... DEPENDS file... ARGS arg...
#                          [TARGETS target...] [LABELS label...])
#   PROBE    the program's name; variant V is built as <binary dir>/<name>-V/<name>
#   SOURCES  every source it needs (no library: each compiler builds everything)
#   FLAGS    the flags every variant shares (include paths, definitions, -std)
#   DEPENDS  headers and data whose change rebuilds the variants
#   ARGS     the probe's arguments; the test is `<runner> <probe> ARGS` and passes on exit 0
#   TARGETS  targets to build first (e.g. the generated message headers)
#   LABELS   the tests' labels (default verification;bit-identity; aarch64 adds aarch64)
# The test of variant V is <name without "forge-" and with _ for ->_V, e.g. fixed_golden_gcc-O0.
find_program(FORGETWIN_CLANGXX NAMES clang++ clang++-14)
find_program(FORGETWIN_AARCH64_GXX aarch64-linux-gnu-g++)
find_program(FORGETWIN_QEMU_AARCH64 qemu-aarch64)

# The project's determinism flags (no contraction, no fast math) on every variant; warnings are
# the main build's business (Clang 14 is stricter about sign conversions than the code is
# written for).
set(FORGETWIN_PROBE_COMMON_FLAGS -std=c++20 -ffp-contract=off -fno-fast-math -pthread)

function(forgetwin_probe_variants)
  cmake_parse_arguments(ARG "" "PROBE" "SOURCES;FLAGS;DEPENDS;ARGS;TARGETS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS verification bit-identity)
  endif()
  string(REGEX REPLACE "^forge-" "" test_stem ${ARG_PROBE})
  string(REPLACE "-" "_" test_stem ${test_stem})

  # variant(NAME COMPILER "FLAGS" [RUNNER...]): one build and its test.
  function(forgetwin_probe_variant name compiler flags)
    set(exe ${CMAKE_CURRENT_BINARY_DIR}/${ARG_PROBE}-${name}/${ARG_PROBE})
    separate_arguments(variant_flags UNIX_COMMAND "${flags}")
    add_custom_command(OUTPUT ${exe}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/${ARG_PROBE}-${name}
      COMMAND ${compiler} ${FORGETWIN_PROBE_COMMON_FLAGS} ${ARG_FLAGS} ${variant_flags}
              ${ARG_SOURCES} -o ${exe}
      DEPENDS ${ARG_SOURCES} ${ARG_DEPENDS}
      COMMENT "${ARG_PROBE} with ${compiler} ${flags}" VERBATIM)
    add_custom_target(${ARG_PROBE}-${name} ALL DEPENDS ${exe})
    if(ARG_TARGETS)
      add_dependencies(${ARG_PROBE}-${name} ${ARG_TARGETS})
    endif()
    add_test(NAME ${test_stem}_${name} COMMAND ${ARGN} ${exe} ${ARG_ARGS})
    set_tests_properties(${test_stem}_${name} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 600)
  endfunction()

  forgetwin_probe_variant(gcc-O0 ${CMAKE_CXX_COMPILER} "-O0 -march=x86-64-v2 -Wno-psabi")
  forgetwin_probe_variant(gcc-O2 ${CMAKE_CXX_COMPILER} "-O2 -march=x86-64-v2 -Wno-psabi")
  if(FORGETWIN_CLANGXX)
    forgetwin_probe_variant(clang-O2 ${FORGETWIN_CLANGXX} "-O2 -march=x86-64-v2 -Wno-psabi")
  else()
    message(WARNING "clang++ not found: ${test_stem}_clang-O2 is not built (scripts/setup.sh)")
  endif()
  if(FORGETWIN_AARCH64_GXX AND FORGETWIN_QEMU_AARCH64)
    # Static, so that qemu needs no aarch64 sysroot at run time.
    forgetwin_probe_variant(aarch64-O2 ${FORGETWIN_AARCH64_GXX} "-O2 -static -Wno-psabi"
      ${FORGETWIN_QEMU_AARCH64})
    set_tests_properties(${test_stem}_aarch64-O2 PROPERTIES LABELS "${ARG_LABELS};aarch64")
  else()
    message(WARNING "aarch64-linux-gnu-g++ or qemu-aarch64 not found: ${test_stem}_aarch64-O2 "
      "is not built (scripts/setup.sh installs g++-aarch64-linux-gnu and qemu-user)")
  endif()
endfunction()
