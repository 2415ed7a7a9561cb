#!/usr/bin/env bash
# The main job (README, command 1): installs what is missing, builds the release preset and runs
# the seed's axial compression test (400 C, 2.54 mm/s, Johnson-Cook of the seed's Table 1) with
# forge-sim, printing the load at 50 % height reduction. Outputs go to out/axial-673K-table1/.
# When replay/ lands this becomes the replay of the 673 K press log.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cmake --preset release > /dev/null
cmake --build --preset release -j2 --target forge-sim
./build/solver/sim/forge-sim cases/axial-673K-2.54mm_s-table1.toml --out out/axial-673K-table1
