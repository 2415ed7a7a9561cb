# Compiler flags for reproducible numbers (see ../shared/BUILD-NOTES.md, "Determinism"):
# a pinned baseline target, no contraction into FMA, never fast-math.
add_library(forgetwin_flags INTERFACE)
target_compile_options(forgetwin_flags INTERFACE
  -Wall -Wextra -Wpedantic -Werror
  -march=x86-64-v2 -mtune=generic
  -ffp-contract=off -fno-fast-math)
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
