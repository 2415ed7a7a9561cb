// monitor/monitor_view: a page's first update holds everything, the next ones only what is new;
// the predicted load survives the JSON text exactly; NaN goes as null; the alarms name what is
// wrong, most severe first.
#include "monitor/monitor_view.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace forgetwin::monitor {
namespace {

using nlohmann::json;

lcmt_twin_prediction Prediction(std::int64_t utime, double load_N) {
  lcmt_twin_prediction p{};
  p.utime = utime;
  p.stroke = 1;
  p.predicted_load_N = load_N;
  p.measured_load_N = load_N;
  p.load_residual_N = 0.0;
  p.stroke_m = 1e-3;
  return p;
}

// The text a page receives, parsed back as it would be.
json Sent(MonitorState& state, Cursor& cursor, double now_s) {
  return json::parse(NextUpdate(state, cursor, now_s).dump());
}

TEST(MonitorView, FirstUpdateHoldsEverythingTheNextOnlyWhatIsNew) {
  MonitorState state(MonitorConfig{});
  for (int k = 0; k < 5; ++k)
    state.OnPrediction(Prediction(k * 10'000, 1e3 * k), 0.0);
  Cursor cursor;
  const json first = Sent(state, cursor, 0.1);
  ASSERT_TRUE(first.contains("current"));
  EXPECT_TRUE(first["current"]["reset"].get<bool>());
  EXPECT_EQ(first["current"]["points"].size(), 5u);
  EXPECT_TRUE(first.contains("prediction"));
  EXPECT_FALSE(first.contains("field"));  // none arrived yet
  const json idle = Sent(state, cursor, 0.2);
  EXPECT_FALSE(idle.contains("current"));
  EXPECT_FALSE(idle.contains("prediction"));
  EXPECT_TRUE(idle.contains("health"));
  state.OnPrediction(Prediction(50'000, 5e3), 0.3);
  const json next = Sent(state, cursor, 0.3);
  ASSERT_TRUE(next.contains("current"));
  EXPECT_FALSE(next["current"]["reset"].get<bool>());
  ASSERT_EQ(next["current"]["points"].size(), 1u);
  EXPECT_EQ(next["current"]["points"][0][2].get<double>(), 5e3);
}

// An awkward double (no short decimal) reads back bit for bit from the JSON text.
TEST(MonitorView, PredictedLoadSurvivesTheTextExactly) {
  MonitorState state(MonitorConfig{});
  const double load = 43'217.123456789012 / 3.0;
  state.OnPrediction(Prediction(0, load), 0.0);
  Cursor cursor;
  EXPECT_EQ(Sent(state, cursor, 0.0)["prediction"]["predicted_load_N"].get<double>(), load);
}

TEST(MonitorView, NanIsSentAsNull) {
  MonitorState state(MonitorConfig{});
  lcmt_twin_prediction p = Prediction(0, 1.0);
  p.measured_load_N = p.load_residual_N = std::numeric_limits<double>::quiet_NaN();
  state.OnPrediction(p, 0.0);
  lcmt_twin_field f{};
  f.nr = 2;
  f.nz = 3;
  f.plastic_strain[1][2] = std::numeric_limits<float>::quiet_NaN();
  f.temperature_K[0][1] = 673.15f;
  state.OnField(f, 0.0);
  Cursor cursor;
  const json u = Sent(state, cursor, 0.0);
  EXPECT_TRUE(u["prediction"]["measured_load_N"].is_null());
  EXPECT_TRUE(u["current"]["points"][0][1].is_null());
  ASSERT_EQ(u["field"]["plastic_strain"].size(), 6u);
  EXPECT_TRUE(u["field"]["plastic_strain"][1 * 3 + 2].is_null());
  EXPECT_DOUBLE_EQ(u["field"]["temperature_K"][0 * 3 + 1].get<double>(), 673.15);
}

TEST(MonitorView, ThinnedSeriesIsSentAgainWhole) {
  MonitorConfig config;
  config.max_points_per_stroke = 16;
  MonitorState state(config);
  Cursor cursor;
  for (int k = 0; k < 16; ++k)
    state.OnPrediction(Prediction(k * 10'000, 1.0 * k), 0.0);
  Sent(state, cursor, 0.0);
  state.OnPrediction(Prediction(160'000, 16.0), 0.0);  // full: thinned to 8, then appended
  const json u = Sent(state, cursor, 0.0);
  EXPECT_TRUE(u["current"]["reset"].get<bool>());
  EXPECT_EQ(u["current"]["points"].size(), 9u);
}

TEST(MonitorView, SilenceIsAnAlarmThatNamesHowLong) {
  MonitorConfig config;
  config.stale_after_s = 2.0;
  MonitorState state(config);
  EXPECT_EQ(Alarms(state, 0.0)[0]["text"], "waiting for the twin: no message received yet");
  state.OnPrediction(Prediction(0, 1.0), 1.0);
  EXPECT_TRUE(Alarms(state, 2.0).empty());
  const json alarms = Alarms(state, 13.4);
  ASSERT_EQ(alarms.size(), 1u);
  EXPECT_EQ(alarms[0]["level"], "alarm");
  EXPECT_EQ(alarms[0]["text"], "no message from the twin for 12 s");
  Cursor cursor;
  EXPECT_FALSE(Sent(state, cursor, 13.4)["health"]["connected"].get<bool>());
}

TEST(MonitorView, AlarmsComeBeforeWarnings) {
  MonitorState state(MonitorConfig{});
  lcmt_twin_status s{};
  s.state = lcmt_twin_status::FORMING;
  s.rejected_glitch = 3;
  state.OnStatus(s, 0.0);
  lcmt_twin_prediction p = Prediction(0, 50e3);
  p.measured_load_N = 60e3;
  p.load_residual_N = 10e3;  // 17 % of the peak measured load
  p.solver_status = lcmt_twin_prediction::SOLVER_UNSTABLE;
  p.kinetic_to_internal_energy_ratio = 0.2;
  state.OnPrediction(p, 0.0);
  const json alarms = Alarms(state, 0.0);
  ASSERT_EQ(alarms.size(), 3u);
  EXPECT_EQ(alarms[0]["text"], "solver not quasi-static: kinetic/internal energy 0.2");
  EXPECT_EQ(alarms[1]["text"],
            "load residual 10.00 kN: above 10 % of the stroke's peak measured load");
  EXPECT_EQ(alarms[2]["level"], "warning");
  EXPECT_EQ(alarms[2]["text"], "3 samples rejected since the twin started");
}

TEST(MonitorView, StatusNamesItsStateAndCounts) {
  MonitorState state(MonitorConfig{});
  lcmt_twin_status s{};
  s.state = lcmt_twin_status::STALE;
  s.stroke = 4;
  s.rejected_out_of_range = 18;
  s.received = 40;
  s.accepted = 22;
  s.dropped_out_of_range = 19;
  s.missing_values = 3;
  state.OnStatus(s, 0.0);
  Cursor cursor;
  const json u = Sent(state, cursor, 0.0);
  EXPECT_EQ(u["status"]["state"], "STALE");
  EXPECT_EQ(u["status"]["stroke"], 4);
  EXPECT_EQ(u["status"]["rejected"]["out_of_range"], 18);
  EXPECT_EQ(u["status"]["received"], 40);
  EXPECT_EQ(u["status"]["dropped"]["out_of_range"], 19);
  EXPECT_EQ(u["status"]["dropped"]["nan"], 0);
  EXPECT_EQ(u["status"]["dropped"]["missing"], 3);
  EXPECT_EQ(StateName(99), std::string("UNKNOWN"));
}

}  // namespace
}  // namespace forgetwin::monitor
