// The twin's press model behind one interface (issue 13): the axisymmetric PressModel in the
// scalar the case chooses ([solver] scalar = "double" | "float" | "fixed"), with SI doubles at the
// boundary whatever the model computes in. TwinCore and FieldSampler talk to this interface only,
// so the same twin runs every scalar, and the model itself is the one PressModel template (no
// copy per scalar). One virtual call per model operation: nothing next to a solver step.
//
// Fixed runs in mm-ms-g (solver/scalar/model_units.hpp): times and strokes are converted on the
// way in, outputs and particle fields on the way out. Fixed has no heat and no implicit
// integrator; MakeTwinModel refuses such a case naming the key. An overflow inside the fixed-point
// model comes back as StepStatus::kScalarOverflow with the operation and the quantity it hit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "solver/press/press_model.hpp"

namespace forgetwin::twin {

// One particle of the axisymmetric model, SI.
struct ParticleSample {
  Eigen::Vector2d x;      // current (r, z), m
  Eigen::Matrix2d F;      // deformation gradient in the r-z plane, 1
  double plastic_strain;  // equivalent plastic strain, 1
  double temperature_K;   // K
};

class TwinModel {
 public:
  virtual ~TwinModel() = default;

  // The SI configuration the model was built from.
  const solver::PressConfig<double>& config() const { return config_; }
  virtual solver::ScalarType scalar() const = 0;

  // As PressModel: the next billet from the reference state at a temperature, K.
  virtual void Reset(double billet_temperature_K) = 0;
  // Die temperatures for the contact conductance, K.
  virtual void SetDieTemperatures(double top_K, double bottom_K) = 0;
  // To press time t_s (s) with the top die moving linearly to stroke_m (m, downwards positive).
  virtual solver::StepReport AdvanceTo(double t_s, double stroke_m) = 0;
  // Mechanics held for duration_s (s), heat in heat_steps steps (PressModel::Dwell).
  virtual solver::StepReport Dwell(double duration_s, int heat_steps) = 0;
  virtual solver::PressOutputs<double> Outputs() const = 0;

  virtual double time_s() const = 0;       // model time, s
  virtual std::int64_t steps() const = 0;  // solver steps since the start, 1
  virtual double time_step_s() const = 0;  // explicit step (implicit: largest increment), s
  virtual bool is_implicit() const = 0;
  virtual std::size_t particle_count() const = 0;
  virtual double spacing_m() const = 0;  // reference lattice spacing dx, m
  // Reference (r, z) of particle i, m.
  virtual Eigen::Vector2d reference_position(std::size_t i) const = 0;
  virtual ParticleSample particle(std::size_t i) const = 0;

 protected:
  explicit TwinModel(const solver::PressConfig<double>& config) : config_(config) {}

 private:
  solver::PressConfig<double> config_;
};

// The axisymmetric press model of `press` in `scalar` (allocates). Throws std::invalid_argument
// naming the case key for what that scalar's model does not run or a value out of its range.
std::unique_ptr<TwinModel> MakeTwinModel(const solver::PressConfig<double>& press,
                                         solver::ScalarType scalar);

}  // namespace forgetwin::twin
