#include "monitor/monitor_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace forgetwin::monitor {

namespace {

using nlohmann::json;
using Prediction = lcmt_twin_prediction;
using Status = lcmt_twin_status;

// Field values are rounded for the page (a colour map shows no more): fewer bytes per event.
constexpr double kStrainQuantum = 1e-5;       // 1
constexpr double kTemperatureQuantum = 1e-2;  // K

double Rounded(float value, double quantum) {
  return std::isfinite(value) ? std::round(static_cast<double>(value) / quantum) * quantum
                              : static_cast<double>(value);
}

json PointsFrom(const StrokeSeries& s, std::size_t first) {
  json points = json::array();
  for (std::size_t i = first; i < s.points.size(); ++i) {
    const LoadPoint& p = s.points[i];
    points.push_back({p.stroke_m, p.measured_N, p.predicted_N, p.residual_N});
  }
  return points;
}

// The series' points from `first` on; `reset`: the client replaces what it holds.
json SeriesJson(const StrokeSeries& s, std::size_t first, bool reset) {
  return {{"serial", s.serial},
          {"stroke", s.stroke},
          {"stride", s.stride},
          {"reset", reset},
          {"received", s.received},
          {"peak_measured_load_N", s.peak_measured_N},
          {"points", PointsFrom(s, first)}};
}

const char* SolverStatusName(std::int8_t status) {
  switch (status) {
    case Prediction::SOLVER_OK:
      return "OK";
    case Prediction::SOLVER_BEHIND:
      return "BEHIND";
    case Prediction::SOLVER_UNSTABLE:
      return "UNSTABLE";
    case Prediction::SOLVER_FAILED:
      return "FAILED";
    default:
      return "UNKNOWN";
  }
}

json PredictionJson(const Prediction& p) {
  return {{"utime", p.utime},
          {"stroke", p.stroke},
          {"sequence", p.sequence},
          {"predicted_load_N", p.predicted_load_N},
          {"measured_load_N", p.measured_load_N},
          {"load_residual_N", p.load_residual_N},
          {"stroke_m", p.stroke_m},
          {"true_strain", p.true_strain},
          {"mean_plastic_strain", p.mean_plastic_strain},
          {"max_plastic_strain", p.max_plastic_strain},
          {"predicted_billet_temperature_K", p.predicted_billet_temperature_K},
          {"kinetic_to_internal_energy_ratio", p.kinetic_to_internal_energy_ratio},
          {"solver_status", SolverStatusName(p.solver_status)},
          {"lag_s", p.lag_s},
          {"solver_steps", p.solver_steps}};
}

// The first nr x nz points, row by row along z: value [i * nz + j] is at r_i, z_j.
json FieldJson(const lcmt_twin_field& f) {
  const int nr = std::clamp<int>(f.nr, 0, lcmt_twin_field::MAX_NR);
  const int nz = std::clamp<int>(f.nz, 0, lcmt_twin_field::MAX_NZ);
  json strain = json::array(), temperature = json::array();
  for (int i = 0; i < nr; ++i) {
    for (int j = 0; j < nz; ++j) {
      strain.push_back(Rounded(f.plastic_strain[i][j], kStrainQuantum));
      temperature.push_back(Rounded(f.temperature_K[i][j], kTemperatureQuantum));
    }
  }
  return {{"utime", f.utime},
          {"stroke", f.stroke},
          {"nr", nr},
          {"nz", nz},
          {"dr_m", f.dr_m},
          {"dz_m", f.dz_m},
          {"origin_r_m", f.origin_r_m},
          {"origin_z_m", f.origin_z_m},
          {"plastic_strain", std::move(strain)},
          {"temperature_K", std::move(temperature)}};
}

json StatusJson(const MonitorState& state) {
  const Status& s = state.status();
  return {{"utime", s.utime},
          {"state", StateName(s.state)},
          {"stroke", s.stroke},
          {"received", s.received},
          {"accepted", s.accepted},
          {"rejected",
           {{"nan", s.rejected_nan},
            {"out_of_range", s.rejected_out_of_range},
            {"time_backwards", s.rejected_time_backwards},
            {"duplicate", s.rejected_duplicate},
            {"glitch", s.rejected_glitch},
            {"bad_fingerprint", s.rejected_bad_fingerprint}}},
          {"dropped",
           {{"nan", s.dropped_nan},
            {"out_of_range", s.dropped_out_of_range},
            {"missing", s.missing_values}}},
          {"sequence_gaps", s.sequence_gaps},
          {"stale_events", s.stale_events},
          {"last_error", state.last_error()}};
}

json TimingJson(const lcmt_twin_timing& t) {
  return {{"utime", t.utime},
          {"cycles", t.cycles},
          {"window_s", t.window_s},
          {"press_time_s", t.press_time_s},
          {"compute_s", t.compute_s},
          {"max_cycle_s", t.max_cycle_s},
          {"real_time_factor", t.real_time_factor},
          {"measurements_lost", t.measurements_lost}};
}

json HealthJson(const MonitorState& state, double now_s) {
  const double since = state.SinceLastMessage(now_s);
  return {{"connected", !state.Silent(now_s)},
          {"since_last_message_s", since >= 0.0 ? json(since) : json(nullptr)},
          {"stale_after_s", state.config().stale_after_s},
          {"restarts", state.restarts()},
          {"undecodable", state.undecodable()},
          {"messages",
           {{"prediction", state.predictions().count},
            {"field", state.fields().count},
            {"status", state.statuses().count},
            {"timing", state.timings().count}}}};
}

// The counts come off the wire: a damaged or foreign status may carry any int64 (found by
// fuzz_twin_messages), so a negative count adds nothing and the sum saturates instead of
// overflowing.
std::int64_t Rejected(const Status& s) {
  std::int64_t total = 0;
  for (const std::int64_t n :
       {s.rejected_nan, s.rejected_out_of_range, s.rejected_time_backwards, s.rejected_duplicate,
        s.rejected_glitch, s.rejected_bad_fingerprint}) {
    if (n <= 0) continue;
    total = n > std::numeric_limits<std::int64_t>::max() - total
                ? std::numeric_limits<std::int64_t>::max()
                : total + n;
  }
  return total;
}

std::string Format(const char* format, double a, double b = 0.0) {
  char text[160];
  std::snprintf(text, sizeof text, format, a, b);
  return text;
}

// Alarms before warnings, each kind in the order found.
struct AlarmList {
  json alarms = json::array(), warnings = json::array();
  void Alarm(const std::string& text) { alarms.push_back({{"level", "alarm"}, {"text", text}}); }
  void Warning(const std::string& text) {
    warnings.push_back({{"level", "warning"}, {"text", text}});
  }
  json Ordered() {
    for (json& w : warnings)
      alarms.push_back(std::move(w));
    return std::move(alarms);
  }
};

void AddConnectionAlarms(const MonitorState& state, double now_s, AlarmList& alarms) {
  const double since = state.SinceLastMessage(now_s);
  if (since < 0.0) {
    alarms.Warning("waiting for the twin: no message received yet");
  } else if (state.Silent(now_s)) {
    alarms.Alarm(Format("no message from the twin for %.0f s", since));
  }
}

void AddStatusAlarms(const MonitorState& state, AlarmList& alarms) {
  if (state.statuses().count == 0) return;
  const Status& s = state.status();
  if (s.state == Status::STOPPED)
    alarms.Alarm("twin stopped: " + state.last_error());
  else if (s.state == Status::STALE)
    alarms.Alarm("press input stale: no accepted measurement");
  else if (s.last_error_length > 0)
    alarms.Warning("twin: " + state.last_error());
  if (const std::int64_t n = Rejected(s); n > 0) {
    alarms.Warning(Format("%.0f samples rejected since the twin started", static_cast<double>(n)));
  }
}

void AddPredictionAlarms(const MonitorState& state, AlarmList& alarms) {
  if (state.predictions().count == 0) return;
  const Prediction& p = state.prediction();
  if (p.solver_status == Prediction::SOLVER_FAILED)
    alarms.Alarm("solver failed: the predicted values are not valid");
  else if (p.solver_status == Prediction::SOLVER_UNSTABLE)
    alarms.Alarm(Format("solver not quasi-static: kinetic/internal energy %.3g",
                        p.kinetic_to_internal_energy_ratio));
  if (p.lag_s > state.config().lag_alarm_s)
    alarms.Warning(Format("solver %.2f s behind the press", p.lag_s));
  const double peak = state.current().peak_measured_N;
  const double limit = state.config().residual_alarm_fraction * peak;
  if (peak > 0.0 && std::abs(p.load_residual_N) > limit) {
    alarms.Alarm(Format("load residual %.2f kN: above %.0f %% of the stroke's peak measured load",
                        p.load_residual_N * 1e-3, 100.0 * state.config().residual_alarm_fraction));
  }
}

}  // namespace

const char* StateName(std::int8_t state) {
  switch (state) {
    case Status::STARTING:
      return "STARTING";
    case Status::WAITING:
      return "WAITING";
    case Status::APPROACH:
      return "APPROACH";
    case Status::CONTACT:
      return "CONTACT";
    case Status::FORMING:
      return "FORMING";
    case Status::RETRACTION:
      return "RETRACTION";
    case Status::STALE:
      return "STALE";
    case Status::STOPPED:
      return "STOPPED";
    default:
      return "UNKNOWN";
  }
}

json Alarms(const MonitorState& state, double now_s) {
  AlarmList alarms;
  AddConnectionAlarms(state, now_s, alarms);
  AddStatusAlarms(state, alarms);
  AddPredictionAlarms(state, alarms);
  return alarms.Ordered();
}

json NextUpdate(const MonitorState& state, Cursor& c, double now_s) {
  json u = {{"health", HealthJson(state, now_s)}, {"alarms", Alarms(state, now_s)}};
  const StrokeSeries& current = state.current();
  if (current.serial != c.current_serial || current.generation != c.current_generation) {
    u["current"] = SeriesJson(current, 0, true);
  } else if (current.points.size() > c.current_points) {
    u["current"] = SeriesJson(current, c.current_points, false);
  }
  c.current_serial = current.serial;
  c.current_generation = current.generation;
  c.current_points = current.points.size();
  const StrokeSeries& previous = state.previous();
  if (previous.serial != c.previous_serial || previous.generation != c.previous_generation) {
    u["previous"] = SeriesJson(previous, 0, true);
    c.previous_serial = previous.serial;
    c.previous_generation = previous.generation;
  }
  if (state.predictions().count != c.predictions && state.predictions().count > 0)
    u["prediction"] = PredictionJson(state.prediction());
  if (state.fields().count != c.fields && state.fields().count > 0)
    u["field"] = FieldJson(state.field());
  if (state.statuses().count != c.statuses && state.statuses().count > 0)
    u["status"] = StatusJson(state);
  if (state.timings().count != c.timings && state.timings().count > 0)
    u["timing"] = TimingJson(state.timing());
  c.predictions = state.predictions().count;
  c.fields = state.fields().count;
  c.statuses = state.statuses().count;
  c.timings = state.timings().count;
  return u;
}

json Snapshot(const MonitorState& state, double now_s) {
  Cursor fresh;
  return NextUpdate(state, fresh, now_s);
}

}  // namespace forgetwin::monitor
