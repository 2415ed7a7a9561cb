// forge-sim: runs one press case (a TOML case file, solver/sim/case.hpp) on the press model and
// writes its history and particle snapshots.
//
//   forge-sim CASE.toml [--out DIR]
//
// Exit status: 0 success; 2 bad case or arguments (the message on stderr names the file, line,
// column, key, value and what was expected); 1 solver failure (the step status) or any other
// failure, such as an output that cannot be written.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "solver/sim/case.hpp"
#include "solver/sim/simulation.hpp"

namespace forgetwin::sim {
namespace {

constexpr int kSolverFailure = 1;
constexpr int kBadCase = 2;

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// Progress on stderr: a bar redrawn in place on a terminal (at most 10 times a second), plain
// lines every 10 % of the run otherwise (logs, CI).
class Progress {
 public:
  explicit Progress(bool terminal) : terminal_(terminal), start_(Clock::now()) {}

  void Update(const solver::PressOutputs<double>& o, double fraction) {
    const Clock::time_point now = Clock::now();
    if (terminal_) {
      if (fraction < 1.0 && now - last_ < std::chrono::milliseconds(100)) return;
      last_ = now;
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(fraction * kWidth);
      std::fprintf(stderr, "\r[%-*s] %5.1f %%  stroke %7.3f mm  load %9.3f kN  wall %6.1f s",
                   kWidth, std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   100.0 * fraction, o.stroke * 1e3, o.load_top * 1e-3, Seconds(now - start_));
      std::fflush(stderr);
      drawn_ = true;
    } else if (fraction >= next_report_ - 1e-12) {
      while (next_report_ <= fraction + 1e-12)
        next_report_ += 0.1;
      std::fprintf(
          stderr, "forge-sim: %5.1f %%  t %.4g s  stroke %.4g mm  load %.6g kN  wall %.1f s\n",
          100.0 * fraction, o.time, o.stroke * 1e3, o.load_top * 1e-3, Seconds(now - start_));
    }
  }
  // Ends the bar's line so that what follows starts on a fresh one.
  void Finish() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  bool terminal_;
  Clock::time_point start_, last_{};
  double next_report_ = 0.1;
  bool drawn_ = false;
};

void PrintSummary(const Case& c, const RunSummary& s, const std::filesystem::path& out,
                  double wall_s) {
  std::printf("case %s: %s billet, %s, %s, %zu particles, time step %.4g s, mass scaling %.4g\n",
              c.name.c_str(), std::string(BilletModelName(c.press.billet.model)).c_str(),
              std::string(FormulationName(s.formulation)).c_str(), solver::ScalarTypeName(c.scalar),
              s.particles, s.time_step, s.mass_scaling);
  if (s.reached_half_height) {
    std::printf("load at 50 %% height reduction: %.4f kN\n", s.load_at_half_height * 1e-3);
  } else {
    const bool failed = s.report.status != solver::StepStatus::kOk;
    std::printf("load at 50 %% height reduction: not reached (the run %s at %.2f %%)\n",
                failed ? "stopped" : "ends", 100.0 * s.last.stroke / c.press.billet.DieGap());
  }
  std::printf("final: stroke %.4f mm, load %.4f kN, true strain %.4f, true stress %.3f MPa\n",
              s.last.stroke * 1e3, s.last.load_top * 1e-3, s.last.true_strain,
              s.last.true_stress * 1e-6);
  std::printf("largest current / initial nearest-neighbour distance: %.3f (1 = no parting)\n",
              s.max_neighbour_ratio);
  std::printf(
      "smallest: %.3f (clumping below 1); largest bond stretch: %.3f; most particles "
      "that lost half their neighbours: %d\n",
      s.min_neighbour_ratio, s.max_bond_stretch, s.particles_lost_half);
  std::printf("press time %.4g s in wall time %.3f s: real-time factor %.3g\n", s.last.time, wall_s,
              wall_s > 0 ? s.last.time / wall_s : INFINITY);
  std::printf("wrote %s (%lld rows) and %s (%lld snapshots)\n",
              (out / "history.csv").string().c_str(), static_cast<long long>(s.rows),
              (out / "particles.pvd").string().c_str(), static_cast<long long>(s.snapshots));
}

int Run(const std::string& case_path, std::string out_dir) {
  Case c;
  try {
    c = ReadCase(case_path);
  } catch (const std::exception& e) {
    std::cerr << "forge-sim: " << e.what() << "\n";
    return kBadCase;
  }
  if (out_dir.empty()) out_dir = (std::filesystem::path("out") / c.name).string();
  Progress progress(isatty(fileno(stderr)) != 0);
  const Clock::time_point start = Clock::now();
  RunSummary s;
  try {
    s = RunCase(c, out_dir, [&](const auto& o, double f) { progress.Update(o, f); });
  } catch (const std::invalid_argument& e) {
    // The press model's own checks on the configuration: still a bad case.
    progress.Finish();
    std::cerr << "forge-sim: " << case_path << ": " << e.what() << "\n";
    return kBadCase;
  }
  progress.Finish();
  const double wall = Seconds(Clock::now() - start);
  PrintSummary(c, s, out_dir, wall);
  if (s.report.status != solver::StepStatus::kOk) {
    std::cerr << "forge-sim: solver failure at t = " << s.last.time << " s (stroke "
              << s.last.stroke * 1e3 << " mm): " << solver::ToString(s.report.status)
              << " at particle " << s.report.particle << "\n";
    return kSolverFailure;
  }
  return 0;
}

}  // namespace
}  // namespace forgetwin::sim

int main(int argc, char** argv) {
  std::string case_path, out_dir;
  CLI::App app{
      "Run a press case: a billet upset between two flat dies by total-Lagrangian SPH, or by\n"
      "classical updated-Lagrangian SPH when the case says [solver] formulation =\n"
      "\"updated-lagrangian\".\n"
      "Writes DIR/history.csv (one row per output interval: time_s, stroke_mm, load_kN, ...),\n"
      "DIR/particles.pvd and DIR/particles/*.vtu (particle snapshots for ParaView: displacement,\n"
      "velocity, plastic strain, temperature, von Mises stress), and prints the load at 50 %\n"
      "height reduction, the wall time and the real-time factor.\n"
      "Exit status: 0 success, 2 bad case file or arguments, 1 solver failure."};
  app.add_option("CASE", case_path, "case file (TOML), e.g. cases/axial-673K-2.54mm_s-table1.toml")
      ->required();
  app.add_option("--out", out_dir, "output directory (default: out/<case file stem>)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return forgetwin::sim::kBadCase;
  }
  try {
    return forgetwin::sim::Run(case_path, out_dir);
  } catch (const std::exception& e) {
    std::cerr << "forge-sim: " << e.what() << "\n";
    return forgetwin::sim::kSolverFailure;
  }
}
