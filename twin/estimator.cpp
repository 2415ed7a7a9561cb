#include "twin/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "forgetwin/lcmt_twin_estimate.hpp"

namespace forgetwin::twin {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSmallestLoad_N = 1.0;  // ln of loads below this is taken at this [N]

double LnLoad(double load_N) {
  return std::log(std::max(load_N, kSmallestLoad_N));
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("estimator: " + what);
}

void Validate(const EstimatorConfig& c, const solver::PressConfig<double>& press) {
  Require(press.billet.model == solver::BilletModel::kAxisymmetric,
          "the members are axisymmetric: billet.model must be \"axisymmetric\"");
  Require(
      c.particles_across_radius >= 2,
      "particles_across_radius = " + std::to_string(c.particles_across_radius) + "; expected >= 2");
  Require(c.mu_nodes.size() >= 2, "mu_nodes: expected at least two friction coefficients");
  for (std::size_t i = 0; i < c.mu_nodes.size(); ++i) {
    Require(c.mu_nodes[i] >= 0.0 && c.mu_nodes[i] <= 2.0,
            "mu_nodes[" + std::to_string(i) + "] = " + std::to_string(c.mu_nodes[i]) +
                "; expected in [0, 2]");
    Require(i == 0 || c.mu_nodes[i] > c.mu_nodes[i - 1], "mu_nodes: expected increasing values");
  }
  Require(
      c.reference_node >= 0 && c.reference_node < static_cast<int>(c.mu_nodes.size()),
      "reference_node = " + std::to_string(c.reference_node) + "; expected an index of mu_nodes");
  Require(c.temperature_step_K > 0.0 && std::isfinite(c.temperature_step_K),
          "temperature_step_K must be finite and > 0 K");
  Require(c.mu_grid_points >= 2 && c.dT_grid_points >= 2,
          "mu_grid_points and dT_grid_points: expected >= 2");
  Require(c.dT_grid_max_K > 0, "dT_grid_max_K must be > 0 K");
  Require(c.forecast_grid_points >= 2, "forecast_grid_points: expected >= 2");
  const double gap = press.billet.DieGap();
  Require(c.forecast_stroke_m > 0.0 && c.forecast_stroke_m < gap,
          "forecast_stroke_m = " + std::to_string(c.forecast_stroke_m) + " m; expected in (0, " +
              std::to_string(gap) + ") m, the die gap");
  Require(c.prior_mu_sigma > 0 && c.prior_dT_sigma_K > 0 && c.model_error_sigma > 0,
          "prior sigmas must be > 0");
  Require(c.load_noise_N > 0 && c.white_model_error >= 0 && c.model_error_walk_per_gap >= 0,
          "load_noise_N must be > 0 N, white_model_error and model_error_walk_per_gap >= 0");
  Require(c.min_stroke_over_gap >= 0 && c.min_update_travel_over_gap >= 0,
          "min_stroke_over_gap and min_update_travel_over_gap must be >= 0");
  Require(c.friction_walk_per_stroke >= 0 && c.friction_prior_mix >= 0 && c.friction_prior_mix <= 1,
          "friction_walk_per_stroke must be >= 0, friction_prior_mix in [0, 1]");
  Require(c.press_capacity_N >= 0, "press_capacity_N must be >= 0 N (0 = none)");
}

solver::PressConfig<double> MemberConfig(const solver::PressConfig<double>& press,
                                         const EstimatorConfig& c, double mu) {
  solver::PressConfig<double> m = press;
  m.billet.particles_across_radius = c.particles_across_radius;
  // Friction reaches the billet only through penalty die faces (solver/implicit/quasi_static.hpp).
  m.dies.contact = solver::DieContact::kPenalty;
  m.dies.friction_coefficient = mu;
  // Implicit whatever the twin's own model runs: explicit copies with friction would need the
  // time steps of a fine model (issue 12).
  m.integration = solver::Integration::kImplicitQuasiStatic;
  m.formulation = solver::Formulation::kTotalLagrangian;
  m.implicit.solve_travel_over_gap = c.member_solve_travel_over_gap;
  return m;
}

// The billet temperature offset of member i [K]: 0 for the friction members, then -/+ the step.
double OffsetOf(std::size_t i, std::size_t members, double step_K) {
  if (i + 2 == members) return -step_K;
  if (i + 1 == members) return step_K;
  return 0.0;
}

}  // namespace

EstimatorConfig EstimatorConfigFor(const EstimatorOptions& options, double end_stroke_m,
                                   double gap_m) {
  EstimatorConfig c;
  c.enabled = options.enabled;
  if (options.particles_across_radius > 0) {
    c.particles_across_radius = options.particles_across_radius;
  }
  c.press_capacity_N = options.press_capacity_N;
  c.forecast_stroke_m =
      options.forecast_reduction > 0 ? options.forecast_reduction * gap_m : end_stroke_m;
  if (c.enabled && !(c.forecast_stroke_m > 0 && c.forecast_stroke_m < gap_m)) {
    throw std::invalid_argument("estimator: forecast at " +
                                std::to_string(c.forecast_stroke_m / gap_m * 100) +
                                " % height reduction; expected in (0, 100) %");
  }
  return c;
}

Estimator::Estimator(const solver::PressConfig<double>& press, const EstimatorConfig& config,
                     double ram_speed_m_per_s)
    : config_(config), gap_m_(press.billet.DieGap()) {
  Validate(config_, press);
  Require(ram_speed_m_per_s > 0, "the reference trajectories need a ram speed > 0 m/s");
  for (double mu : config_.mu_nodes) {
    members_.push_back(std::make_unique<Model>(MemberConfig(press, config_, mu)));
  }
  const double mu_ref = config_.mu_nodes[static_cast<std::size_t>(config_.reference_node)];
  for (int k = 0; k < 2; ++k) {  // the cold and the hot dT member
    members_.push_back(std::make_unique<Model>(MemberConfig(press, config_, mu_ref)));
  }
  ln_load_.assign(members_.size(), 0.0);
  ln_forecast_.assign(members_.size(), 0.0);

  const std::size_t gm = static_cast<std::size_t>(config_.mu_grid_points);
  const std::size_t gt = static_cast<std::size_t>(config_.dT_grid_points);
  const double lo = config_.mu_nodes.front(), hi = config_.mu_nodes.back();
  nodes_.resize(gm * gt);
  prior_log_weight_.resize(nodes_.size());
  scratch_.resize(nodes_.size());
  mu_marginal_.resize(gm);
  mu_blurred_.resize(gm);
  mu_prior_.resize(gm);
  for (std::size_t i = 0; i < gm; ++i) {
    const double mu = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(gm - 1);
    int seg = 0;
    while (seg + 2 < static_cast<int>(config_.mu_nodes.size()) &&
           mu > config_.mu_nodes[static_cast<std::size_t>(seg + 1)]) {
      ++seg;
    }
    const double a = config_.mu_nodes[static_cast<std::size_t>(seg)];
    const double b = config_.mu_nodes[static_cast<std::size_t>(seg + 1)];
    const double zm = (mu - config_.prior_mu) / config_.prior_mu_sigma;
    mu_prior_[i] = std::exp(-0.5 * zm * zm);
    for (std::size_t j = 0; j < gt; ++j) {
      Node& n = nodes_[i * gt + j];
      n.mu = mu;
      n.dT_K = config_.dT_grid_max_K *
               (2.0 * static_cast<double>(j) / static_cast<double>(gt - 1) - 1.0);
      n.segment = seg;
      n.weight = std::clamp((mu - a) / (b - a), 0.0, 1.0);
      const double zt = (n.dT_K - config_.prior_dT_K) / config_.prior_dT_sigma_K;
      prior_log_weight_[i * gt + j] = -0.5 * (zm * zm + zt * zt);
    }
  }
  RunReferenceTrajectories(ram_speed_m_per_s);
  ResetNodes(false);
  estimate_.forecast_load_N = estimate_.forecast_sigma_N = kNaN;
  estimate_.capacity_stroke_m = kNaN;
}

Estimator::~Estimator() = default;

// Every member through the case's nominal stroke: ln load on an even grid of die travel.
void Estimator::RunReferenceTrajectories(double ram_speed_m_per_s) {
  const std::size_t points = static_cast<std::size_t>(config_.forecast_grid_points);
  reference_step_m_ = config_.forecast_stroke_m / static_cast<double>(points - 1);
  reference_.assign(members_.size() * points, 0.0);
  const solver::PressConfig<double>& c = members_.front()->config();
  for (std::size_t i = 0; i < members_.size(); ++i) {
    Model& m = *members_[i];
    m.Reset(c.initial_temperature + OffsetOf(i, members_.size(), config_.temperature_step_K));
    m.SetDieTemperatures(c.thermal.top_die_temperature, c.thermal.bottom_die_temperature);
    reference_[i * points] = LnLoad(0.0);
    for (std::size_t k = 1; k < points; ++k) {
      const double s = reference_step_m_ * static_cast<double>(k);
      const solver::StepReport r = m.AdvanceTo(s / ram_speed_m_per_s, s);
      if (r.status != solver::StepStatus::kOk) {
        throw std::invalid_argument(std::string("estimator: member ") + std::to_string(i) +
                                    " failed on its reference stroke at " +
                                    std::to_string(s * 1e3) + " mm: " + solver::ToString(r.status));
      }
      reference_[i * points + k] = LnLoad(m.Outputs().load_top);
    }
  }
}

void Estimator::ResetNodes(bool keep_friction) {
  const std::size_t gt = static_cast<std::size_t>(config_.dT_grid_points);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    Node& n = nodes_[k];
    if (keep_friction) {
      // mu's carried weight times dT's prior.
      const double zt = (n.dT_K - config_.prior_dT_K) / config_.prior_dT_sigma_K;
      n.log_weight = std::log(std::max(mu_blurred_[k / gt], 1e-300)) - 0.5 * zt * zt;
    } else {
      n.log_weight = prior_log_weight_[k];
    }
    n.m_b = 0;
    n.p_b = config_.model_error_sigma * config_.model_error_sigma;
  }
}

void Estimator::ResetCampaign() {
  ResetNodes(false);
  started_ = false;
  estimate_.campaign_strokes = 0;
}

void Estimator::SaveCampaign(double* log_weights, int& strokes, bool& started) const {
  for (std::size_t k = 0; k < nodes_.size(); ++k)
    log_weights[k] = nodes_[k].log_weight;
  strokes = estimate_.campaign_strokes;
  started = started_;
}

void Estimator::RestoreCampaign(const double* log_weights, int strokes, bool started) {
  for (std::size_t k = 0; k < nodes_.size(); ++k)
    nodes_[k].log_weight = log_weights[k];
  estimate_.campaign_strokes = strokes;
  started_ = started;
}

// The campaign's forgetting rule on mu's marginal: blurred by a Gaussian walk, the prior mixed
// in (into mu_blurred_, normalised).
void Estimator::BeginStroke(double billet_thermocouple_K) {
  if (started_) {
    const std::size_t gm = mu_marginal_.size(),
                      gt = static_cast<std::size_t>(config_.dT_grid_points);
    double top = -std::numeric_limits<double>::infinity();
    for (const Node& n : nodes_)
      top = std::max(top, n.log_weight);
    double sum = 0, prior_sum = 0;
    for (std::size_t i = 0; i < gm; ++i) {
      double m = 0;
      for (std::size_t j = 0; j < gt; ++j)
        m += std::exp(nodes_[i * gt + j].log_weight - top);
      mu_marginal_[i] = m;
      sum += m;
      prior_sum += mu_prior_[i];
    }
    const double walk = config_.friction_walk_per_stroke;
    const double mix = config_.friction_prior_mix;
    for (std::size_t i = 0; i < gm; ++i) {
      double acc = 0, norm = 0;
      for (std::size_t k = 0; k < gm; ++k) {
        const double d =
            walk > 0 ? (nodes_[i * gt].mu - nodes_[k * gt].mu) / walk : (i == k ? 0.0 : 1e3);
        const double kernel = std::exp(-0.5 * d * d);
        acc += kernel * mu_marginal_[k];
        norm += kernel;
      }
      mu_blurred_[i] = (1 - mix) * (acc / norm) / sum + mix * mu_prior_[i] / prior_sum;
    }
    ResetNodes(true);
    ++estimate_.campaign_strokes;
  } else {
    ResetNodes(false);
  }
  for (std::size_t i = 0; i < members_.size(); ++i) {
    members_[i]->Reset(billet_thermocouple_K +
                       OffsetOf(i, members_.size(), config_.temperature_step_K));
  }
  started_ = true;
  failed_ = false;
  last_update_stroke_m_ = -std::numeric_limits<double>::infinity();
  last_walk_stroke_m_ = 0;
  estimate_.updates = estimate_.outliers = 0;
  estimate_.alarms = 0;
  residual_run_ = 0;
}

bool Estimator::Advance(double t_s, double die_position_m, double top_die_K, double bottom_die_K) {
  if (!started_ || failed_) return !failed_;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    members_[i]->SetDieTemperatures(top_die_K, bottom_die_K);
    const solver::StepReport r = members_[i]->AdvanceTo(t_s, die_position_m);
    if (r.status != solver::StepStatus::kOk) {
      failed_ = true;
      failure_ = {.member = static_cast<int>(i), .status = r.status, .stroke_m = die_position_m};
      return false;
    }
  }
  return true;
}

bool Estimator::Dwell(double duration_s, int heat_steps) {
  if (!started_ || failed_) return !failed_;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    const solver::StepReport r = members_[i]->Dwell(duration_s, heat_steps);
    if (r.status != solver::StepStatus::kOk) {
      failed_ = true;
      failure_ = {.member = static_cast<int>(i), .status = r.status, .stroke_m = stroke_m_};
      return false;
    }
  }
  return true;
}

double Estimator::member_load_N(std::size_t i) const {
  return members_[i]->Outputs().load_top;
}

double Estimator::LnLoadAt(double mu, double dT_K, const double* ln_p) const {
  const std::size_t m = config_.mu_nodes.size();
  std::size_t seg = 0;  // the friction members' segment holding mu (extrapolated at the ends)
  while (seg + 2 < m && mu > config_.mu_nodes[seg + 1])
    ++seg;
  const double a = config_.mu_nodes[seg], b = config_.mu_nodes[seg + 1];
  const double friction = ln_p[seg] + (mu - a) / (b - a) * (ln_p[seg + 1] - ln_p[seg]);
  return friction + TemperatureEffect(dT_K, ln_p);
}

// D(dT) of (1): the cold or the hot member's ln load over the reference's, scaled [-].
double Estimator::TemperatureEffect(double dT_K, const double* ln_p) const {
  const std::size_t m = config_.mu_nodes.size();
  const double d =
      ln_p[dT_K < 0 ? m : m + 1] - ln_p[static_cast<std::size_t>(config_.reference_node)];
  return std::abs(dT_K) / config_.temperature_step_K * d;
}

double Estimator::LnLoadAt(const Node& n, const double* ln_p) const {
  const std::size_t s = static_cast<std::size_t>(n.segment);
  return ln_p[s] + n.weight * (ln_p[s + 1] - ln_p[s]) + TemperatureEffect(n.dT_K, ln_p);
}

double Estimator::ReferenceLnLoad(std::size_t member, double s) const {
  const std::size_t points = static_cast<std::size_t>(config_.forecast_grid_points);
  const double x = std::clamp(s / reference_step_m_, 0.0, static_cast<double>(points - 1));
  const std::size_t k = std::min(static_cast<std::size_t>(x), points - 2);
  const double f = x - static_cast<double>(k);
  const double* r = reference_.data() + member * points;
  return r[k] + f * (r[k + 1] - r[k]);
}

// Member `member`'s ln load at s_f: its reference trajectory shifted by its deviation at s.
double Estimator::ForecastLnLoad(std::size_t member, double s_f, double s) const {
  return ReferenceLnLoad(member, s_f) + (ln_load_[member] - ReferenceLnLoad(member, s));
}

// One load sample in (1): each node's Kalman update of b and its likelihood.
void Estimator::Update(double ln_z, double r) {
  double top = -std::numeric_limits<double>::infinity();
  for (Node& n : nodes_) {
    const double innovation = ln_z - (LnLoadAt(n, ln_load_.data()) + n.m_b);
    const double s = n.p_b + r;
    const double k = n.p_b / s;
    n.m_b += k * innovation;
    n.p_b -= k * n.p_b;
    n.log_weight += -0.5 * (innovation * innovation / s + std::log(s));
    top = std::max(top, n.log_weight);
  }
  for (Node& n : nodes_)
    n.log_weight -= top;
}

const Estimate& Estimator::Observe(double measured_load_N, bool forming) {
  estimate_.valid = started_;
  if (!started_) return estimate_;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    const solver::PressOutputs<double> out = members_[i]->Outputs();
    ln_load_[i] = LnLoad(out.load_top);
    if (i == 0) stroke_m_ = out.stroke;
  }
  const double s = stroke_m_;
  if (s > last_walk_stroke_m_) {  // b's random walk over the die travel since the last sample
    const double walk = config_.model_error_walk_per_gap;
    const double q = walk * walk * (s - last_walk_stroke_m_) / gap_m_;
    for (Node& n : nodes_)
      n.p_b += q;
    last_walk_stroke_m_ = s;
  }
  const bool usable = forming && !failed_ && std::isfinite(measured_load_N) &&
                      measured_load_N > kSmallestLoad_N &&
                      s >= config_.min_stroke_over_gap * gap_m_;
  if (usable && s - last_update_stroke_m_ >= config_.min_update_travel_over_gap * gap_m_) {
    FillMoments();  // the estimate before this sample, to judge it
    if (std::abs(NormalisedResidual(measured_load_N)) > config_.outlier_sigmas) {
      ++estimate_.outliers;
    } else {
      const double rel_noise = config_.load_noise_N / measured_load_N;
      Update(std::log(measured_load_N),
             rel_noise * rel_noise + config_.white_model_error * config_.white_model_error);
      ++estimate_.updates;
    }
    last_update_stroke_m_ = s;
  }
  forming_ = forming;
  FillEstimate(usable ? measured_load_N : kNaN);
  return estimate_;
}

void Estimator::Mixture(const double* ln_p, double extra_variance, double& mean,
                        double& sigma) const {
  const double* w = scratch_.data();
  double m1 = 0, m2 = 0;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Node& n = nodes_[k];
    if (w[k] < 1e-12) continue;  // below any figure the mixture is printed with
    const double load = std::exp(LnLoadAt(n, ln_p) + n.m_b);
    m1 += w[k] * load;
    m2 += w[k] * load * load * (1 + n.p_b + extra_variance);
  }
  mean = m1;
  sigma = std::sqrt(std::max(m2 - m1 * m1, 0.0));
}

// (measured - corrected) / the predictive sigma (estimate, load cell, white model error) [-].
double Estimator::NormalisedResidual(double measured_load_N) const {
  const Estimate& e = estimate_;
  const double white = config_.white_model_error * e.corrected_load_N;
  const double predictive = std::sqrt(e.corrected_sigma_N * e.corrected_sigma_N +
                                      config_.load_noise_N * config_.load_noise_N + white * white);
  return (measured_load_N - e.corrected_load_N) / predictive;
}

// The posterior's weights (into scratch_), moments and the corrected load.
void Estimator::FillMoments() {
  Estimate& e = estimate_;
  double top = -std::numeric_limits<double>::infinity();
  for (const Node& n : nodes_)
    top = std::max(top, n.log_weight);
  double* w = scratch_.data();
  double sum = 0;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    w[k] = std::exp(nodes_[k].log_weight - top);
    sum += w[k];
  }
  double mu = 0, dT = 0;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    w[k] /= sum;
    mu += w[k] * nodes_[k].mu;
    dT += w[k] * nodes_[k].dT_K;
  }
  double mu_var = 0, dT_var = 0;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Node& n = nodes_[k];
    mu_var += w[k] * (n.mu - mu) * (n.mu - mu);
    dT_var += w[k] * (n.dT_K - dT) * (n.dT_K - dT);
  }
  e.mu = mu;
  e.mu_sigma = std::sqrt(mu_var);
  e.dT_K = dT;
  e.dT_sigma_K = std::sqrt(dT_var);
  Mixture(ln_load_.data(), 0.0, e.corrected_load_N, e.corrected_sigma_N);
}

void Estimator::FillEstimate(double measured_load_N) {
  Estimate& e = estimate_;
  FillMoments();
  e.normalised_residual = std::isfinite(measured_load_N) ? NormalisedResidual(measured_load_N) : 0;
  if (std::isfinite(measured_load_N)) {
    residual_run_ =
        std::abs(e.normalised_residual) > config_.alarm_residual_sigmas ? residual_run_ + 1 : 0;
  }
  Forecast();
  e.alarms = 0;
  if (e.updates > 0) {
    // Beyond the threshold by more than one sigma: the first, uncertain updates raise nothing.
    if (e.mu - e.mu_sigma > config_.alarm_friction) {
      e.alarms |= lcmt_twin_estimate::ALARM_FRICTION;
    }
    if (std::abs(e.dT_K) - e.dT_sigma_K > config_.alarm_temperature_K) {
      e.alarms |= lcmt_twin_estimate::ALARM_TEMPERATURE;
    }
    if (residual_run_ >= config_.alarm_residual_samples) {
      e.alarms |= lcmt_twin_estimate::ALARM_RESIDUAL;
    }
  }
  if (std::isfinite(e.capacity_stroke_m)) e.alarms |= lcmt_twin_estimate::ALARM_CAPACITY;
}

// The forecast at forecast_stroke_m, and the stroke at which the capacity is reached.
void Estimator::Forecast() {
  Estimate& e = estimate_;
  const double s = stroke_m_;
  const double s_f = config_.forecast_stroke_m;
  e.forecast_load_N = e.forecast_sigma_N = kNaN;
  e.capacity_stroke_m = kNaN;
  if (failed_ || !forming_ || s < config_.min_stroke_over_gap * gap_m_) return;
  if (s >= s_f) {
    e.forecast_load_N = e.corrected_load_N;
    e.forecast_sigma_N = e.corrected_sigma_N;
  } else {
    for (std::size_t i = 0; i < members_.size(); ++i)
      ln_forecast_[i] = ForecastLnLoad(i, s_f, s);
    const double error = config_.forecast_model_error * (s_f - s) / s_f;
    Mixture(ln_forecast_.data(), error * error, e.forecast_load_N, e.forecast_sigma_N);
  }
  CapacityStroke();
}

// Along the reference grid from here to s_f, at the posterior mean of (mu, dT) and b's mean at
// the mode: the first stroke whose forecast reaches the capacity (NaN when none).
void Estimator::CapacityStroke() {
  Estimate& e = estimate_;
  if (config_.press_capacity_N <= 0) return;
  const double s = stroke_m_;
  if (e.corrected_load_N >= config_.press_capacity_N) {
    e.capacity_stroke_m = s;
    return;
  }
  const double b = std::log(e.corrected_load_N) - LnLoadAt(e.mu, e.dT_K, ln_load_.data());
  const std::size_t points = static_cast<std::size_t>(config_.forecast_grid_points);
  for (std::size_t k = 1; k < points; ++k) {
    const double s_k = reference_step_m_ * static_cast<double>(k);
    if (s_k <= s) continue;
    for (std::size_t i = 0; i < members_.size(); ++i)
      ln_forecast_[i] = ForecastLnLoad(i, s_k, s);
    if (std::exp(LnLoadAt(e.mu, e.dT_K, ln_forecast_.data()) + b) >= config_.press_capacity_N) {
      e.capacity_stroke_m = s_k;
      return;
    }
  }
}

}  // namespace forgetwin::twin
