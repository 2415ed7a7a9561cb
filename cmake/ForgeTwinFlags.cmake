# Compiler flags for reproducible numbers (see ../shared/BUILD-NOTES.md, "Determinism"):
# a pinned baseline target, no contraction into FMA, never fast-math.
#
# FORGETWIN_ARCH picks the instruction set at build time (never -march=native): the default
# x86-64-v2 (SSE4.2) runs on every x86-64 server of the last decade; "x86-64-v3-nofma" is AVX2
# without FMA (-mno-fma keeps Eigen's explicit multiply-adds out too), for the solver's 32-byte
# lanes in one register instead of two.
set(FORGETWIN_ARCH "x86-64-v2" CACHE STRING
  "Instruction set of the build: x86-64-v2 (default) or x86-64-v3-nofma (AVX2, no FMA)")
set_property(CACHE FORGETWIN_ARCH PROPERTY STRINGS x86-64-v2 x86-64-v3-nofma)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  if(FORGETWIN_ARCH STREQUAL "x86-64-v2")
    set(forgetwin_arch_flags -march=x86-64-v2 -mtune=generic)
  elseif(FORGETWIN_ARCH STREQUAL "x86-64-v3-nofma")
    set(forgetwin_arch_flags -march=x86-64-v3 -mno-fma -mtune=generic)
  else()
    message(FATAL_ERROR "FORGETWIN_ARCH = \"${FORGETWIN_ARCH}\": expected x86-64-v2 or "
      "x86-64-v3-nofma")
  endif()
endif()
add_library(forgetwin_flags INTERFACE)
target_compile_options(forgetwin_flags INTERFACE
  -Wall -Wextra -Wpedantic -Werror
  ${forgetwin_arch_flags}
  -ffp-contract=off -fno-fast-math)
# The solver's lane loops (solver/core/lanes.hpp) pass 32-byte GCC vectors between inline
# functions; GCC warns that such a vector crosses a call differently with and without AVX
# (-Wpsabi; Clang too). No lane value crosses a library boundary, so the ABI note does not apply.
target_compile_options(forgetwin_flags INTERFACE -Wno-psabi)
if(FORGETWIN_SANITIZE)
  # -Wno-maybe-uninitialized: GCC 12 reports false positives inside <regex> and <functional>
  # when instrumenting (GCC bug 105616); they would stop the build under -Werror.
  target_compile_options(forgetwin_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
    -Wno-maybe-uninitialized)
  target_link_options(forgetwin_flags INTERFACE -fsanitize=address,undefined)
endif()

if(FORGETWIN_FUZZ)
  # libFuzzer's coverage instrumentation in every library (the fuzz programs themselves link
  # -fsanitize=fuzzer, tests/fuzz/), with the sanitizers that turn a bad input into a report.
  # Clang's -Wconversion also warns on sign conversions, which GCC 12 (the project's compiler)
  # does not: they are left to the project compiler here.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FORGETWIN_FUZZ needs clang (libFuzzer): configure with the preset fuzz")
  endif()
  target_compile_options(forgetwin_flags INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -Wno-sign-conversion)
  target_link_options(forgetwin_flags INTERFACE -fsanitize=address,undefined)
endif()

# Stricter conversion warnings for our own sources (not the dependencies' headers).
add_library(forgetwin_strict INTERFACE)
target_compile_options(forgetwin_strict INTERFACE -Wconversion -Wshadow)
target_link_libraries(forgetwin_strict INTERFACE forgetwin_flags)
