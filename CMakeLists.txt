# ForgeTwin: a digital twin of a hot-forging press built on total-Lagrangian SPH.
cmake_minimum_required(VERSION 3.25)
project(ForgeTwin VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FORGETWIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FORGETWIN_BENCHMARKS "Build the Google Benchmark programs (and their bench-smoke tests)" ON)
option(FORGETWIN_FUZZ "Build the libFuzzer targets (clang only; preset fuzz, tests/fuzz/)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ForgeTwinFlags)

# Dependencies: Debian 12 packages only (scripts/setup.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(FindLCM)

enable_testing()
include(GoogleTest)
include(BitIdentityProbes)

add_subdirectory(solver)
add_subdirectory(msgs)
add_subdirectory(twin)
add_subdirectory(replay)
add_subdirectory(monitor)
add_subdirectory(tests)

include(FormatCheck)
