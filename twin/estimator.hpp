// The twin's estimator (issue 14): what the press cannot measure, from the load it does measure.
//
// Two unknowns: the dies' Coulomb friction coefficient mu and the billet's temperature offset dT
// from its thermocouple. A few copies of the press model ("members") run in step with the twin's
// own model, on the same measured ram motion and die temperatures, each at fixed parameters
// (the implicit quasi-static model with penalty die faces, whatever the twin's own model runs):
//   - one member per friction node mu_1 < ... < mu_m at dT = 0 (the thermocouple's reading),
//   - two members at the reference node mu_r and dT = -/+ temperature_step_K.
// Between the members the measured load z is modelled in ln load as
//   ln z = ln P(mu) + D(dT) + b + v,                                                      (1)
//   ln P(mu)  piecewise linear in mu through the friction members' loads,
//   D(dT)     piecewise linear in dT through the dT members' ln load minus the reference's
//             (0 at dT = 0; extrapolated linearly beyond the steps): the temperature effect is
//             taken to be the same at every mu. Two members, not one: the effect is not
//             symmetric (the 7075 table's flow stress at low strain rises with T between some of
//             its curves, so a hotter billet needs a little more load early in the stroke and
//             much less later; a colder one much more early),
//   b         the model's own error (resolution, flow law): a random walk in ln load,
//   v         white: the load cell's noise, sigma_N / z, and a small white model error.
// (1) is linear in b and strongly non-linear in mu (the friction effect saturates once the
// centre of the die face sticks: CalculiX's upsetting at 33 % gives the same load within 0.1 %
// for mu = 0.1, 0.2 and 0.3, tests/data/calculix/) and in dT. So the filter is marginalised
// (Rao-Blackwellised): a grid over (mu, dT) carries a weight per node, and each node a scalar
// Kalman filter of b with its likelihood. Where mu cannot be told from the load the weights stay
// spread, and mu's sigma says so; the estimates are the mixture's moments.
//
// Updates: at most one per min_update_travel_over_gap of die travel while the die moves down in
// contact, once past min_stroke_over_gap (the start of the stroke, where the flow curves are
// least certain and the members' loads least ordered, would pull b and dT astray), on a valid
// measured load.
//
// Forecast: at start-up every member runs the case's nominal stroke (the case's ram speed, die
// and billet temperatures) to forecast_stroke_m and keeps its ln load on a grid of strokes, the
// reference trajectory R_i(s). During a stroke at s, member i's forecast of s_f is
// ln R_i(s_f) + (ln P_i(s) - ln R_i(s)) (its own deviation from the nominal stroke carried
// forward), and the mixture of (1) over those gives the forecast with its band; the same along
// the grid, at the posterior mean, gives the stroke at which the load reaches the press capacity.
//
// Campaign (strokes of one campaign, friction drifting from billet to billet): at each new
// stroke mu's marginal weights are blurred by a Gaussian random walk of friction_walk_per_stroke
// and a fraction friction_prior_mix of the prior is mixed in (a step in mu is then found within
// a stroke); dT and b restart from their priors (each billet has its own temperature). A new
// campaign (ResetCampaign) restarts mu from its prior as well.
//
// Memory is sized in the constructor; nothing allocates per sample.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "solver/press/press_model.hpp"

namespace forgetwin::twin {

struct EstimatorConfig {
  bool enabled = false;
  int particles_across_radius = 8;  // the members' resolution, 1
  // Die travel between the members' solved increments (the loads are extrapolated in between,
  // PressModel's solve_travel_over_gap), fraction of the die gap [-].
  double member_solve_travel_over_gap = 0.01;
  // Friction members' mu, increasing, >= 0 [-]; the grid spans [mu_nodes.front(), back()].
  std::vector<double> mu_nodes{0.0, 0.12, 0.4};
  int reference_node = 1;          // index of the node the dT members share [-]
  double temperature_step_K = 25;  // the dT members' offsets -/+ this [K], > 0
  int mu_grid_points = 41;         // posterior grid over mu, from mu_nodes' first to last [-]
  double dT_grid_max_K = 60;       // posterior grid over dT: [-max, max] [K]
  int dT_grid_points = 61;         // [-]
  // Priors: mu Gaussian (truncated to the grid), dT Gaussian, the model error b Gaussian in ln
  // load with a random walk per die travel of one initial gap.
  double prior_mu = 0.15, prior_mu_sigma = 0.2;  // [-]
  double prior_dT_K = 0, prior_dT_sigma_K = 25;  // [K]
  double model_error_sigma = 0.01;               // b's prior, in ln load [-]
  double model_error_walk_per_gap = 0.04;        // b's random walk per gap of travel [-]
  double white_model_error = 0.003;              // part of v, in ln load [-]
  double load_noise_N = 30;                      // the load cell's noise, 1 sigma [N]
  double min_stroke_over_gap = 0.08;             // first update at this die travel [-]
  double min_update_travel_over_gap = 0.005;     // die travel between updates [-]
  // Campaign forgetting, per new stroke.
  double friction_walk_per_stroke = 0.03;  // [-]
  double friction_prior_mix = 0.05;        // [-]
  // Forecast.
  double forecast_stroke_m = 0;        // die travel to forecast [m]; > 0 when enabled
  int forecast_grid_points = 101;      // reference trajectory nodes [-]
  double forecast_model_error = 0.01;  // ln-load error of a forecast over the whole stroke [-]
  double press_capacity_N = 0;         // 0 = none [N]
  // Alarms.
  double alarm_friction = 0.25;      // mu above this [-]
  double alarm_temperature_K = 20;   // |dT| above this [K]
  double alarm_residual_sigmas = 4;  // |normalised residual| above this [-]
  int alarm_residual_samples = 10;   // ... for this many usable samples in a row [-]
  // A load sample further than this from the estimate (normalised residual) is not used: the
  // ram's turn at the bottom of a stroke (the filtered die position still going down while the
  // load falls), a load-cell glitch. Counted in Estimate::outliers [-].
  double outlier_sigmas = 6;
};

// What forge-twin's and forge-replay's command lines set.
struct EstimatorOptions {
  bool enabled = false;
  int particles_across_radius = 0;  // 0 = EstimatorConfig's default
  double press_capacity_N = 0;      // 0 = none [N]
  double forecast_reduction = 0;    // height reduction to forecast, 0 = the case's end [-]
};

// The configuration of `options` for a case whose run ends at die travel end_stroke_m [m] in a
// die gap of gap_m [m]. Throws std::invalid_argument on a forecast outside the gap.
EstimatorConfig EstimatorConfigFor(const EstimatorOptions& options, double end_stroke_m,
                                   double gap_m);

// The estimate after a sample.
struct Estimate {
  bool valid = false;               // the members ran this stroke (false before the first contact)
  int updates = 0;                  // load samples used this stroke
  int outliers = 0;                 // load samples left out this stroke (outlier_sigmas)
  int campaign_strokes = 0;         // strokes carried over since the campaign began
  double mu = 0, mu_sigma = 0;      // [-]
  double dT_K = 0, dT_sigma_K = 0;  // [K]
  double corrected_load_N = 0, corrected_sigma_N = 0;  // [N]
  double forecast_load_N = 0, forecast_sigma_N = 0;    // [N], NaN before the stroke has begun
  double capacity_stroke_m = 0;                        // [m], NaN when not reached
  double normalised_residual = 0;                      // [-]
  std::int32_t alarms = 0;                             // lcmt_twin_estimate::ALARM_* bits
};

class Estimator {
 public:
  using Model = solver::PressModel<double, 2>;

  // Builds the members from the twin's case `press` (axisymmetric; their resolution and penalty
  // die faces from `config`) and runs their reference trajectories at `ram_speed_m_per_s`
  // (allocates; takes a few member strokes of time). Throws std::invalid_argument naming the
  // setting on a bad configuration.
  Estimator(const solver::PressConfig<double>& press, const EstimatorConfig& config,
            double ram_speed_m_per_s);
  ~Estimator();

  // A new stroke: the members back to their reference state at the thermocouple's reading [K]
  // plus their offsets; the campaign's forgetting rule applied. Allocation-free.
  void BeginStroke(double billet_thermocouple_K);
  // The members advanced to the model time t [s] with the top die at `die_position_m` and the
  // dies at the given temperatures [K]. Returns false when a member failed (no more updates this
  // stroke; failure() says which and why). Allocation-free.
  bool Advance(double t_s, double die_position_m, double top_die_K, double bottom_die_K);
  // A dwell of `duration_s` [s] (the twin's rule, twin_core.hpp): every member holds its
  // mechanics and advances its heat in `heat_steps` steps (PressModel::Dwell). Returns false
  // when a member failed. Allocation-free.
  bool Dwell(double duration_s, int heat_steps);
  struct Failure {
    int member = -1;  // index (friction members first, then the cold and the hot one)
    solver::StepStatus status = solver::StepStatus::kOk;
    double stroke_m = 0;  // die travel it failed at [m]
  };
  bool failed() const { return failed_; }
  const Failure& failure() const { return failure_; }
  // One measured load [N] (NaN: none) at the members' current stroke, `forming` when the die is
  // pressing (contact or forming phase). Fills the estimate. Allocation-free.
  const Estimate& Observe(double measured_load_N, bool forming);
  // mu's prior again (a new campaign).
  void ResetCampaign();
  // What a restart carries over (twin/checkpoint.hpp): the posterior grid's log weights (the
  // next BeginStroke marginalises them into mu's carried weights; campaign_size() values),
  // whether a stroke has begun, and the campaign's strokes. The rest is rebuilt by re-feeding
  // the stroke. Allocation-free.
  std::size_t campaign_size() const { return nodes_.size(); }
  void SaveCampaign(double* log_weights, int& strokes, bool& started) const;
  void RestoreCampaign(const double* log_weights, int strokes, bool started);

  const Estimate& estimate() const { return estimate_; }
  const EstimatorConfig& config() const { return config_; }
  // The members' die travel at the last Observe() [m].
  double stroke_m() const { return stroke_m_; }
  std::size_t members() const { return members_.size(); }
  // Member i's load [N] now (friction members first, then the dT members, cold and hot).
  double member_load_N(std::size_t i) const;

 private:
  struct Node {               // one (mu, dT) of the posterior grid
    double mu = 0, dT_K = 0;  // [-], [K]
    int segment = 0;          // friction members' segment, its lower member index
    double weight = 0;        // fraction along the segment [-]
    double log_weight = 0;
    double m_b = 0, p_b = 0;  // b's mean and variance, in ln load [-]
  };

  void RunReferenceTrajectories(double ram_speed_m_per_s);
  void ResetNodes(bool keep_friction);
  void Update(double ln_z, double r);
  void FillEstimate(double measured_load_N);
  void FillMoments();
  double NormalisedResidual(double measured_load_N) const;
  void Forecast();
  void CapacityStroke();
  // ln P(mu) + D(dT) of (1) for node n from the members' ln loads ln_p [-].
  double LnLoadAt(const Node& n, const double* ln_p) const;
  double LnLoadAt(double mu, double dT_K, const double* ln_p) const;
  double TemperatureEffect(double dT_K, const double* ln_p) const;
  double ForecastLnLoad(std::size_t member, double s_f, double s) const;
  double ReferenceLnLoad(std::size_t member, double s) const;
  // Mixture of (1) over the nodes (weights in scratch_) for the members' ln loads ln_p;
  // extra_variance adds to each node's in ln load. Mean and 1 sigma [N].
  void Mixture(const double* ln_p, double extra_variance, double& mean, double& sigma) const;

  EstimatorConfig config_;
  double gap_m_ = 0;
  std::vector<std::unique_ptr<Model>> members_;
  std::vector<Node> nodes_;
  std::vector<double> prior_log_weight_, scratch_;
  std::vector<double> mu_marginal_, mu_blurred_, mu_prior_;  // per mu grid point
  std::vector<double> reference_;  // [member][grid point] ln load, row-major
  std::vector<double> ln_load_, ln_forecast_;
  double reference_step_m_ = 0;
  double stroke_m_ = 0;  // [m]
  double last_update_stroke_m_ = 0, last_walk_stroke_m_ = 0;
  bool failed_ = false, started_ = false;
  Failure failure_;
  bool forming_ = false;  // the last sample was pressing (no forecast while the die retracts)
  int residual_run_ = 0;  // usable samples in a row beyond alarm_residual_sigmas
  Estimate estimate_;
};

}  // namespace forgetwin::twin
