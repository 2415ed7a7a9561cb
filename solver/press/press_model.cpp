#include "solver/press/press_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace forgetwin::solver {

template <typename S, int Dim>
ReferenceParticles<S, Dim> MakeBillet(const BilletConfig<S>& billet, DieContact contact) {
  if (billet.particles_across_radius < 2 || billet.particles_across_radius > 200) {
    throw std::invalid_argument(
        "billet: particles_across_radius = " + std::to_string(billet.particles_across_radius) +
        " is outside the expected range [2, 200]");
  }
  const S dx = billet.radius / S(billet.particles_across_radius);
  ReferenceParticles<S, Dim> p;
  if constexpr (Dim == 2) {
    if (billet.model != BilletModel::kAxisymmetric) {
      throw std::invalid_argument("billet: a 2-D press model must be axisymmetric");
    }
    p = MakeAxisymmetricCylinder<S>(billet.radius, billet.height, dx);
  } else {
    if (billet.model == BilletModel::kAxisymmetric) {
      throw std::invalid_argument("billet: a 3-D press model cannot be axisymmetric");
    }
    const bool quarter = billet.model == BilletModel::kQuarter3D;
    if (billet.hexagonal_spacing > S(0) && quarter) {
      throw std::invalid_argument("billet: the hexagonal lattice has no quarter model");
    }
    p = billet.hexagonal_spacing > S(0)
            ? MakeHexagonalCylinder3D<S>(billet.radius, billet.height, billet.hexagonal_spacing,
                                         billet.layers)
            : MakeCylinder3D<S>(billet.radius, billet.height, dx, quarter);
    if (billet.model == BilletModel::kLateral3D) {
      if (contact == DieContact::kSymmetryPlane) {
        throw std::invalid_argument("billet: the lateral test needs penalty die contact");
      }
      // Axis along y, the circle in the x-z plane resting on the bottom die z = 0.
      for (auto& x : p.position)
        x = Vec<S, 3>(x[0], x[2] - S(0.5) * billet.height, x[1] + billet.radius);
    }
  }
  if (contact == DieContact::kSymmetryPlane) {
    p.mirror[Dim - 1] = true;  // the bottom die face z = 0
    p.top_mirror = true;       // the top die face z = H0
    p.top_plane = billet.DieGap();
  }
  return p;
}

namespace {

// Quasi-static mass scaling: the density factor that brings the dilatational wave speed down to
// wave_speed_over_ram_speed x the largest ram speed (never below 1).
template <typename S>
SolverConfig<S> ScaledSolverConfig(const PressConfig<S>& c) {
  SolverConfig<S> solver = c.solver;
  // No inertia in the implicit model, so nothing to scale.
  if (c.wave_speed_over_ram_speed > S(0) && c.integration == Integration::kExplicit) {
    const auto lame = LameFromYoung(c.material.youngs_modulus, c.material.poisson_ratio);
    const S wave_speed = sqrt(lame.p_wave() / c.material.density);
    const S target = c.wave_speed_over_ram_speed * c.max_ram_speed;
    solver.mass_scaling = std::max(S(1), (wave_speed / target) * (wave_speed / target));
  }
  return solver;
}

const char* FormulationName(Formulation f) {
  return f == Formulation::kTotalLagrangian ? "total-lagrangian" : "updated-lagrangian";
}

}  // namespace

// The combinations a formulation does not support, named by their case keys
// (solver/sim/case.hpp); the case reader reports them first, with the file and line.
template <typename S, int Dim, typename Solver>
const PressConfig<S>& PressModel<S, Dim, Solver>::Validated(const PressConfig<S>& config) {
  if (config.formulation != kFormulation) {
    throw std::invalid_argument(std::string("press: solver.formulation = \"") +
                                FormulationName(config.formulation) + "\" given to the " +
                                FormulationName(kFormulation) + " press model");
  }
  if (config.integration == Integration::kImplicitQuasiStatic) {
    const std::string with =
        " is not supported with solver.integration = \"implicit-quasi-static\"";
    if (!kTotalLagrangian) {
      throw std::invalid_argument("press: solver.formulation = \"updated-lagrangian\"" + with);
    }
    if (!std::is_same_v<S, double>) {
      throw std::invalid_argument(std::string("press: a ") +
                                  (ScalarTraits<S>::kFixedPoint ? "fixed-point" : "float") +
                                  " scalar" + with + " (it runs in double)");
    }
    if (config.billet.model == BilletModel::kLateral3D) {
      throw std::invalid_argument("press: billet.model = \"lateral-3d\"" + with);
    }
    const auto& o = config.implicit;
    if (!(o.max_increment_over_gap > S(0) && o.max_increment_over_gap <= S(0.1)) ||
        !(o.min_increment_over_gap > S(0) && o.min_increment_over_gap < o.max_increment_over_gap)) {
      throw std::invalid_argument(
          "press: implicit increments: need 0 < min_increment_over_gap < max_increment_over_gap "
          "<= 0.1, got " +
          std::to_string(double(o.min_increment_over_gap)) + " and " +
          std::to_string(double(o.max_increment_over_gap)));
    }
  }
  if constexpr (!kTotalLagrangian) {
    const std::string with = " is not supported with solver.formulation = \"updated-lagrangian\"";
    if (config.dies.contact == DieContact::kSymmetryPlane) {
      throw std::invalid_argument("press: dies.contact = \"symmetry-plane\"" + with +
                                  " (penalty contact only: contact = \"penalty\")");
    }
    if (config.billet.model == BilletModel::kQuarter3D) {
      throw std::invalid_argument("press: billet.model = \"quarter-3d\" (symmetry planes)" + with);
    }
    if (config.thermal.enabled) {
      throw std::invalid_argument("press: heat (the [thermal] table)" + with);
    }
  }
  return config;
}

template <typename S, int Dim, typename Solver>
auto PressModel<S, Dim, Solver>::SolverConfigOf(const PressConfig<S>& config) -> SolverSettings {
  if constexpr (kTotalLagrangian) {
    return ScaledSolverConfig(config);
  } else {
    UlsphConfig<S> c = UlsphConfigFrom(ScaledSolverConfig(config));
    c.artificial_stress = config.updated_lagrangian.artificial_stress;
    c.neighbour_capacity_factor = config.updated_lagrangian.neighbour_capacity_factor;
    c.cell_capacity_factor = config.updated_lagrangian.cell_capacity_factor;
    return c;
  }
}

template <typename S, int Dim, typename Solver>
PressModel<S, Dim, Solver>::PressModel(const PressConfig<S>& config)
    : config_(Validated(config)),
      particles_(MakeBillet<S, Dim>(config.billet, config.dies.contact)),
      solver_(particles_, config.material, SolverConfigOf(config)),
      dies_(config.dies, particles_.geometry, particles_.position, particles_.spacing,
            config.material.youngs_modulus) {
  if (!(config.max_ram_speed > S(0))) {
    throw std::invalid_argument("press: max_ram_speed must be > 0 m/s, got " +
                                std::to_string(double(config.max_ram_speed)));
  }
  if (!(config.dies.friction_coefficient >= S(0) && config.dies.friction_coefficient <= S(2))) {
    throw std::invalid_argument(
        "dies: friction_coefficient = " + std::to_string(double(config.dies.friction_coefficient)) +
        " is outside [0, 2]");
  }
  dt_ = solver_.StableTimeStep();
  if constexpr (kTotalLagrangian && std::is_same_v<S, double>) {
    if (config.integration == Integration::kImplicitQuasiStatic) {
      implicit_ = std::make_unique<QuasiStaticSolver<double, Dim>>(
          solver_.model(), config.material, solver_.config(), config.dies, config.billet.DieGap(),
          config.implicit.newton);
      // The nominal increment's time at the largest ram speed.
      dt_ = config.implicit.max_increment_over_gap * config.billet.DieGap() / config.max_ram_speed;
    }
  }
  symmetry_factor_ = config.billet.model == BilletModel::kQuarter3D ? S(4) : S(1);
  // Four times the stiffness of one particle layer under the whole die face: stiffer than the
  // billet's response to the plane, so the release iteration converges without overshoot.
  const auto lame = LameFromYoung(config.material.youngs_modulus, config.material.poisson_ratio);
  const S face = Pi<S>() * config.billet.radius * config.billet.radius / symmetry_factor_;
  release_stiffness_ = S(4) * lame.p_wave() * face / particles_.spacing;
  // 2 zeta omega with zeta = 1/2 and omega = 2 pi / (4 H0 / c), the first axial mode.
  release_damping_ = Pi<S>() * solver_.WaveSpeed() / (S(2) * config.billet.DieGap());
  neighbours_ = FindInitialNeighbours<S, Dim>(
      particles_.position,
      KernelSupportFactor<S>() * config.solver.kernel.h_over_dx * particles_.spacing);
  if (config.thermal.enabled) SetUpHeat();
  Reset(config.initial_temperature);
}

// Surface faces of the lattice (solver/heat/thermal.hpp): free faces convect to the air, the faces
// on the die planes (normal +-e_z on a symmetry-plane die) conduct to the dies.
template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::SetUpHeat() {
  if constexpr (!kHeat) {
    throw std::invalid_argument(
        "press: heat (the [thermal] table) is not supported with solver.scalar = \"fixed\" (the "
        "conduction solver runs CVODE in double); the fixed-point model is isothermal");
  } else if constexpr (kTotalLagrangian) {
    SetUpHeatOnReferenceModel();
  }
}

template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::SetUpHeatOnReferenceModel() requires(
    kIsTotalLagrangian<S, Dim, Solver> && !ScalarTraits<S>::kFixedPoint) {
  // Also constrained by `requires` above; the test is repeated here because clang 14 still
  // instantiates the body for the updated-Lagrangian model in its explicit instantiation.
  if constexpr (kTotalLagrangian && kHeat) {
    if (config_.billet.hexagonal_spacing > S(0)) {
      // FindSurfaceFaces reads the faces of a cubic lattice's cells.
      throw std::invalid_argument(
          "press: heat (the [thermal] table) needs the cubic lattice; billet.lattice = "
          "\"hexagonal\" has no cell faces for the die contact and the air");
    }
    constexpr int z = Dim - 1;
    heat_ = std::make_unique<HeatConduction<S, Dim>>(solver_.model(), config_.thermal.material,
                                                     config_.thermal.config);
    const auto faces =
        FindSurfaceFaces(solver_.model(), Dim == 2 ? SurfaceShape::kBox : SurfaceShape::kCylinder);
    const std::size_t n = particles_.size();
    die_face_.assign(n, 0);
    heat_accumulated_.assign(n, S(0));
    heat_source_.assign(n, S(0));
    using Faces = SurfaceFaces<S, Dim>;
    for (std::size_t i = 0; i < n; ++i) {
      S free_area = S(0);
      Vec<S, Dim> free_normal = Vec<S, Dim>::Zero();
      for (int a = 0; a < Dim; ++a) {
        for (bool positive : {true, false}) {
          const S area = faces.area[i][static_cast<std::size_t>(Faces::Face(a, positive))];
          free_area += area;
          free_normal[a] += (positive ? area : -area);
        }
      }
      heat_->convection_area()[i] = free_area;
      if (free_area > S(0)) heat_->convection_normal()[i] = free_normal.normalized();
      const S top = faces.plane_area[i][static_cast<std::size_t>(Faces::Face(z, true))];
      const S bottom = faces.plane_area[i][static_cast<std::size_t>(Faces::Face(z, false))];
      if (top > S(0) || bottom > S(0)) {
        die_face_[i] = top > S(0) ? 1 : -1;
        heat_->contact_area()[i] = top + bottom;
        Vec<S, Dim> normal = Vec<S, Dim>::Zero();
        normal[z] = top > S(0) ? S(1) : S(-1);
        heat_->contact_normal()[i] = normal;
      }
    }
    if (config_.dies.contact != DieContact::kSymmetryPlane) {
      // Without die planes the lattice sees the die faces as free: take the top and bottom layers.
      for (std::size_t i = 0; i < n; ++i) {
        const S zi = particles_.position[i][z], dx = particles_.spacing;
        const S face = Dim == 2 ? S(2) * Pi<S>() * particles_.position[i][0] * dx : dx * dx;
        if (zi < dx || zi > config_.billet.DieGap() - dx) {
          die_face_[i] = zi < dx ? -1 : 1;
          heat_->contact_area()[i] = face;
          Vec<S, Dim> normal = Vec<S, Dim>::Zero();
          normal[z] = zi < dx ? S(-1) : S(1);
          heat_->contact_normal()[i] = normal;
          heat_->convection_area()[i] = std::max(S(0), heat_->convection_area()[i] - face);
        }
      }
    }
    SetDieTemperatures(config_.thermal.top_die_temperature, config_.thermal.bottom_die_temperature);
  }
}

template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::SetDieTemperatures(S top, S bottom) {
  if constexpr (kHeat) {
    if (!heat_) return;
    for (std::size_t i = 0; i < die_face_.size(); ++i) {
      heat_->contact_temperature()[i] = die_face_[i] > 0 ? top : bottom;
    }
  } else {
    (void)top;
    (void)bottom;
  }
}

template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::Reset(S billet_temperature) {
  std::fill(heat_accumulated_.begin(), heat_accumulated_.end(), S(0));
  if constexpr (kHeat) {
    if (heat_) heat_->Reset();
  }
  dies_.ResetFriction();
  top_plane_ = config_.billet.DieGap();
  released_ = false;
  if constexpr (kTotalLagrangian) solver_.SetTopPlane(top_plane_, S(0));
  solver_.ResetToReference(billet_temperature);
  stroke_ = S(0);
  die_velocity_ = S(0);
  loads_ = {};
  if (implicit_) {
    implicit_->Reset();
    increment_ = config_.implicit.max_increment_over_gap * config_.billet.DieGap();
    increment_report_ = {};
    solved_stroke_ = previous_stroke_ = solved_time_ = S(0);
    solved_load_top_ = solved_load_bottom_ = previous_load_top_ = previous_load_bottom_ = S(0);
    solved_increments_ = 0;
    thermal_time_ = S(0);
  }
}

// Contact with the two flat dies (solver/contact/die_contact.hpp). With symmetry-plane dies the
// image forces are the normal forces (already in the internal forces) and the dies add friction.
template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::AddContactForces(const State<S, Dim>& state,
                                                  std::vector<Vec<S, Dim>>& forces) {
  if (config_.dies.contact == DieContact::kPenalty) {
    loads_ =
        dies_.AddPenaltyForces(config_.billet.DieGap() - stroke_, dt_, state.x, state.v, forces);
    return;
  }
  if constexpr (kTotalLagrangian) AddFrictionOnSymmetryPlanes(state, forces);
}

template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::AddFrictionOnSymmetryPlanes(
    const State<S, Dim>& state,
    std::vector<Vec<S, Dim>>& forces) requires(kIsTotalLagrangian<S, Dim, Solver>) {
  // (The test again: see SetUpHeatOnReferenceModel.)
  if constexpr (kTotalLagrangian) {
    auto images = [this](std::size_t i, S& n_top, S& n_bottom) {
      n_top = solver_.TopPlaneForce(i);
      n_bottom = solver_.BottomPlaneForce(i);
    };
    const S layer = particles_.spacing * top_plane_ / config_.billet.DieGap();
    loads_ =
        dies_.AddFrictionOnPlanes(top_plane_, layer, step_dt_, state.x, state.v, images, forces);
    if (released_) {
      // Let go of, the mass-scaled billet would ring in its first mode with the elastic energy
      // of the forming load (kilonewtons on the bottom die for seconds): a quasi-static model
      // damps it instead, mass-proportionally at about half the critical damping of that mode.
      for (std::size_t i = 0; i < forces.size(); ++i) {
        forces[i] -= (release_damping_ * solver_.mass(i)) * state.v[i];
      }
    }
  }
}

// A symmetry plane pulls as well as pushes: left at the die face when the ram retracts, it would
// hold the billet's top in tension. The dies are unilateral instead: the plane goes where the
// billet puts it, z + load / k per step (k, release_stiffness_, is stiffer than the billet's
// response, so this relaxes to zero load without overshoot), except that the die face, when
// lower, pushes it down. In compression the load is positive and the die always wins.
template <typename S, int Dim, typename Solver>
S PressModel<S, Dim, Solver>::ReleasedTopPlane(S die) const {
  return std::min(die, top_plane_ + loads_.top / release_stiffness_);
}

template <typename S, int Dim, typename Solver>
StepReport PressModel<S, Dim, Solver>::AdvanceTo(S t_end, S stroke_end) {
  StepReport report;
  const S t0 = solver_.state().time;
  if (!(t_end > t0)) return report;
  if constexpr (kTotalLagrangian) {
    if (implicit_) return AdvanceImplicitly(t_end, stroke_end);
  }
  const S stroke0 = stroke_;
  const auto steps = static_cast<std::int64_t>(ceil((t_end - t0) / dt_));
  const S dt = (t_end - t0) / S(steps);
  step_dt_ = dt;  // the friction springs take v_t dt of this step
  die_velocity_ = (stroke_end - stroke0) / (t_end - t0);
  if (solver_.state().steps == 0) StartInHomogeneousFlow();
  for (std::int64_t s = 1; s <= steps; ++s) {
    stroke_ = stroke0 + (stroke_end - stroke0) * S(s) / S(steps);
    const S die = config_.billet.DieGap() - stroke_;
    const S plane =
        config_.dies.contact == DieContact::kSymmetryPlane ? ReleasedTopPlane(die) : die;
    if constexpr (kTotalLagrangian) solver_.SetTopPlane(plane, (plane - top_plane_) / dt);
    top_plane_ = plane;
    released_ = plane < die;
    report = solver_.Step(dt, [this](const State<S, Dim>& st, std::vector<Vec<S, Dim>>& f) {
      AddContactForces(st, f);
    });
    if (report.status != StepStatus::kOk) return report;
    AccumulateHeat(dt);
  }
  return FinishThermalInterval(t_end - t0, report);
}

template <typename S, int Dim, typename Solver>
StepReport PressModel<S, Dim, Solver>::Dwell(S duration, int heat_steps) requires(
    kIsTotalLagrangian<S, Dim, Solver>) {
  // (The test again: see SetUpHeatOnReferenceModel.)
  if constexpr (kTotalLagrangian) {
    if (!(duration > S(0))) return {};
    solver_.mutable_state().time += duration;
    if (implicit_) {
      // Shift the implicit timeline past the dwell: the next increment then divides its travel by
      // the time the die moved, not by the dwell, and the next thermal interval (the plastic heat
      // pending since the last one) keeps its own length.
      solved_time_ += duration;
      thermal_time_ += duration;
    }
    if constexpr (kHeat) {  // the fixed-point model is isothermal
      if (!heat_) return {};
      const int steps = std::max(1, heat_steps);
      std::fill(heat_source_.begin(), heat_source_.end(), S(0));  // no plastic work while held
      for (int k = 0; k < steps; ++k) {
        thermal_report_ = heat_->Advance(duration / S(steps), solver_.state().F, heat_source_,
                                         solver_.temperature());
        if (thermal_report_.status != ThermalStatus::kOk) {
          return {StepStatus::kThermalFailure, -1};
        }
      }
    } else {
      (void)heat_steps;
    }
    return {};
  } else {
    return {};
  }
}

template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::AccumulateHeat(S dt) {
  if (!heat_) return;
  const auto& q = solver_.state().heat_source;
  for (std::size_t i = 0; i < q.size(); ++i)
    heat_accumulated_[i] += q[i] * dt;
}

// With heat on, the temperatures advance over the whole interval in one thermal step (operator
// split), with the plastic heat of the interval as the source.
template <typename S, int Dim, typename Solver>
StepReport PressModel<S, Dim, Solver>::FinishThermalInterval(S interval, StepReport report) {
  if constexpr (kHeat) {
    if (!heat_) return report;
    for (std::size_t i = 0; i < heat_source_.size(); ++i) {
      heat_source_[i] = heat_accumulated_[i] / interval;
      heat_accumulated_[i] = S(0);
    }
    thermal_report_ =
        heat_->Advance(interval, solver_.state().F, heat_source_, solver_.temperature());
    if (thermal_report_.status != ThermalStatus::kOk) report = {StepStatus::kThermalFailure, -1};
  } else {
    (void)interval;
  }
  return report;
}

// Implicit quasi-static increments over [t0, t_end] with the die moving linearly to stroke_end:
// as many increments as the current increment size asks for (at least one), each cut back on
// failure. The increment size then adapts: halved after an increment that needed more than the
// target Newton iterations or raised the billet's largest plastic strain by more than the
// limit, grown by half after an easy
// one, never above the configured largest.
//
// While the die moves down in steady flow (two increments done, the die pushing), an interval
// that ends less than solve_travel_over_gap past the last increment is not solved: the loads are
// the linear extrapolation of the last two increments in stroke and the fields and temperatures
// those of the last increment (the thermal step, with the plastic heat, follows at the next
// solved increment over the whole time since the previous one). That lets a twin fed every 10 ms
// solve every few samples instead of every one.
template <typename S, int Dim, typename Solver>
StepReport PressModel<S, Dim, Solver>::AdvanceImplicitly(S t_end, S stroke_end) requires(
    kIsTotalLagrangian<S, Dim, Solver>) {
  // (The test again: see SetUpHeatOnReferenceModel.)
  if constexpr (kTotalLagrangian) {
    auto& state = solver_.mutable_state();
    const S t0 = state.time;
    die_velocity_ = (stroke_end - stroke_) / (t_end - t0);
    const S ahead = stroke_end - solved_stroke_;
    if (solved_increments_ >= 2 && !released_ && ahead >= S(0) &&
        ahead < config_.implicit.solve_travel_over_gap * config_.billet.DieGap()) {
      const S span = solved_stroke_ - previous_stroke_;
      stroke_ = stroke_end;
      loads_.top = solved_load_top_ + (solved_load_top_ - previous_load_top_) * ahead / span;
      loads_.bottom =
          solved_load_bottom_ + (solved_load_bottom_ - previous_load_bottom_) * ahead / span;
      state.time = t_end;
      return {};  // the heat follows with the next solved increment
    }
    state.time = solved_time_;  // the increments start where the last one ended
    const S stroke0 = solved_stroke_, time0 = solved_time_;
    const auto count = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(ceil(abs(stroke_end - stroke0) / increment_ - S(1e-9))));
    StepReport report;
    for (std::int64_t k = 1; k <= count; ++k) {
      const S t = time0 + (t_end - time0) * S(k) / S(count);
      report = IncrementTo(t, stroke0 + (stroke_end - stroke0) * S(k) / S(count));
      if (report.status != StepStatus::kOk) {
        state.time = t_end;
        return report;
      }
    }
    // One thermal step over everything since the last one (extrapolated intervals included).
    report = FinishThermalInterval(t_end - thermal_time_, report);
    thermal_time_ = t_end;
    return report;
  } else {
    return {};
  }
}

template <typename S, int Dim, typename Solver>
StepReport PressModel<S, Dim, Solver>::IncrementTo(S t, S stroke) {
  if constexpr (kTotalLagrangian && std::is_same_v<S, double>) {
    const auto& o = config_.implicit;
    const S gap = config_.billet.DieGap();
    auto& state = solver_.mutable_state();
    // Pending sub-increments (a stack of ends), cut in halves on failure.
    S ends_t[48], ends_s[48];
    int top = 0;
    ends_t[top] = t;
    ends_s[top++] = stroke;
    while (top > 0) {
      const S te = ends_t[top - 1], se = ends_s[top - 1];
      const S dt = te - state.time;
      S max_strain_before = S(0);
      for (const auto& pt : state.plastic)
        max_strain_before = std::max(max_strain_before, pt.plastic_strain);
      const IncrementReport r = implicit_->Increment(state, dt, gap - se, top_plane_);
      increment_report_ = r;
      implicit_totals_.iterations += r.iterations;
      implicit_totals_.tangents += r.tangents;
      implicit_totals_.residuals += r.residuals;
      if (r.status != IncrementStatus::kConverged) {
        ++implicit_totals_.cutbacks;
        const S travel = abs(se - solved_stroke_);
        if (travel <= S(2) * o.min_increment_over_gap * gap || top >= 48) {
          return {StepStatus::kIncrementFailed, r.particle};
        }
        ends_t[top] = S(0.5) * (state.time + te);
        ends_s[top++] = S(0.5) * (solved_stroke_ + se);
        increment_ = std::max(S(0.5) * travel, o.min_increment_over_gap * gap);
        continue;
      }
      --top;
      ++implicit_totals_.increments;
      const S travel = abs(se - solved_stroke_);
      previous_stroke_ = solved_stroke_;
      previous_load_top_ = solved_load_top_;
      previous_load_bottom_ = solved_load_bottom_;
      stroke_ = solved_stroke_ = se;
      solved_time_ = te;
      ++solved_increments_;
      released_ = r.top_released;
      loads_.top = solved_load_top_ = implicit_->load_top();
      loads_.bottom = solved_load_bottom_ = implicit_->load_bottom();
      loads_.contact_radius = implicit_->contact_radius();
      AccumulateHeat(dt);
      S max_strain_step = S(0);
      for (const auto& pt : state.plastic)
        max_strain_step = std::max(max_strain_step, pt.plastic_strain);
      max_strain_step -= max_strain_before;
      const S largest = o.max_increment_over_gap * gap;
      if (r.iterations > o.target_iterations || max_strain_step > o.max_plastic_strain_increment) {
        increment_ = std::max(S(0.5) * travel, o.min_increment_over_gap * gap);
      } else if (r.iterations <= o.target_iterations / 2) {
        increment_ = std::min(largest, std::max(increment_, S(1.5) * travel));
      }
    }
    return {};
  } else {
    (void)t;
    (void)stroke;
    return {StepStatus::kIncrementFailed, -1};
  }
}

template <typename S, int Dim, typename Solver>
PressOutputs<S> PressModel<S, Dim, Solver>::Outputs() const {
  const auto& st = solver_.state();
  const auto& m = particles_;
  PressOutputs<S> out;
  out.time = st.time;
  out.stroke = stroke_;
  out.load_top = loads_.top * symmetry_factor_;
  out.load_bottom = loads_.bottom * symmetry_factor_;
  out.kinetic_energy = solver_.KineticEnergy() * symmetry_factor_;
  out.internal_energy = solver_.WorkEnergy() * symmetry_factor_;
  out.plastic_work = solver_.PlasticWork() * symmetry_factor_;
  S volume = S(0), strain = S(0), temperature = S(0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    volume += m.volume[i];
    strain += m.volume[i] * st.plastic[i].plastic_strain;
    temperature += m.volume[i] * st.temperature[i];
    out.max_plastic_strain = std::max(out.max_plastic_strain, st.plastic[i].plastic_strain);
  }
  out.mean_plastic_strain = strain / volume;
  out.mean_temperature = temperature / volume;
  out.contact_radius = loads_.contact_radius;
  const S H0 = config_.billet.DieGap(), H = H0 - stroke_;
  out.true_strain = log(H0 / H);
  const S A0 = Pi<S>() * config_.billet.radius * config_.billet.radius;
  out.true_stress = out.load_top / (A0 * H0 / H);
  return out;
}

// A billet at rest hit by a die at full speed rings in its lowest mode, which the mass scaling
// makes slow (tens of ms) and loud (tens of kN). It starts instead in the homogeneous upsetting
// flow the die is about to impose: v_z = -v_die z / H0 and, incompressible, a radial
// v_die r / (2 H0). (Not for the lateral test, whose flow is not homogeneous.)
template <typename S, int Dim, typename Solver>
void PressModel<S, Dim, Solver>::StartInHomogeneousFlow() {
  if (config_.billet.model == BilletModel::kLateral3D || die_velocity_ == S(0)) return;
  const S rate = die_velocity_ / config_.billet.height;  // [1/s]
  if constexpr (kTotalLagrangian) {
    solver_.SetTopPlane(config_.billet.height - stroke_, -die_velocity_);
  }
  solver_.SetInitialState([](const Vec<S, Dim>&) { return Vec<S, Dim>::Zero(); },
                          [rate](const Vec<S, Dim>& X) {
                            Vec<S, Dim> v = (S(0.5) * rate) * X;
                            v[Dim - 1] = -rate * X[Dim - 1];
                            return v;
                          });
}

template <typename S, int Dim, typename Solver>
NeighbourhoodMetrics<S> PressModel<S, Dim, Solver>::Neighbourhood() const {
  return MeasureNeighbourhood<S, Dim>(
      particles_.position, solver_.state().x, neighbours_,
      KernelSupportFactor<S>() * config_.solver.kernel.h_over_dx * particles_.spacing);
}

template class PressModel<float, 2>;
template class PressModel<float, 3>;
template class PressModel<double, 2>;
template class PressModel<double, 3>;
template class PressModel<Fixed, 2>;
template class PressModel<Fixed, 3>;
template class PressModel<float, 3, UlsphSolver<float, 3>>;
template class PressModel<double, 3, UlsphSolver<double, 3>>;

}  // namespace forgetwin::solver
