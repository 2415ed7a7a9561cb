// The estimator's command-line options, shared by forge-twin and forge-replay (CLI11).
#pragma once

#include <CLI/CLI.hpp>

#include "twin/estimator.hpp"

namespace forgetwin::twin {

// The options as typed (kN and %), turned into EstimatorOptions by ToOptions() after parsing.
struct EstimatorCli {
  bool enabled = false;
  int particles_across_radius = 0;
  double press_capacity_kN = 0;
  double forecast_reduction_percent = 0;

  EstimatorOptions ToOptions() const {
    return {.enabled = enabled,
            .particles_across_radius = particles_across_radius,
            .press_capacity_N = press_capacity_kN * 1e3,
            .forecast_reduction = forecast_reduction_percent / 100.0};
  }
};

inline void AddEstimatorOptions(CLI::App& app, EstimatorCli& cli) {
  app.add_flag("--estimate", cli.enabled,
               "run the estimator of the friction coefficient mu and the billet's temperature "
               "offset dT from its thermocouple (a few coarse copies of the model beside the "
               "twin's own, twin/estimator.hpp): estimates with 1-sigma bands, the forecast load "
               "at the end of the stroke and alarms");
  app.add_option("--estimator-across", cli.particles_across_radius,
                 "particles across the radius of the estimator's model copies (default 8)")
      ->check(CLI::Range(2, 64));
  app.add_option("--press-capacity", cli.press_capacity_kN,
                 "press capacity, kN: the estimator forecasts the stroke where the load reaches "
                 "it and raises an alarm when that is within the forecast stroke (default none)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--forecast-reduction", cli.forecast_reduction_percent,
                 "height reduction the estimator forecasts the load at, % (default: the case's "
                 "end_reduction_percent)")
      ->check(CLI::Range(0.0, 99.0));
}

}  // namespace forgetwin::twin
