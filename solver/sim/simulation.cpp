#include "solver/sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "solver/scalar/model_units.hpp"

namespace forgetwin::sim {
namespace {

constexpr double kMmPerMetre = 1.0e3;
constexpr double kKnPerN = 1.0e-3;
constexpr double kMpaPerPa = 1.0e-6;
constexpr double kZeroCelsiusK = 273.15;

// 12 significant digits: below the model's own accuracy by far, and the accumulated press time
// prints as 0.1 rather than 0.09999999999999978.
void AppendNumber(std::string& line, double v) {
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 12);
  line.append(buffer, result.ptr);
}

// A particle's vector as a 3-D VTK vector: (r, z) -> (r, 0, z), (x, y, z) unchanged.
template <int Dim>
std::array<double, 3> To3D(const solver::Vec<double, Dim>& v) {
  if constexpr (Dim == 2) {
    return {v[0], 0.0, v[1]};
  } else {
    return {v[0], v[1], v[2]};
  }
}

void Push(std::vector<double>& values, const std::array<double, 3>& v) {
  values.insert(values.end(), v.begin(), v.end());
}

// The press-time schedule of a run: every output and snapshot time, the time of 50 % height
// reduction, and the end. Times closer than `tolerance` are one event.
class Schedule {
 public:
  Schedule(const RunSettings& run, double half_height_time)
      : run_(run),
        end_(run.end_time()),
        half_(half_height_time),
        tolerance_(1.0e-9 * run.end_time()) {}

  bool Done(double t) const { return t >= end_ - tolerance_; }

  double Next(double t) const {
    double next = std::min(
        {NextMultiple(t, run_.output_interval), NextMultiple(t, run_.snapshot_interval), end_});
    if (half_ > t + tolerance_) next = std::min(next, half_);
    return end_ - next <= tolerance_ ? end_ : next;
  }
  bool IsOutput(double t) const { return OnMultiple(t, run_.output_interval) || t == end_; }
  bool IsSnapshot(double t) const { return OnMultiple(t, run_.snapshot_interval) || t == end_; }
  bool IsHalfHeight(double t) const { return std::abs(t - half_) <= tolerance_; }
  double Stroke(double t) const { return t == end_ ? run_.end_stroke : run_.ram_speed * t; }

 private:
  double NextMultiple(double t, double interval) const {
    return (std::floor((t + tolerance_) / interval) + 1.0) * interval;
  }
  bool OnMultiple(double t, double interval) const {
    return std::abs(t - std::round(t / interval) * interval) <= tolerance_;
  }

  RunSettings run_;
  double end_, half_, tolerance_;
};

template <typename S>
void Track(const solver::NeighbourhoodMetrics<S>& m, RunSummary& summary) {
  summary.max_neighbour_ratio =
      std::max(summary.max_neighbour_ratio, static_cast<double>(m.max_nearest_ratio));
  summary.min_neighbour_ratio =
      std::min(summary.min_neighbour_ratio, static_cast<double>(m.min_nearest_ratio));
  summary.max_bond_stretch =
      std::max(summary.max_bond_stretch, static_cast<double>(m.max_bond_stretch));
  summary.particles_lost_half = std::max(summary.particles_lost_half, m.particles_lost_half);
}

// A press model in its scalar S, with SI at the boundary (solver/scalar/model_units.hpp).
template <typename Model>
struct ScalarOf;
template <typename S, int Dim, typename Solver>
struct ScalarOf<solver::PressModel<S, Dim, Solver>> {
  using type = S;
};

template <typename S>
solver::PressConfig<S> ConfigIn(const solver::PressConfig<double>& press) {
  if constexpr (std::is_same_v<S, double>) {
    return press;
  } else {
    return solver::model_units::ToModelUnits<S>(press);
  }
}

template <typename S>
solver::PressOutputs<double> OutputsSi(const solver::PressOutputs<S>& outputs) {
  if constexpr (std::is_same_v<S, double>) {
    return outputs;
  } else {
    return solver::model_units::ToSiUnits(outputs);
  }
}

template <typename Model>
RunSummary Run(const Case& c, const std::filesystem::path& out_dir,
               const ProgressCallback& progress) {
  using S = typename ScalarOf<Model>::type;
  using U = solver::model_units::UnitsOf<S>;
  Model model(ConfigIn<S>(c.press));
  std::filesystem::create_directories(out_dir / "particles");
  HistoryWriter history(out_dir / "history.csv");
  PvdCollection pvd;
  RunSummary summary;
  summary.end_time = c.run.end_time();
  summary.mass_scaling = static_cast<double>(model.solver().config().mass_scaling);
  summary.time_step = static_cast<double>(model.time_step()) / U::kTime;
  summary.particles = model.particles().size();
  summary.formulation = Model::kFormulation;
  const double height = c.press.billet.DieGap();
  const Schedule schedule(c.run, 0.5 * height / c.run.ram_speed);

  auto snapshot = [&](double t) {
    char name[32];
    std::snprintf(name, sizeof name, "%06lld.vtu", static_cast<long long>(pvd.size()));
    WriteSnapshot(model, out_dir / "particles" / name);
    pvd.Add(t, std::string("particles/") + name);
    pvd.Write(out_dir / "particles.pvd");
  };
  summary.last = OutputsSi(model.Outputs());
  summary.max_neighbour_ratio = 0;
  Track(model.Neighbourhood(), summary);
  history.Row(summary.last);
  snapshot(0.0);
  double t = 0.0;
  while (!schedule.Done(t)) {
    t = schedule.Next(t);
    summary.report = model.AdvanceTo(S(t * U::kTime), S(schedule.Stroke(t) * U::kLength));
    summary.last = OutputsSi(model.Outputs());
    if (schedule.IsOutput(t)) Track(model.Neighbourhood(), summary);
    const bool failed = summary.report.status != solver::StepStatus::kOk;
    if (failed || schedule.IsOutput(t)) history.Row(summary.last);
    // A non-finite state would not read back as VTK; any other failure state is worth a look.
    if (schedule.IsSnapshot(t) ||
        (failed && summary.report.status != solver::StepStatus::kNonFinite)) {
      snapshot(summary.last.time);
    }
    if (failed) break;
    if (schedule.IsHalfHeight(t)) {
      summary.load_at_half_height = summary.last.load_top;
      summary.reached_half_height = true;
    }
    if (progress) progress(summary.last, t / summary.end_time);
  }
  summary.rows = history.rows();
  summary.snapshots = static_cast<std::int64_t>(pvd.size());
  return summary;
}

}  // namespace

double VonMises(const solver::Mat3<double>& P, const solver::Mat3<double>& F) {
  const solver::Mat3<double> sigma = P * F.transpose() / F.determinant();
  const solver::Mat3<double> s = sigma - sigma.trace() / 3.0 * solver::Mat3<double>::Identity();
  return std::sqrt(1.5 * s.squaredNorm());
}

HistoryWriter::HistoryWriter(const std::filesystem::path& path) : path_(path), file_(path) {
  file_ << kHistoryHeader << "\n" << std::flush;
  if (!file_) throw std::runtime_error(path.string() + ": cannot write the file");
}

void HistoryWriter::Row(const solver::PressOutputs<double>& o) {
  const std::array<double, 13> values = {o.time,
                                         o.stroke * kMmPerMetre,
                                         o.load_top * kKnPerN,
                                         o.load_bottom * kKnPerN,
                                         o.true_strain,
                                         o.true_stress * kMpaPerPa,
                                         o.kinetic_energy,
                                         o.internal_energy,
                                         o.plastic_work,
                                         o.mean_plastic_strain,
                                         o.max_plastic_strain,
                                         o.mean_temperature - kZeroCelsiusK,
                                         o.contact_radius * kMmPerMetre};
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    AppendNumber(line, values[i]);
  }
  file_ << line << "\n" << std::flush;
  if (!file_) throw std::runtime_error(path_.string() + ": cannot write the file");
  ++rows_;
}

template <typename Model>
void WriteSnapshot(const Model& model, const std::filesystem::path& path) {
  constexpr int Dim = Model::kDim;
  using S = typename ScalarOf<Model>::type;
  using U = solver::model_units::UnitsOf<S>;
  const auto& st = model.solver().state();
  const auto& X = model.particles().position;
  const std::size_t n = X.size();
  // SI doubles: lengths and the stress in the model's units (mm and MPa in fixed point).
  const auto m = [](const solver::Vec<S, Dim>& v) -> solver::Vec<double, Dim> {
    return v.template cast<double>() / U::kLength;
  };
  std::vector<std::array<double, 3>> points;
  PointField u{"displacement_m", 3, {}}, v{"velocity_m_per_s", 3, {}};
  PointField eps{"plastic_strain", 1, {}}, temp{"temperature_C", 1, {}};
  PointField vm{"von_mises_MPa", 1, {}};
  points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    points.push_back(To3D<Dim>(m(st.x[i])));
    Push(u.values, To3D<Dim>(m(st.x[i]) - m(X[i])));
    Push(v.values, To3D<Dim>(st.v[i].template cast<double>() / U::kVelocity));
    eps.values.push_back(static_cast<double>(st.plastic[i].plastic_strain));
    temp.values.push_back(static_cast<double>(st.temperature[i]) - kZeroCelsiusK);
    vm.values.push_back(
        VonMises(st.P[i].template cast<double>() / U::kStress, st.F[i].template cast<double>()) *
        kMpaPerPa);
  }
  WriteVtu(path, points, {u, v, eps, temp, vm});
}

template void WriteSnapshot(const solver::PressModel<double, 2>&, const std::filesystem::path&);
template void WriteSnapshot(const solver::PressModel<double, 3>&, const std::filesystem::path&);
template void WriteSnapshot(const solver::UlsphPressModel<double>&, const std::filesystem::path&);
template void WriteSnapshot(const solver::PressModel<float, 2>&, const std::filesystem::path&);
template void WriteSnapshot(const solver::PressModel<float, 3>&, const std::filesystem::path&);
template void WriteSnapshot(const solver::UlsphPressModel<float>&, const std::filesystem::path&);
template void WriteSnapshot(const solver::PressModel<solver::Fixed, 2>&,
                            const std::filesystem::path&);
template void WriteSnapshot(const solver::PressModel<solver::Fixed, 3>&,
                            const std::filesystem::path&);

namespace {

// The case's model in the scalar S: axisymmetric or 3-D, total- or updated-Lagrangian.
template <typename S>
RunSummary RunIn(const Case& c, const std::filesystem::path& out_dir,
                 const ProgressCallback& progress) {
  const bool axisymmetric = c.press.billet.model == solver::BilletModel::kAxisymmetric;
  if (c.press.formulation == solver::Formulation::kUpdatedLagrangian) {
    if (axisymmetric) {
      throw std::invalid_argument(
          "billet.model = \"axisymmetric\" is not supported with solver.formulation = "
          "\"updated-lagrangian\"");
    }
    if constexpr (std::is_same_v<S, solver::Fixed>) {
      throw std::invalid_argument(
          "solver.formulation = \"updated-lagrangian\" is not supported with solver.scalar = "
          "\"fixed\"");
    } else {
      return Run<solver::UlsphPressModel<S>>(c, out_dir, progress);
    }
  }
  if (axisymmetric) return Run<solver::PressModel<S, 2>>(c, out_dir, progress);
  return Run<solver::PressModel<S, 3>>(c, out_dir, progress);
}

}  // namespace

RunSummary RunCase(const Case& c, const std::filesystem::path& out_dir,
                   const ProgressCallback& progress) {
  switch (c.scalar) {
    case solver::ScalarType::kFloat:
      return RunIn<float>(c, out_dir, progress);
    case solver::ScalarType::kFixed:
      return RunIn<solver::Fixed>(c, out_dir, progress);
    case solver::ScalarType::kDouble:
      break;
  }
  return RunIn<double>(c, out_dir, progress);
}

}  // namespace forgetwin::sim
