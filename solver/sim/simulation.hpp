// Runs a case (solver/sim/case.hpp) on the press model and writes its outputs (issue 5):
//   DIR/history.csv            one row every output interval (header below, units in the names)
//   DIR/particles.pvd          the snapshot time series, for ParaView
//   DIR/particles/NNNNNN.vtu   particle snapshots every snapshot interval
// The top die moves at the case's constant ram speed: stroke(t) = v t up to the end stroke.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "solver/press/press_model.hpp"
#include "solver/sim/case.hpp"
#include "solver/sim/vtk.hpp"

namespace forgetwin::sim {

// The columns of history.csv, in order.
inline constexpr const char* kHistoryHeader =
    "time_s,stroke_mm,load_kN,load_bottom_kN,true_strain,true_stress_MPa,kinetic_J,internal_J,"
    "plastic_work_J,mean_plastic_strain,max_plastic_strain,mean_temperature_C,contact_radius_mm";

// Von Mises equivalent of the Cauchy stress sigma = P F^T / J [Pa], from the first
// Piola-Kirchhoff stress P [Pa] and the deformation gradient F (Eq. 16 inverted).
double VonMises(const solver::Mat3<double>& P, const solver::Mat3<double>& F);

// history.csv: the header on opening, then one row per call; flushed each row so that a run that
// stops early leaves its rows on disk.
class HistoryWriter {
 public:
  explicit HistoryWriter(const std::filesystem::path& path);
  void Row(const solver::PressOutputs<double>& out);
  std::int64_t rows() const { return rows_; }

 private:
  std::filesystem::path path_;
  std::ofstream file_;
  std::int64_t rows_ = 0;
};

// The particles of a model as VTK point data: positions as 3-D points ((r, z) -> (r, 0, z) in
// axisymmetry), displacement, velocity, plastic strain, temperature and von Mises stress.
// Model: solver::PressModel<double, 2>, <double, 3> or solver::UlsphPressModel<double>.
template <typename Model>
void WriteSnapshot(const Model& model, const std::filesystem::path& path);

struct RunSummary {
  solver::StepReport report;          // kOk unless the solver stopped the run
  solver::PressOutputs<double> last;  // outputs at the last time reached
  double end_time = 0;                // press time the case asked for [s]
  double load_at_half_height = 0;     // top-die load at 50 % height reduction [N]
  bool reached_half_height = false;   // false when the run ends (or stops) before 50 %
  double mass_scaling = 1;            // density factor the press model chose [-]
  double time_step = 0;               // solver step [s]
  std::size_t particles = 0;
  solver::Formulation formulation = solver::Formulation::kTotalLagrangian;
  // Numerical fracture and clustering over the output times (solver/core/neighbour_metrics.hpp):
  double max_neighbour_ratio = 1;        // largest current / initial nearest-neighbour distance [-]
  double min_neighbour_ratio = 1;        // smallest one [-]
  double max_bond_stretch = 1;           // largest stretch of an initial nearest-neighbour bond [-]
  std::int32_t particles_lost_half = 0;  // most particles that had lost half their neighbours
  std::int64_t rows = 0;                 // history rows written
  std::int64_t snapshots = 0;            // .vtu files written
};

// Called after every advance with the current outputs; `fraction` of the run done in [0, 1].
using ProgressCallback =
    std::function<void(const solver::PressOutputs<double>& outputs, double fraction)>;

// Builds the press model of the case (2-D axisymmetric or 3-D by billet.model; total- or
// updated-Lagrangian by solver.formulation), runs it and
// writes the outputs into `out_dir` (created). Throws std::invalid_argument when the model
// rejects the configuration and std::runtime_error when an output cannot be written; a solver
// failure is returned in RunSummary::report (the outputs up to it are on disk).
RunSummary RunCase(const Case& c, const std::filesystem::path& out_dir,
                   const ProgressCallback& progress = {});

}  // namespace forgetwin::sim
