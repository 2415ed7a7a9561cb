#!/usr/bin/env bash
# Side by side with the reference open code (issue 18): the same elastic cylinder in LAMMPS's
# MACHDYN package (pair style smd/tlsph) and in this project's BM_Step_3D_{double,float}/9
# (tests/bench/solver_bench.cpp), each on ONE core, alternating LAMMPS, ForgeTwin, LAMMPS, ...;
# prints particle-steps per second, the medians of the rounds and the ratios. Not in CI.
#
# LAMMPS comes from Debian bookworm's source package (the binary package is built without
# MACHDYN: its rules still ask for USER-SMD, the package's name before 2021). Fetched once with
# apt through a private deb-src list (no system file is touched), unpacked with dpkg-source and
# built once, serial (BUILD_MPI=off, no OpenMP), MACHDYN only, Release (CMake's -O3 -DNDEBUG, no
# -march), into the cache (default ${XDG_CACHE_HOME:-$HOME/.cache}/forgetwin/lammps: src/, build/,
# run/); nothing of LAMMPS goes into the repository. The build takes about 9 minutes on one core
# of this machine and needs libeigen3-dev (scripts/setup.sh installs it).
#
# The same problem in both:
#   - particles: MakeCylinder3D's lattice (solver/core/particles.hpp): R = 12.7 mm, H = 25.4 mm,
#     dx = R / 9, the centres of the cubic cells inside the circle, 256 per layer x 18 layers =
#     4,608 particles, each of volume pi R^2 H / 4608 (the project scales the cells to the
#     cylinder's volume) and mass rho V;
#   - neighbours: the project's support is 2h with h = 1.05 dx (kernel.hpp, h_over_dx = 1.05);
#     smd/tlsph couples i and j when |X_ij| < r_i + r_j (r = the atom's kernel radius, the
#     "kradius" column of read_data), so r = h = 1.05 dx: the same pairs, checked below;
#   - material: rho 2810 kg/m^3, E 70 GPa, nu 0.33; no artificial viscosity (Q1 = Q2 = 0);
#     hourglass control: the project's alpha = 0.1, smd/tlsph's hg = 2 alpha = 0.2 (the project's
#     pair force is alpha E / 2 V V W / R^2 (d_ij + d_ji) x_ij, smd/tlsph's hg E / 4 V V W / R^2
#     times the same error sum, with its own kernel's W; solver/explicit/tlsph.hpp says hg ~ 2
#     alpha);
#   - initial velocity v_z = -0.1 m/s * z / 25.4 mm, no displacement, no load, no boundary
#     condition (a free cylinder oscillating elastically);
#   - time step: the project's stable one, 0.3 h / c with c = sqrt((lambda + 2 mu) / rho), set
#     fixed with `timestep` in LAMMPS (no fix smd/adjust_dt);
#   - LAMMPS's neighbour list: built once at set-up (skin 0.1 dx, checked every 100 steps: the
#     particles move about 1e-5 m in the run, so it is never rebuilt; the log's "Neighbor list
#     builds" is printed); the reference configuration is never updated (pair_style smd/tlsph
#     without *UPDATE_*), so, as in the project, the time loop does no neighbour search.
# The differences that remain (each is LAMMPS's design, not a setting):
#   - elastic law: the project's default neo-Hookean (hyperelastic, P from F); smd/tlsph's
#     *EOS_LINEAR + *STRENGTH_LINEAR is hypoelastic: pressure rate K tr(D) and deviator rate
#     2 mu dev(D), integrated in the frame unrotated by a polar decomposition of F every step
#     (*LINEAR_DEFGRAD, the hyperelastic one, is disabled in this version: "only for debugging").
#     Both are linear elasticity at these strains (below 3e-4), but LAMMPS does more per particle;
#   - kernel: the project's Wendland C2 with support 2h; smd/tlsph's is the spiky kernel
#     (1 - r/s)^3 with support s = r_i + r_j = 2h (smd_kernels.h): same support, other weights;
#   - gradient correction: the project stores the corrected pair gradients once (reference
#     model); smd/tlsph recomputes the shape matrix and its SVD pseudo-inverse every step;
#   - forces: the project's gather form of the energy's exact derivative; smd/tlsph's
#     -V_i V_j (P_i K_i + P_j K_j) g_ij, each pair visited from both ends;
#   - LAMMPS also computes per step what the project does not: an XSPH-like smoothed velocity,
#     the hourglass error per particle, a CFL time step per particle, the energy rate;
#   - scalar and flags: LAMMPS is double only, built -O3 with CMake's defaults for x86-64; the
#     project is built -O3 -march=x86-64-v2 -ffp-contract=off (cmake/ForgeTwinFlags.cmake);
#   - timing: LAMMPS's run is timed by its own "Loop time" (wall clock, set-up excluded) and
#     "% CPU use" (the loop's CPU time over it); the project's by Google Benchmark, whose
#     items_per_second is per CPU second of the timed loop. Both are reported per CPU second
#     (the ratio's main figure: a process that another one pushes off the core is not charged
#     for the wait) and per wall second, with each run's CPU share; on a quiet machine the two
#     agree. On a busy one the core's sibling and the shared caches still slow both down.
#
# Usage: scripts/lammps-compare.sh [--cache DIR] [--build-dir DIR] [--jobs N] [--rounds N]
#                                  [--steps N] [--min-time S] [--cpu N] [--build-only]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

CACHE=${XDG_CACHE_HOME:-$HOME/.cache}/forgetwin/lammps
BUILD=build
JOBS=1
ROUNDS=3
STEPS=1000
MIN_TIME=2
CPU=0
BUILD_ONLY=0
MIRROR=http://deb.debian.org/debian
SUITE=bookworm

usage() {
  cat << EOF
Usage: scripts/lammps-compare.sh [OPTIONS]

Runs the same elastic cylinder (4,608 particles, 32 neighbours inside, aluminium, no
viscosity, hourglass control) in LAMMPS's MACHDYN (pair style smd/tlsph, built once from
Debian ${SUITE}'s source package) and in this project's bench_solver
(BM_Step_3D_double/9, BM_Step_3D_float/9), each pinned to one core, alternating, and prints
particle-steps per second (per CPU second and per wall second) per round, the medians and
the ratios to LAMMPS. The header of this script lists every difference between the two runs
that remains. Run files (data, input, logs, JSON) are kept in the cache's run/.

Options:
  --cache DIR      where LAMMPS's source, build and run files go
                   (default \${XDG_CACHE_HOME:-\$HOME/.cache}/forgetwin/lammps: ${CACHE})
  --build-dir DIR  this project's CMake build tree (default build; configured with
                   'cmake --preset release' when it is build/ and absent); target
                   bench_solver is built, or brought up to date, there
  --jobs N         parallel jobs for both builds (default 1; LAMMPS takes about 9 min at 1)
  --rounds N       rounds of LAMMPS then ForgeTwin (default 3); the table gives medians
  --steps N        LAMMPS time steps per round (default 1000: 12 to 25 s)
  --min-time S     Google Benchmark's --benchmark_min_time per benchmark (default 2)
  --cpu N          the core that both run on, with taskset (default 0)
  --build-only     fetch and build LAMMPS and bench_solver, then stop
  -h, --help       this text

Needs: apt-get, dpkg-source (dpkg-dev), cmake, ninja or make, g++, libeigen3-dev, python3,
taskset; network access to ${MIRROR} the first time only.
EOF
}

while [ $# -gt 0 ]; do
  case $1 in
    --cache) CACHE=$2 && shift 2 ;;
    --build-dir) BUILD=$2 && shift 2 ;;
    --jobs) JOBS=$2 && shift 2 ;;
    --rounds) ROUNDS=$2 && shift 2 ;;
    --steps) STEPS=$2 && shift 2 ;;
    --min-time) MIN_TIME=$2 && shift 2 ;;
    --cpu) CPU=$2 && shift 2 ;;
    --build-only) BUILD_ONLY=1 && shift ;;
    -h | --help) usage && exit 0 ;;
    *) echo "lammps-compare: unknown argument '$1' (see --help)" >&2 && exit 2 ;;
  esac
done
for n in "$JOBS" "$ROUNDS" "$STEPS" "$CPU"; do
  [[ $n =~ ^[0-9]+$ ]] || { echo "lammps-compare: '$n' is not a whole number" >&2 && exit 2; }
done
if [ "$JOBS" -lt 1 ] || [ "$ROUNDS" -lt 1 ] || [ "$STEPS" -lt 1 ]; then
  echo "lammps-compare: --jobs, --rounds and --steps must be >= 1" >&2 && exit 2
fi
mkdir -p "$CACHE"
CACHE=$(cd "$CACHE" && pwd)
LMP=$CACHE/build/lmp
RUN=$CACHE/run

# 1. LAMMPS's source: Debian's source package, through apt with a private deb-src list, lists
#    directory and cache (Dir::Etc::SourceParts=/dev/null: the system's lists are not read).
fetch_lammps() {
  [ -f "$CACHE/src/.complete" ] && return
  command -v dpkg-source > /dev/null \
    || { echo "lammps-compare: needs dpkg-source (apt-get install dpkg-dev)" >&2 && exit 1; }
  echo "lammps-compare: fetching Debian ${SUITE}'s lammps source package into $CACHE"
  local apt=$CACHE/apt
  mkdir -p "$apt/lists/partial" "$apt/cache/archives/partial" "$CACHE/dl"
  echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $MIRROR $SUITE main" \
    > "$apt/sources.list"
  local opts=(-o "Dir::Etc::SourceList=$apt/sources.list" -o Dir::Etc::SourceParts=/dev/null
    -o "Dir::State::Lists=$apt/lists" -o "Dir::Cache=$apt/cache" -o APT::Sandbox::User=root)
  apt-get "${opts[@]}" -q update
  (cd "$CACHE/dl" && apt-get "${opts[@]}" -q source --download-only lammps)
  # apt checked the files against the Sources index that the archive key signs; dpkg-source's
  # warning that it cannot check the uploader's signature (no debian-keyring) goes to its log.
  # Unpacked inside dl/, where the tarballs are (elsewhere it copies the 80 MB tarball there).
  local dscs=("$CACHE"/dl/lammps_*.dsc)
  local dsc=${dscs[-1]##*/}
  rm -rf "$CACHE/src" "$CACHE/dl/src"
  (cd "$CACHE/dl" && dpkg-source -x "$dsc" src > dpkg-source.log 2>&1) \
    || { cat "$CACHE/dl/dpkg-source.log" >&2 && exit 1; }
  mv "$CACHE/dl/src" "$CACHE/src"
  echo "$dsc" > "$CACHE/src/.complete"
}

# 2. One serial build with MACHDYN only; reused while build/lmp exists.
build_lammps() {
  [ -x "$LMP" ] && return
  [ -f /usr/include/eigen3/Eigen/Core ] \
    || { echo "lammps-compare: MACHDYN needs libeigen3-dev (scripts/setup.sh)" >&2 && exit 1; }
  local generator=()
  command -v ninja > /dev/null && generator=(-G Ninja)
  echo "lammps-compare: building LAMMPS (serial, MACHDYN) in $CACHE/build with $JOBS job(s)"
  local start=$SECONDS
  cmake -S "$CACHE/src/cmake" -B "$CACHE/build" "${generator[@]}" -D CMAKE_BUILD_TYPE=Release \
    -D BUILD_MPI=off -D BUILD_OMP=off -D PKG_MACHDYN=on -D DOWNLOAD_EIGEN3=off \
    -D WITH_JPEG=off -D WITH_PNG=off -D WITH_FFMPEG=off -D WITH_GZIP=off \
    -D BUILD_SHARED_LIBS=off > "$CACHE/cmake-configure.log"
  cmake --build "$CACHE/build" -j "$JOBS" > "$CACHE/cmake-build.log" \
    || { tail -n 30 "$CACHE/cmake-build.log" >&2 && exit 1; }
  echo "lammps-compare: LAMMPS built in $((SECONDS - start)) s"
}

# This project's bench_solver, configured by the release preset when the tree is build/.
build_bench() {
  if [ ! -f "$BUILD/CMakeCache.txt" ]; then
    if [ "$BUILD" = build ]; then
      cmake --preset release > /dev/null
    else
      echo "lammps-compare: $BUILD is not a configured build tree" >&2 && exit 1
    fi
  fi
  cmake --build "$BUILD" --target bench_solver -j "$JOBS" > /dev/null
}

fetch_lammps
build_lammps
build_bench
if [ "$BUILD_ONLY" = 1 ]; then
  echo "lammps-compare: built $LMP and $BUILD/tests/bench/bench_solver" && exit 0
fi

# 3. The cylinder: data file and input, generated from the same numbers as the benchmark.
mkdir -p "$RUN"
python3 - "$RUN" "$STEPS" << 'PY'
import math, sys

run, steps = sys.argv[1], int(sys.argv[2])
radius, height, n = 0.0127, 0.0254, 9  # BM_Step_3D/9: dx = radius / 9, height = 2 radius
dx = radius / n
h = 1.05 * dx  # KernelConfig h_over_dx; support 2h
rho, E, nu = 2810.0, 70e9, 0.33
alpha, cfl = 0.1, 0.3  # SolverConfig defaults
lam = E * nu / ((1 + nu) * (1 - 2 * nu))
mu = E / (2 * (1 + nu))
c = math.sqrt((lam + 2 * mu) / rho)
dt = cfl * h / c

# MakeCylinder3D: k over layers, then j, then i; cells inside the circle.
nr, nz = round(radius / dx), round(height / dx)
pos = []
for k in range(nz):
    for j in range(-nr, nr):
        for i in range(-nr, nr):
            x, y, z = (i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx
            if x * x + y * y < radius * radius:
                pos.append((x, y, z))
vol = math.pi * radius * radius * height / len(pos)  # cells scaled to the cylinder's volume
mass = rho * vol
margin = 5 * dx
with open(f"{run}/cylinder.data", "w") as f:
    f.write("ForgeTwin BM_Step_3D/9 cylinder (scripts/lammps-compare.sh)\n\n")
    f.write(f"{len(pos)} atoms\n1 atom types\n\n")
    f.write(f"{-radius - margin!r} {radius + margin!r} xlo xhi\n")
    f.write(f"{-radius - margin!r} {radius + margin!r} ylo yhi\n")
    f.write(f"{-margin!r} {height + margin!r} zlo zhi\n\n")
    # smd: atom-ID atom-type molecule volume mass kradius cradius x0 y0 z0 x y z
    f.write("Atoms # smd\n\n")
    for a, (x, y, z) in enumerate(pos, 1):
        f.write(f"{a} 1 1 {vol!r} {mass!r} {h!r} {0.5 * dx!r} {x!r} {y!r} {z!r} {x!r} {y!r} {z!r}\n")
    f.write("\nVelocities\n\n")
    for a, (x, y, z) in enumerate(pos, 1):
        f.write(f"{a} 0 0 {-0.1 * z / 0.0254!r}\n")

with open(f"{run}/in.cylinder", "w") as f:
    f.write(f"""# ForgeTwin BM_Step_3D/9 in smd/tlsph (scripts/lammps-compare.sh)
units           si
dimension       3
boundary        f f f
atom_style      smd
atom_modify     map array
comm_modify     vel yes
newton          off
read_data       cylinder.data
group           tlsph type 1
neighbor        {0.1 * dx!r} bin
neigh_modify    every 100 delay 0 check yes
pair_style      smd/tlsph
# *COMMON rho0 E nu Q1 Q2 hg Cp (Cp is read by Johnson-Cook only)
pair_coeff      1 1 *COMMON {rho!r} {E!r} {nu!r} 0 0 {2 * alpha!r} 1 &
                *EOS_LINEAR *STRENGTH_LINEAR *END
fix             integrate tlsph smd/integrate_tlsph
timestep        {dt!r}
thermo_style    custom step time ke
thermo          {steps}
run             {steps}
""")
print(f"lammps-compare: {len(pos)} particles, dx = {dx:.6g} m, h = {h:.6g} m, dt = {dt:.6g} s")
PY

# 4. The rounds, each pinned to core $CPU: LAMMPS, then both benchmarks.
bench=$BUILD/tests/bench/bench_solver
cut -d ' ' -f 1-3 /proc/loadavg > "$RUN/loadavg.start"
for r in $(seq 1 "$ROUNDS"); do
  echo "lammps-compare: round $r of $ROUNDS: LAMMPS ($STEPS steps)"
  (cd "$RUN" && taskset -c "$CPU" "$LMP" -in in.cylinder -log "log.$r" > "screen.$r" 2>&1) \
    || { tail -n 20 "$RUN/screen.$r" >&2 && exit 1; }
  echo "lammps-compare: round $r of $ROUNDS: bench_solver"
  taskset -c "$CPU" "$bench" --benchmark_filter='BM_Step_3D_(double|float)/9$' \
    --benchmark_min_time="$MIN_TIME" --benchmark_out="$RUN/bench.$r.json" \
    --benchmark_out_format=json > "$RUN/bench.$r.txt" 2>&1
done
cut -d ' ' -f 1-3 /proc/loadavg > "$RUN/loadavg.end"

# 5. The table, and the check that both ran the same problem.
python3 - "$RUN" "$ROUNDS" << 'PY'
import json, math, re, statistics, sys

run, rounds = sys.argv[1], int(sys.argv[2])
rows = []
for r in range(1, rounds + 1):
    log = open(f"{run}/log.{r}").read()
    screen = open(f"{run}/screen.{r}").read()
    m = re.search(r"Loop time of (\S+) on 1 procs for (\d+) steps with (\d+) atoms", log)
    loop, steps, atoms = float(m.group(1)), int(m.group(2)), int(m.group(3))
    cpu = float(re.search(r"([\d.]+)% CPU use", log).group(1))
    neigh = float(re.search(r"average # of neighbors/particle in group tlsph = (\S+)", screen).group(1))
    builds = int(re.search(r"Neighbor list builds = (\d+)", log).group(1))
    table = log[log.index("Step Time KinEng"):log.index("Loop time of")]
    thermo = re.findall(r"^\s*(\d+)\s+(\S+)\s+(\S+)\s*$", table, re.M)
    ke0, ke1 = float(thermo[0][2]), float(thermo[-1][2])
    if not (math.isfinite(ke1) and ke1 < 10 * ke0):
        sys.exit(f"lammps-compare: LAMMPS round {r} is not stable: kinetic energy {ke0:g} -> {ke1:g} J")
    # Rates per CPU second (Google Benchmark's items_per_second is per CPU second of the timed
    # loop; LAMMPS's "% CPU use" is its loop's CPU time over its wall time) and per wall second.
    wall = atoms * steps / loop
    row = {"lammps_wall": wall, "lammps_cpu_rate": wall * 100 / cpu, "lammps_cpu": cpu,
           "lammps_atoms": atoms, "lammps_neigh": neigh, "builds": builds, "ke": (ke0, ke1)}
    for b in json.load(open(f"{run}/bench.{r}.json"))["benchmarks"]:
        kind = "double" if "double" in b["name"] else "float"
        row[kind + "_cpu_rate"] = b["items_per_second"]
        row[kind + "_wall"] = b["items_per_second"] * b["cpu_time"] / b["real_time"]
        row[kind + "_cpu"] = 100 * b["cpu_time"] / b["real_time"]
        row[kind + "_atoms"] = int(b["particles"])
        row[kind + "_neigh"] = b["neighbours"]
    rows.append(row)

for row in rows:
    for kind in ("double", "float"):
        if row[kind + "_atoms"] != row["lammps_atoms"]:
            sys.exit(f"lammps-compare: not the same problem: {row['lammps_atoms']} particles in "
                     f"LAMMPS, {row[kind + '_atoms']} in BM_Step_3D_{kind}/9")

r0 = rows[0]
print()
print(f"particles: LAMMPS {r0['lammps_atoms']}, ForgeTwin {r0['double_atoms']} (double) "
      f"{r0['float_atoms']} (float)")
print(f"neighbours per particle: LAMMPS {r0['lammps_neigh']:.4g}, ForgeTwin "
      f"{r0['double_neigh']:.4g} (counter 'neighbours')")
print(f"LAMMPS neighbour list builds in the loop: {', '.join(str(r['builds']) for r in rows)}; "
      f"kinetic energy {r0['ke'][0]:.4g} J at step 0, {r0['ke'][1]:.4g} J at the end")
print(f"load average (1, 5, 15 min) of the machine: {open(f'{run}/loadavg.start').read().strip()} "
      f"before the rounds, {open(f'{run}/loadavg.end').read().strip()} after")
print()
print("particle-steps/s per CPU second (per wall second, CPU share of the run)")
print("round  LAMMPS                       double                       float")
for i, r in enumerate(rows, 1):
    cells = [f"{r[k + '_cpu_rate']:9.3g} ({r[k + '_wall']:8.3g}, {r[k + '_cpu']:3.0f} %)"
             for k in ("lammps", "double", "float")]
    print(f"{i:5d}  " + "   ".join(cells))
med = {f"{k}_{c}": statistics.median(r[f"{k}_{c}"] for r in rows)
       for k in ("lammps", "double", "float") for c in ("cpu_rate", "wall")}
print()
print(f"| medians of {rounds} rounds, one core | particle-steps/s per CPU s | / LAMMPS "
      "| per wall s | / LAMMPS |")
print("|---|---|---|---|---|")
for k, name in (("lammps", "LAMMPS smd/tlsph (double)"), ("double", "ForgeTwin double"),
                ("float", "ForgeTwin float")):
    c, w = med[k + "_cpu_rate"], med[k + "_wall"]
    print(f"| {name} | {c:.3g} | {c / med['lammps_cpu_rate']:.1f}x | {w:.3g} "
          f"| {w / med['lammps_wall']:.1f}x |")
PY
