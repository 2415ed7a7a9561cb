// Benchmark of the twin's cycle (issue 6): message received to prediction published, with the
// default case (cases/axial-673K-2.54mm_s-calibrated.toml), for press input at 100 Hz and 1 kHz.
//
// One benchmark iteration plays a whole stroke (0.5 s approach, the case's forming to 50 %,
// 0.5 s retraction; 1 um position noise) into a TwinNode on memq://. Per measurement, timed:
//   cycle   = lcm_handle of the measurement: decode, validate, filter, stroke logic, the solver's
//             steps to the measurement's time, outputs, fields, status, encode, lcm_publish;
//   solver  = the same solver steps (a second press model replaying the twin's model's
//             AdvanceTo / Reset calls), timed alone;
//   beyond  = cycle - solver: the processing the twin adds to the solver's own steps.
// Counters (microseconds per measurement): cycle_median_us, cycle_p99_us, cycle_max_us (wall clock:
// what the floor sees, preemption by other processes included), cpu_median_us, cpu_p99_us (this
// thread's CPU time for the same cycle), beyond_median_us, beyond_p99_us (CPU time, cycle -
// solver), and rtf = press time / summed wall-clock cycle time (> 1: faster than the press).
// BM_TwinGap: the longest cycle when the press clock jumps forward mid-stroke (issue 17).
// BM_TwinCheckpoint: what forge-twin --checkpoint adds per measurement (issue 17).
#include <lcm/lcm.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "replay/presslog/csv_reader.hpp"
#include "solver/sim/case.hpp"
#include "twin/checkpoint.hpp"
#include "twin/measurement_conversion.hpp"
#include "twin/twin_core.hpp"
#include "twin/twin_node.hpp"

namespace {

namespace twin = forgetwin::twin;
using Clock = std::chrono::steady_clock;
using Model = forgetwin::solver::PressModel<double, 2>;

const forgetwin::sim::Case& DefaultCase() {
  static const forgetwin::sim::Case c =
      forgetwin::sim::ReadCase(FORGETWIN_SOURCE_DIR "/cases/axial-673K-2.54mm_s-calibrated.toml");
  return c;
}

// The 673 K log's motion at `rate_hz`: from -0.5 s x v down to the case's end stroke, back up
// for 0.5 s; 1 um Gaussian noise (seed 1).
std::vector<forgetwin::lcmt_press_measurement> Stroke(const forgetwin::sim::Case& c, int rate_hz) {
  const double v = c.run.ram_speed, end = c.run.end_stroke;
  const double t_reverse = 0.5 + end / v, duration = t_reverse + 0.5;
  const std::int64_t period_us = 1'000'000 / rate_hz;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-6);
  std::vector<forgetwin::lcmt_press_measurement> out;
  for (std::int64_t k = 0; static_cast<double>(k * period_us) * 1e-6 <= duration; ++k) {
    const double t = static_cast<double>(k * period_us) * 1e-6;
    forgetwin::lcmt_press_measurement m{};
    m.utime = k * period_us;
    m.sequence = k;
    m.ram_position_m = (t <= t_reverse ? v * (t - 0.5) : end - v * (t - t_reverse)) + noise(rng);
    m.measured_load_N = 0;
    m.billet_temperature_K = m.top_die_temperature_K = m.bottom_die_temperature_K =
        c.press.initial_temperature;
    m.validity = forgetwin::lcmt_press_measurement::VALID_ALL;
    out.push_back(m);
  }
  return out;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

double Micro(Clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

// This thread's CPU time, us: not advanced while another process has the core.
double ThreadCpuMicro() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

void BM_TwinCycle(benchmark::State& state) {
  const auto rate = static_cast<int>(state.range(0));
  const forgetwin::sim::Case& c = DefaultCase();
  const auto input = Stroke(c, rate);
  std::vector<std::vector<std::uint8_t>> bytes;
  for (const auto& m : input) {
    bytes.emplace_back(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(bytes.back().data(), 0, static_cast<int>(bytes.back().size()));
  }
  std::vector<double> cycle(input.size()), cpu(input.size()), beyond(input.size());
  double press_s = 0, wall_s = 0;
  for (auto _ : state) {
    lcm_t* lcm = lcm_create("memq://");
    auto core = std::make_unique<twin::TwinCore>(c.press);
    auto node = std::make_unique<twin::TwinNode>(
        lcm, *core, twin::ChannelsWithPrefix(twin::kDefaultChannelPrefix));
    Model reference(c.press);
    const char* channel = node->channels().measurement.c_str();
    for (std::size_t i = 0; i < input.size(); ++i) {
      lcm_publish(lcm, channel, bytes[i].data(), static_cast<unsigned int>(bytes[i].size()));
      const std::int64_t steps_before = core->model().steps();
      const auto t0 = Clock::now();
      const double c0 = ThreadCpuMicro();
      lcm_handle(lcm);
      const double c1 = ThreadCpuMicro();
      const auto t1 = Clock::now();
      // Replay the twin model's motion on the reference model, timed alone.
      const twin::TwinModel& st = core->model();
      if (st.steps() < steps_before || st.time_s() < reference.solver().state().time) {
        reference.Reset(c.press.initial_temperature);
      }
      const double stroke = st.Outputs().stroke;
      const double s0 = ThreadCpuMicro();
      if (st.time_s() > reference.solver().state().time) reference.AdvanceTo(st.time_s(), stroke);
      const double s1 = ThreadCpuMicro();
      cycle[i] = Micro(t1 - t0);
      cpu[i] = c1 - c0;
      beyond[i] = std::max(0.0, cpu[i] - (s1 - s0));
      while (lcm_handle_timeout(lcm, 0) > 0) {
      }  // the twin's own messages, dispatched to nobody
    }
    node.reset();
    lcm_destroy(lcm);
    press_s = static_cast<double>(input.back().utime) * 1e-6;
    wall_s = 0;
    for (const double us : cycle)
      wall_s += us * 1e-6;
  }
  state.counters["cycle_median_us"] = Percentile(cycle, 0.5);
  state.counters["cycle_p99_us"] = Percentile(cycle, 0.99);
  state.counters["cycle_max_us"] = Percentile(cycle, 1.0);
  state.counters["cpu_median_us"] = Percentile(cpu, 0.5);
  state.counters["cpu_p99_us"] = Percentile(cpu, 0.99);
  state.counters["beyond_median_us"] = Percentile(beyond, 0.5);
  state.counters["beyond_p99_us"] = Percentile(beyond, 0.99);
  state.counters["rtf"] = press_s / wall_s;
  state.counters["measurements"] = static_cast<double>(input.size());
}
BENCHMARK(BM_TwinCycle)->Arg(100)->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond);

// forge-twin --checkpoint's cost (twin/checkpoint.hpp) on the default case's stroke at 100 Hz:
// this thread's CPU time of Checkpointer::Before() + AfterMeasurement() around each
// TwinCore::Process() (the state copied ahead of a possible contact, the journal, the tail's
// write()), with whole checkpoints at the first message and the stroke's end only, as
// journal_*_us; and the wall-clock time of one whole checkpoint written mid-stroke (temp file,
// fsync, rename, fsync of the directory), write_us, with its size, checkpoint_bytes.
void BM_TwinCheckpoint(benchmark::State& state) {
  const forgetwin::sim::Case& c = DefaultCase();
  const auto input = Stroke(c, 100);
  const std::string dir = "/tmp/forgetwin-bench-checkpoint";
  std::vector<double> journal(input.size());
  double write_us = 0, bytes = 0;
  for (auto _ : state) {
    twin::TwinCore core(c.press);
    twin::Checkpointer ck(core, {.directory = dir,
                                 .interval_s = 1e9,
                                 .journal_capacity = 65536,
                                 .case_fingerprint = 1,
                                 .channel = "FORGE_PRESS_MEASUREMENT"});
    for (std::size_t i = 0; i < input.size(); ++i) {
      const double c0 = ThreadCpuMicro();
      ck.Before(core);
      const double c1 = ThreadCpuMicro();
      core.Process(input[i]);
      const double c2 = ThreadCpuMicro();
      ck.AfterMeasurement(core, input[i]);
      journal[i] = (c1 - c0) + (ThreadCpuMicro() - c2);
      if (i == input.size() / 2) {
        const auto t0 = Clock::now();
        ck.Write(core);
        write_us = Micro(Clock::now() - t0);
        bytes = static_cast<double>(ck.Image(core).size());
      }
    }
  }
  state.counters["journal_median_us"] = Percentile(journal, 0.5);
  state.counters["journal_p99_us"] = Percentile(journal, 0.99);
  state.counters["write_us"] = write_us;
  state.counters["checkpoint_bytes"] = bytes;
  state.counters["measurements"] = static_cast<double>(input.size());
}
BENCHMARK(BM_TwinCheckpoint)->Iterations(1)->Unit(benchmark::kMillisecond);

// The twin's case (cases/axial-673K-2.54mm_s-tabulated-implicit.toml: implicit, heat on, 16
// across), the main job's.
const forgetwin::sim::Case& TwinCase() {
  static const forgetwin::sim::Case c = forgetwin::sim::ReadCase(
      FORGETWIN_SOURCE_DIR "/cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  return c;
}

// The twin's case (cases/axial-673K-2.54mm_s-tabulated-implicit.toml, the implicit model with
// heat) on the shared 673 K log, with the estimator off (0) or on (1, its defaults: issue 14).
// The same counters as BM_TwinCycle for TwinCore::Process (no LCM), and rtf_cpu = press time /
// summed CPU time (less sensitive to other processes on a shared machine than rtf).
// The shared 673 K log as measurements.
const std::vector<forgetwin::lcmt_press_measurement>& Log673K() {
  static const std::vector<forgetwin::lcmt_press_measurement> input = [] {
    std::vector<forgetwin::lcmt_press_measurement> out;
    const auto rows = forgetwin::presslog::ReadPressCsv(
        FORGETWIN_SOURCE_DIR "/tests/data/press-logs/axial-7075-673K-2.54mm_s.csv");
    for (std::size_t i = 0; i < rows.size(); ++i)
      out.push_back(twin::ToMeasurement(rows[i], static_cast<std::int64_t>(i)));
    return out;
  }();
  return input;
}

// TwinCore::Process over the 673 K log, timed per cycle: the counters of BM_TwinEstimator673K.
void TimeTwinOverTheLog(benchmark::State& state, const forgetwin::sim::Case& c,
                        const twin::TwinConfig& config) {
  const auto& input = Log673K();
  std::vector<double> cycle(input.size()), cpu(input.size());
  for (auto _ : state) {
    twin::TwinCore core(c.press, config);
    for (std::size_t i = 0; i < input.size(); ++i) {
      const auto t0 = Clock::now();
      const double c0 = ThreadCpuMicro();
      core.Process(input[i]);
      cpu[i] = ThreadCpuMicro() - c0;
      cycle[i] = Micro(Clock::now() - t0);
    }
  }
  double wall_s = 0, cpu_s = 0;
  for (std::size_t i = 0; i < input.size(); ++i) {
    wall_s += cycle[i] * 1e-6;
    cpu_s += cpu[i] * 1e-6;
  }
  const double press_s = static_cast<double>(input.back().utime - input.front().utime) * 1e-6;
  state.counters["cycle_median_us"] = Percentile(cycle, 0.5);
  state.counters["cycle_p99_us"] = Percentile(cycle, 0.99);
  state.counters["cycle_max_us"] = Percentile(cycle, 1.0);
  state.counters["cpu_p99_us"] = Percentile(cpu, 0.99);
  state.counters["rtf"] = press_s / wall_s;
  state.counters["rtf_cpu"] = press_s / cpu_s;
}

void BM_TwinEstimator673K(benchmark::State& state) {
  const forgetwin::sim::Case& c = TwinCase();
  twin::TwinConfig config;
  config.estimator = twin::EstimatorConfigFor({.enabled = state.range(0) != 0}, c.run.end_stroke,
                                              c.press.billet.DieGap());
  TimeTwinOverTheLog(state, c, config);
}
BENCHMARK(BM_TwinEstimator673K)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

// The scalars (issue 13): the explicit 4-across 673 K case (cases/axial-673K-2.54mm_s-tabulated
// .toml, the fixed-point one's) in double (0), float (1) and fixed point (2) on the 673 K log.
void BM_TwinScalar673K(benchmark::State& state) {
  static const forgetwin::sim::Case c =
      forgetwin::sim::ReadCase(FORGETWIN_SOURCE_DIR "/cases/axial-673K-2.54mm_s-tabulated.toml");
  twin::TwinConfig config;
  config.scalar = static_cast<forgetwin::solver::ScalarType>(state.range(0));
  state.SetLabel(forgetwin::solver::ScalarTypeName(config.scalar));
  TimeTwinOverTheLog(state, c, config);
}
BENCHMARK(BM_TwinScalar673K)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);

// Bounded cycles (issue 17): the 100 Hz stroke with its clock jumping forward by range(1) ms
// half-way through the forming (a DAQ pause; 190 ms is just under the validator's hold_s and is
// stepped through, longer is a dwell, beyond TwinConfig::max_dwell_s (600 s) the stroke is
// abandoned),
// on the default case (range(0) = 0) or the twin's case (1). Counters: jump_cycle_us (the
// cycle of the first sample after the jump), cycle_max_us and cycle_median_us over the stroke
// (wall clock), cycle_cpu_max_us (this thread's CPU time, the longest cycle).
void BM_TwinGap(benchmark::State& state) {
  const forgetwin::sim::Case& c = state.range(0) == 0 ? DefaultCase() : TwinCase();
  const std::int64_t jump_us = state.range(1) * 1000;
  std::vector<forgetwin::lcmt_press_measurement> input = Stroke(c, 100);
  const std::size_t jump_at = input.size() / 2;
  for (std::size_t i = jump_at; i < input.size(); ++i)
    input[i].utime += jump_us;
  std::vector<double> cycle(input.size()), cpu(input.size());
  for (auto _ : state) {
    twin::TwinCore core(c.press);
    for (std::size_t i = 0; i < input.size(); ++i) {
      const auto t0 = Clock::now();
      const double c0 = ThreadCpuMicro();
      core.Process(input[i]);
      cpu[i] = ThreadCpuMicro() - c0;
      cycle[i] = Micro(Clock::now() - t0);
    }
  }
  state.counters["jump_cycle_us"] = cycle[jump_at];
  state.counters["cycle_max_us"] = Percentile(cycle, 1.0);
  state.counters["cycle_median_us"] = Percentile(cycle, 0.5);
  state.counters["cycle_cpu_max_us"] = Percentile(cpu, 1.0);
}
BENCHMARK(BM_TwinGap)
    ->ArgsProduct({{0, 1}, {190, 100'000, 599'000, 86'400'000}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
