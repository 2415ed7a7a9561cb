#!/usr/bin/env bash
# Installs every Debian 12 package that ForgeTwin's build and tests need.
# Non-interactive, idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build pkg-config make git ca-certificates
  # libraries fixed by the client
  libeigen3-dev libsundials-dev liblcm-dev liblcm-bin
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  # formatting check
  clang-format
  # fuzzing (preset fuzz, tests/fuzz): clang with libFuzzer and the sanitizer runtimes
  clang libclang-rt-14-dev
  # live LCM test in a private network namespace
  iproute2 util-linux
  # forge-monitor: HTTP server, the page's chart library, and the browser test (headless
  # Chromium driven by tests/monitor/monitor_live_test.py)
  libcpp-httplib-dev libjs-chart.js chromium python3
  # independent finite-element reference (tests/solver/calculix)
  calculix-ccx
  # the fixed-point solver's bit-identity tests: Clang and an aarch64 build run under qemu
  clang g++-aarch64-linux-gnu qemu-user
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
