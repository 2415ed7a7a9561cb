#include "twin/twin_model.hpp"

#include "solver/scalar/model_units.hpp"

namespace forgetwin::twin {

namespace {

using solver::model_units::UnitsOf;

template <typename S>
solver::PressConfig<S> ConfigIn(const solver::PressConfig<double>& press) {
  if constexpr (std::is_same_v<S, double>) {
    return press;
  } else {
    return solver::model_units::ToModelUnits<S>(press);
  }
}

// PressModel<S, 2> with the SI boundary of TwinModel.
template <typename S>
class ScalarTwinModel final : public TwinModel {
 public:
  using U = UnitsOf<S>;

  explicit ScalarTwinModel(const solver::PressConfig<double>& press)
      : TwinModel(press), model_(ConfigIn<S>(press)) {}

  solver::ScalarType scalar() const override {
    if constexpr (std::is_same_v<S, double>) return solver::ScalarType::kDouble;
    if constexpr (std::is_same_v<S, float>) return solver::ScalarType::kFloat;
    return solver::ScalarType::kFixed;
  }
  void Reset(double billet_temperature_K) override { model_.Reset(S(billet_temperature_K)); }
  void SetDieTemperatures(double top_K, double bottom_K) override {
    model_.SetDieTemperatures(S(top_K), S(bottom_K));
  }
  solver::StepReport AdvanceTo(double t_s, double stroke_m) override {
    return model_.AdvanceTo(S(t_s * U::kTime), S(stroke_m * U::kLength));
  }
  solver::StepReport Dwell(double duration_s, int heat_steps) override {
    return model_.Dwell(S(duration_s * U::kTime), heat_steps);
  }
  solver::PressOutputs<double> Outputs() const override {
    if constexpr (std::is_same_v<S, double>) {
      return model_.Outputs();
    } else {
      return solver::model_units::ToSiUnits(model_.Outputs());
    }
  }
  double time_s() const override { return Si(model_.solver().state().time, U::kTime); }
  std::int64_t steps() const override { return model_.solver().state().steps; }
  double time_step_s() const override { return Si(model_.time_step(), U::kTime); }
  bool is_implicit() const override { return model_.is_implicit(); }
  std::size_t particle_count() const override { return model_.particles().size(); }
  double spacing_m() const override { return Si(model_.particles().spacing, U::kLength); }
  Eigen::Vector2d reference_position(std::size_t i) const override {
    const auto& X = model_.particles().position[i];
    return {Si(X[0], U::kLength), Si(X[1], U::kLength)};
  }
  ParticleSample particle(std::size_t i) const override {
    const auto& state = model_.solver().state();
    const auto& F = state.F[i];
    return {.x = {Si(state.x[i][0], U::kLength), Si(state.x[i][1], U::kLength)},
            .F = (Eigen::Matrix2d() << static_cast<double>(F(0, 0)), static_cast<double>(F(0, 1)),
                  static_cast<double>(F(1, 0)), static_cast<double>(F(1, 1)))
                     .finished(),
            .plastic_strain = static_cast<double>(state.plastic[i].plastic_strain),
            .temperature_K = static_cast<double>(state.temperature[i])};
  }

 private:
  static double Si(S value, double factor) { return static_cast<double>(value) / factor; }

  solver::PressModel<S, 2> model_;
};

}  // namespace

std::unique_ptr<TwinModel> MakeTwinModel(const solver::PressConfig<double>& press,
                                         solver::ScalarType scalar) {
  switch (scalar) {
    case solver::ScalarType::kFloat:
      return std::make_unique<ScalarTwinModel<float>>(press);
    case solver::ScalarType::kFixed:
      return std::make_unique<ScalarTwinModel<solver::Fixed>>(press);
    case solver::ScalarType::kDouble:
      break;
  }
  return std::make_unique<ScalarTwinModel<double>>(press);
}

}  // namespace forgetwin::twin
