// forge-fixed-golden: the bit-identity probe of the fixed-point solver (issue 13).
//
// Runs the seed's Table 1 upsetting on the total-Lagrangian solver alone (axisymmetric billet
// 12.7 x 25.4 mm, 3 particles across the radius, the dies as moving symmetry planes, Johnson-Cook
// at 673.15 K, mass scaling to a wave speed of 1000 x the ram speed 2.54 mm/s, starting in the
// homogeneous upsetting flow) to 15 % height reduction, and prints one line every 250 steps:
// the step, press time [s], stroke [m], top-die load [N], and the load's and a state hash's bits.
// It depends only on the solver's core and explicit sources and Eigen's headers, so that it
// builds with any compiler for any CPU (tests/solver/scalar/CMakeLists: GCC -O0 and -O2, Clang,
// aarch64 under qemu); every build must print the same bytes in fixed point.
//
//   forge-fixed-golden [--scalar fixed|double] [--compare FILE]
//
// --compare FILE: exit 0 when the output equals FILE byte for byte, else print the first line
// that differs and exit 1 (2 on bad arguments or an unreadable file).
#include <bit>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

#include "solver/explicit/tlsph.hpp"
#include "tests/support/golden_text.hpp"

namespace forgetwin::solver {
namespace {

// Unit factors SI -> the scalar's units: mm-ms-g for Fixed (solver/scalar/model_units.hpp).
template <typename S>
struct Units {
  static constexpr bool kFixed = ScalarTraits<S>::kFixedPoint;
  static constexpr double kLength = kFixed ? 1e3 : 1, kTime = kFixed ? 1e3 : 1;
  static constexpr double kStress = kFixed ? 1e-6 : 1, kDensity = kFixed ? 1e-6 : 1;
};

std::uint64_t Bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}
std::uint64_t Bits(Fixed v) {
  return static_cast<std::uint64_t>(v.raw());
}

// FNV-1a over the bytes of positions and velocities: any difference anywhere in the state.
template <typename S, int Dim>
std::uint64_t StateHash(const State<S, Dim>& st) {
  std::uint64_t h = 1469598103934665603ULL;
  auto add = [&h](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k)
      h = (h ^ c[k]) * 1099511628211ULL;
  };
  for (std::size_t i = 0; i < st.x.size(); ++i) {
    for (int a = 0; a < Dim; ++a) {
      const std::uint64_t x = Bits(st.x[i][a]), v = Bits(st.v[i][a]);
      add(&x, sizeof x);
      add(&v, sizeof v);
    }
  }
  return h;
}

template <typename S>
std::string Run() {
  using U = Units<S>;
  const double radius = 12.7e-3, height = 25.4e-3, ram = 2.54e-3;  // m, m, m/s
  auto particles = MakeAxisymmetricCylinder<S>(S(radius * U::kLength), S(height * U::kLength),
                                               S(radius / 3 * U::kLength));
  particles.mirror[1] = true;  // the bottom die face z = 0
  particles.top_mirror = true;
  particles.top_plane = S(height * U::kLength);
  Material<S> material;
  material.density = S(2810 * U::kDensity);
  material.youngs_modulus = S(70e9 * U::kStress);
  material.poisson_ratio = S(0.33);
  JohnsonCookParams<S> jc;
  const auto si = SeedTable1JohnsonCook<double>();
  jc.A = S(si.A * U::kStress), jc.B = S(si.B * U::kStress), jc.n = S(si.n), jc.C = S(si.C);
  jc.reference_rate = S(si.reference_rate / U::kTime);
  jc.reference_temperature = S(si.reference_temperature);
  jc.melt_temperature = S(si.melt_temperature), jc.m = S(si.m);
  material.flow_law = jc;
  SolverConfig<S> config;
  // Wave speed 1000 x ram: s = (c / 1000 v)^2 with c = sqrt(M / rho), M = E (1-nu)/((1+nu)(1-2nu)).
  const double nu = 0.33, m_wave = 70e9 * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
  const double c = std::sqrt(m_wave / 2810.0);
  config.mass_scaling = S((c / (1000 * ram)) * (c / (1000 * ram)));
  TlsphSolver<S, 2> solver(particles, material, config);
  solver.SetUniformTemperature(S(673.15));
  const S v_die = S(ram * U::kLength / U::kTime), h0 = S(height * U::kLength);
  const S rate = v_die / h0;
  solver.SetTopPlane(h0, -v_die);
  solver.SetInitialState([](const Vec<S, 2>&) { return Vec<S, 2>::Zero(); },
                         [rate](const Vec<S, 2>& X) {
                           Vec<S, 2> v = (S(0.5) * rate) * X;
                           v[1] = -rate * X[1];
                           return v;
                         });
  const S dt = solver.StableTimeStep();
  const S end_stroke = S(0.15) * h0;
  std::ostringstream out;
  out << "step,time_s,stroke_m,load_N,load_bits,state_hash\n";
  char line[160];
  for (std::int64_t step = 1;; ++step) {
    const S stroke = v_die * (dt * S(step));
    solver.SetTopPlane(h0 - stroke, -v_die);
    const StepReport r = solver.Step(dt);
    if (r.status != StepStatus::kOk) {
      out << "stopped: " << ToString(r.status) << "\n";
      break;
    }
    const bool last = stroke >= end_stroke;
    if (step % 250 == 0 || last) {
      S load = S(0);
      for (std::size_t i = 0; i < solver.size(); ++i)
        load += solver.TopPlaneForce(i);
      std::snprintf(line, sizeof line, "%" PRId64 ",%.9g,%.9g,%.9g,%016" PRIx64 ",%016" PRIx64 "\n",
                    step, static_cast<double>(solver.state().time) / U::kTime,
                    static_cast<double>(stroke) / U::kLength, static_cast<double>(load), Bits(load),
                    StateHash(solver.state()));
      out << line;
    }
    if (last) break;
  }
  return out.str();
}

}  // namespace
}  // namespace forgetwin::solver

int main(int argc, char** argv) {
  std::string scalar = "fixed", compare;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--help" || arg == "-h") {
      std::printf(
          "usage: forge-fixed-golden [--scalar fixed|double] [--compare FILE]\n"
          "Runs the seed's Table 1 upsetting (axisymmetric, 3 across, symmetry-plane dies,\n"
          "Johnson-Cook at 673.15 K) on the total-Lagrangian solver to 15 %% reduction and prints\n"
          "every 250th step: time [s], stroke [m], top-die load [N], the load's bits and a hash\n"
          "of the state. In fixed point every compiler and CPU must print the same bytes.\n"
          "  --scalar S      fixed (default, mm-ms-g Q31.32) or double (SI)\n"
          "  --compare FILE  compare with FILE: exit 0 if identical, else print the first\n"
          "                  differing line and exit 1\n");
      return 0;
    }
    if (arg == "--scalar" && a + 1 < argc) {
      scalar = argv[++a];
    } else if (arg == "--compare" && a + 1 < argc) {
      compare = argv[++a];
    } else {
      std::fprintf(stderr, "forge-fixed-golden: unknown argument '%s' (see --help)\n", argv[a]);
      return 2;
    }
  }
  if (scalar != "fixed" && scalar != "double") {
    std::fprintf(stderr, "forge-fixed-golden: --scalar '%s': expected fixed or double\n",
                 scalar.c_str());
    return 2;
  }
  const std::string text = scalar == "fixed" ? forgetwin::solver::Run<forgetwin::solver::Fixed>()
                                             : forgetwin::solver::Run<double>();
  if (compare.empty()) {
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  return forgetwin::test::CompareWithGolden(text, compare, "forge-fixed-golden");
}
