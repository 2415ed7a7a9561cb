#!/usr/bin/env bash
# The one test command: installs what is missing, then builds and tests ForgeTwin twice,
#   1. the `release` preset (build/): every test except the label `long`;
#   then checks the formatting of every source against .clang-format (target format-check);
#   2. the `asan` preset (build-asan/, AddressSanitizer + UBSan at -O1): the `unit` and
#      `integration` tests. Not `verification`: those are long numerical runs (the oscillating
#      plate alone takes over 10 minutes under the sanitizers) of the code the unit tests cover;
#      not `bench-smoke` (a benchmark under a sanitizer measures the sanitizer), not `long`.
#   3. the `fuzz` preset (build-fuzz/, clang with libFuzzer, ASan + UBSan; only the fuzz
#      programs of tests/fuzz): the `fuzz-smoke` tests, each target fuzzed for 30 s from its
#      committed seed corpus (the committed inputs themselves also run in 1 and 2, label unit).
# A configure or build failure stops at once; a test failure lets the other build's tests run, and
# the script then exits non-zero. Each phase prints how long it took.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

failed_phases=()
summaries=()

# run_phase NAME COMMAND...: runs COMMAND, prints "phase NAME took N s"; returns COMMAND's status.
run_phase() {
  local name=$1
  shift
  echo "=== phase ${name}: $*"
  local start=$SECONDS status=0
  "$@" || status=$?
  echo "phase ${name} took $((SECONDS - start)) s"
  return "${status}"
}

# fail PHASE: stops the script after a phase that later phases depend on.
fail() {
  echo "FAILED: $1 (later phases not run)"
  exit 1
}

# configure_and_build PRESET
configure_and_build() {
  cmake --preset "$1" && cmake --build --preset "$1" -j2
}

# ctest_to_log PRESET LABEL_REGEX LOG: CTest's output to the terminal and to LOG.
ctest_to_log() {
  ctest --preset "$1" -LE "$2" -j2 | tee "$3"
}

# run_tests PRESET LABEL_REGEX: ctest of PRESET without the labels matching LABEL_REGEX; keeps
# CTest's summary line for the end.
run_tests() {
  local preset=$1 exclude=$2 log
  log=$(mktemp)
  local status=0
  run_phase "${preset}-test" ctest_to_log "${preset}" "${exclude}" "${log}" || status=$?
  summaries+=("${preset}: $(grep -E 'tests passed' "${log}" || echo 'no CTest summary (ctest failed to run)')")
  rm -f "${log}"
  if [ "${status}" -ne 0 ]; then failed_phases+=("${preset}-test"); fi
}

# run_fuzz_smoke: the fuzz preset's tests (its test preset selects the label fuzz-smoke).
run_fuzz_smoke() {
  local log status=0
  log=$(mktemp)
  run_phase fuzz-smoke ctest_fuzz_to_log "${log}" || status=$?
  summaries+=("fuzz: $(grep -E 'tests passed' "${log}" || echo 'no CTest summary (ctest failed to run)')")
  rm -f "${log}"
  if [ "${status}" -ne 0 ]; then failed_phases+=(fuzz-smoke); fi
}

ctest_fuzz_to_log() {
  ctest --preset fuzz -j2 | tee "$1"
}

run_phase setup bash scripts/setup.sh || fail setup

run_phase release-build configure_and_build release || fail release-build
run_tests release '^long$'
run_phase format-check cmake --build --preset release --target format-check ||
  failed_phases+=(format-check)

run_phase asan-build configure_and_build asan || fail asan-build
run_tests asan '^(long|bench-smoke|verification)$'

run_phase fuzz-build configure_and_build fuzz || fail fuzz-build
run_fuzz_smoke

echo "=== summary"
printf '%s\n' "${summaries[@]}"
if [ ${#failed_phases[@]} -ne 0 ]; then
  echo "FAILED: ${failed_phases[*]}"
  exit 1
fi
echo "all tests passed"
