// Helper of the live integration test (twin_live_test.sh): the in-process replay it compares
// against, and the waits on lcm-logger's growing log.
//
//   twin_live_check probe URL RECORDED [DEADLINE_S]
//       publishes a probe on channel TWIN_LIVE_PROBE until RECORDED holds one (the logger is
//       recording), exit 1 at the deadline.
//   twin_live_check wait URL RECORDED CHANNEL COUNT [DEADLINE_S]
//       waits until RECORDED holds COUNT events on CHANNEL, exit 1 at the deadline.
//   twin_live_check wait-stopped URL RECORDED STATUS_CHANNEL [DEADLINE_S]
//       waits until RECORDED holds a status with state STOPPED.
//   twin_live_check expect CASE PRESS_LOG
//       prints the number of predictions the in-process replay of PRESS_LOG gives.
//   twin_live_check last-load RECORDED PREDICTION_CHANNEL
//       prints the predicted load of the last prediction in RECORDED, N, to 17 significant
//       digits (it reads back as the same double); exit 1 if there is none.
//   twin_live_check split PRESS_LOG N FIRST SECOND
//       writes PRESS_LOG's first N events to the LCM log FIRST and the rest to SECOND (the
//       restart test plays them into a twin killed and resumed in between).
//   twin_live_check flood URL CHANNEL RATE_HZ DURATION_S [PRESS_PERIOD_S]
//       publishes lcmt_press_measurement on CHANNEL at RATE_HZ (wall clock) for DURATION_S,
//       utime stepping PRESS_PERIOD_S (default 1 / RATE_HZ: press time = wall time; 0.01 at
//       1000 Hz: a 100 Hz press's clock running 10x): strokes of the 673 K test's motion
//       (0.5 s approach at 2.54 mm/s, 5 s forming to 12.7 mm, 1 s retraction, 1 s above),
//       sequence numbers from 0; then 1 s at RATE_HZ / 10 so that the twin sees the last one.
//       Prints how many it sent and how many were late (the sender itself fell behind).
//   twin_live_check wait-idle URL RECORDED TIMING_CHANNEL [DEADLINE_S]
//       waits until the last lcmt_twin_timing in RECORDED counts no cycle (the twin is idle:
//       its queue is drained).
//   twin_live_check timing RECORDED TIMING_CHANNEL
//       prints the number of lcmt_twin_timing messages in RECORDED (one per wall-clock second
//       while the twin is live), their largest max_cycle_s and the last measurements_lost.
//   twin_live_check compare CASE PRESS_LOG RECORDED PREDICTION_CHANNEL
//       replays PRESS_LOG (an LCM log of press measurements) through an in-process TwinCore and
//       compares its predictions with those on PREDICTION_CHANNEL of RECORDED: exit 0 if they are
//       the same number and identical byte for byte (so identical predicted loads), else 1.
//
// The waits poll the file (every 20 ms, bounded by the deadline): lcm-logger writes it from
// another process, and there is nothing else to block on. Each poll also publishes a probe on
// URL: lcm-logger flushes its file only when it writes an event, so without more traffic the
// last messages would stay in its buffer until it exits.
#include <lcm/lcm.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "forgetwin/lcmt_twin_prediction.hpp"
#include "forgetwin/lcmt_twin_status.hpp"
#include "forgetwin/lcmt_twin_timing.hpp"
#include "replay/presslog/lcm_log.hpp"
#include "solver/sim/case.hpp"
#include "twin/twin_core.hpp"

namespace {

namespace twin = forgetwin::twin;
using Bytes = std::vector<std::uint8_t>;
using Clock = std::chrono::steady_clock;

constexpr const char* kProbeChannel = "TWIN_LIVE_PROBE";

// Payloads of the events on `channel` of the LCM log at `path` (a partly written last event is
// not returned).
std::vector<Bytes> Events(const std::string& path, const std::string& channel) {
  std::vector<Bytes> out;
  lcm::LogFile log(path, "r");
  if (!log.good()) return out;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != channel) continue;
    const auto* data = static_cast<const std::uint8_t*>(e->data);
    out.emplace_back(data, data + e->datalen);
  }
  return out;
}

double Seconds(const char* text) {
  return text != nullptr ? std::atof(text) : 30.0;
}

template <typename Done>
int WaitFor(double deadline_s, Done&& done, const char* what) {
  const auto end = Clock::now() + std::chrono::duration<double>(deadline_s);
  while (!done()) {
    if (Clock::now() > end) {
      std::fprintf(stderr, "twin_live_check: timed out after %.0f s waiting for %s\n", deadline_s,
                   what);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 0;
}

// Publishes probes on `url` until `done()` or the deadline.
template <typename Done>
int PokeUntil(const std::string& url, double deadline_s, Done&& done, const char* what) {
  lcm_t* lcm = lcm_create(url.c_str());
  if (lcm == nullptr) {
    std::fprintf(stderr, "twin_live_check: cannot open %s\n", url.c_str());
    return 1;
  }
  const std::uint8_t probe[4] = {'p', 'i', 'n', 'g'};
  const int status = WaitFor(
      deadline_s,
      [&] {
        lcm_publish(lcm, kProbeChannel, probe, sizeof probe);
        return done();
      },
      what);
  lcm_destroy(lcm);
  return status;
}

bool HasStopped(const std::string& recorded, const std::string& channel) {
  for (const Bytes& b : Events(recorded, channel)) {
    forgetwin::lcmt_twin_status s{};
    if (s.decode(b.data(), 0, static_cast<int>(b.size())) > 0 &&
        s.state == forgetwin::lcmt_twin_status::STOPPED) {
      return true;
    }
  }
  return false;
}

// The predictions of an in-process replay, encoded.
std::vector<Bytes> Replay(const std::string& case_path, const std::string& press_log) {
  const forgetwin::sim::Case c = forgetwin::sim::ReadCase(case_path);
  twin::TwinCore core(c.press);
  std::vector<Bytes> out;
  forgetwin::presslog::PressLogReader reader(press_log);
  for (forgetwin::presslog::PressLogEvent e; reader.Next(e);) {
    if (!core.Process(e.measurement)) continue;
    Bytes b(static_cast<std::size_t>(core.prediction().getEncodedSize()));
    core.prediction().encode(b.data(), 0, static_cast<int>(b.size()));
    out.push_back(std::move(b));
  }
  return out;
}

int Compare(const std::string& case_path, const std::string& press_log, const std::string& recorded,
            const std::string& channel) {
  const std::vector<Bytes> expected = Replay(case_path, press_log);
  const std::vector<Bytes> live = Events(recorded, channel);
  int differences = 0;
  double worst_load_difference = 0, worst_relative = 0;
  for (std::size_t i = 0; i < std::min(expected.size(), live.size()); ++i) {
    if (expected[i] == live[i]) continue;
    forgetwin::lcmt_twin_prediction a{}, b{};
    a.decode(expected[i].data(), 0, static_cast<int>(expected[i].size()));
    b.decode(live[i].data(), 0, static_cast<int>(live[i].size()));
    if (differences++ < 5) {
      std::fprintf(stderr, "prediction %zu differs: utime %lld / %lld, load %.17g / %.17g N\n", i,
                   static_cast<long long>(a.utime), static_cast<long long>(b.utime),
                   a.predicted_load_N, b.predicted_load_N);
    }
    worst_load_difference =
        std::max(worst_load_difference, std::abs(a.predicted_load_N - b.predicted_load_N));
    if (std::abs(a.predicted_load_N) > 0) {
      worst_relative = std::max(worst_relative, std::abs(a.predicted_load_N - b.predicted_load_N) /
                                                    std::abs(a.predicted_load_N));
    }
  }
  std::printf(
      "twin_live_check: %zu predictions in-process, %zu recorded live, %d differ "
      "(largest load difference %.3g N, relative %.3g)\n",
      expected.size(), live.size(), differences, worst_load_difference, worst_relative);
  return expected.size() == live.size() && differences == 0 && !expected.empty() ? 0 : 1;
}

int Split(const std::string& press_log, std::size_t n, const std::string& first,
          const std::string& second) {
  lcm::LogFile in(press_log, "r"), a(first, "w"), b(second, "w");
  if (!in.good() || !a.good() || !b.good()) {
    std::fprintf(stderr, "twin_live_check: cannot open %s, %s or %s\n", press_log.c_str(),
                 first.c_str(), second.c_str());
    return 1;
  }
  std::size_t i = 0;
  while (const lcm::LogEvent* e = in.readNextEvent()) {
    lcm::LogEvent copy = *e;
    (i++ < n ? a : b).writeEvent(&copy);
  }
  std::printf("twin_live_check: %zu events, %zu in %s\n", i, std::min(i, n), first.c_str());
  return i > n ? 0 : 1;
}

// The 673 K test's ram position at press time t [s] of a 7.5 s cycle, m.
double FloodRamPosition(double t) {
  constexpr double kSpeed = 2.54e-3, kStart = -1.27e-3, kBottom = 12.7e-3;
  constexpr double kDown = (kBottom - kStart) / kSpeed;  // 5.5 s
  const double c = std::fmod(t, 7.5);
  if (c < kDown) return kStart + kSpeed * c;
  if (c < kDown + 1.0) return kBottom - (kBottom - kStart) * (c - kDown);
  return kStart;
}

int Flood(const std::string& url, const std::string& channel, double rate_hz, double duration_s,
          double press_period_s) {
  lcm_t* lcm = lcm_create(url.c_str());
  if (lcm == nullptr || !(rate_hz > 0)) {
    std::fprintf(stderr, "twin_live_check: cannot open %s (or rate %g Hz)\n", url.c_str(), rate_hz);
    return 1;
  }
  forgetwin::lcmt_press_measurement m{};
  Bytes buffer(static_cast<std::size_t>(m.getEncodedSize()));
  std::int64_t sent = 0, late = 0;
  double t = 0;  // press time, s
  const auto publish_at = [&](double period_s, double press_s, double until_s,
                              Clock::time_point start) {
    for (std::int64_t k = 0;; ++k) {
      const double at = static_cast<double>(k) * period_s;
      if (at >= until_s) break;
      const auto due =
          start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(at));
      if (Clock::now() > due + std::chrono::milliseconds(5)) ++late;
      std::this_thread::sleep_until(due);
      m.utime = static_cast<std::int64_t>(std::llround(t * 1e6));
      m.sequence = sent;
      m.ram_position_m = FloodRamPosition(t);
      m.measured_load_N = m.ram_position_m > 0 ? 5e4 : 0.0;
      m.billet_temperature_K = m.top_die_temperature_K = m.bottom_die_temperature_K = 673.15;
      m.validity = forgetwin::lcmt_press_measurement::VALID_ALL;
      const int n = m.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
      lcm_publish(lcm, channel.c_str(), buffer.data(), static_cast<unsigned int>(n));
      ++sent;
      t += press_s;
    }
  };
  publish_at(1.0 / rate_hz, press_period_s > 0 ? press_period_s : 1.0 / rate_hz, duration_s,
             Clock::now());
  const std::int64_t flood = sent;
  publish_at(10.0 / rate_hz, 10.0 / rate_hz, 1.0, Clock::now());
  lcm_destroy(lcm);
  std::printf("sent %lld (flood %lld at %g Hz for %g s, then %lld at %g Hz), late %lld\n",
              static_cast<long long>(sent), static_cast<long long>(flood), rate_hz, duration_s,
              static_cast<long long>(sent - flood), rate_hz / 10, static_cast<long long>(late));
  return 0;
}

bool Idle(const std::string& recorded, const std::string& channel) {
  const std::vector<Bytes> events = Events(recorded, channel);
  forgetwin::lcmt_twin_timing t{};
  return !events.empty() &&
         t.decode(events.back().data(), 0, static_cast<int>(events.back().size())) > 0 &&
         t.cycles == 0;
}

int Timing(const std::string& recorded, const std::string& channel) {
  const std::vector<Bytes> events = Events(recorded, channel);
  double longest = 0;
  std::int64_t lost = -1, cycles = 0;
  for (const Bytes& b : events) {
    forgetwin::lcmt_twin_timing t{};
    if (t.decode(b.data(), 0, static_cast<int>(b.size())) < 0) continue;
    longest = std::max(longest, t.max_cycle_s);
    lost = t.measurements_lost;
    cycles += t.cycles;
  }
  std::printf(
      "timing messages %zu, cycles %lld, longest cycle %.4g s, last measurements_lost %lld\n",
      events.size(), static_cast<long long>(cycles), longest, static_cast<long long>(lost));
  return events.empty() ? 1 : 0;
}

int LastLoad(const std::string& recorded, const std::string& channel) {
  const std::vector<Bytes> events = Events(recorded, channel);
  forgetwin::lcmt_twin_prediction p{};
  if (events.empty() ||
      p.decode(events.back().data(), 0, static_cast<int>(events.back().size())) < 0) {
    std::fprintf(stderr, "twin_live_check: no prediction on %s in %s\n", channel.c_str(),
                 recorded.c_str());
    return 1;
  }
  std::printf("%.17g\n", p.predicted_load_N);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "probe" && argc >= 4) {
      const std::string recorded = argv[3];
      return PokeUntil(
          argv[2], Seconds(argv[4]), [&] { return !Events(recorded, kProbeChannel).empty(); },
          "lcm-logger to record a probe");
    }
    if (mode == "wait" && argc >= 6) {
      const std::string recorded = argv[3], channel = argv[4];
      const std::size_t count = std::strtoul(argv[5], nullptr, 10);
      return PokeUntil(
          argv[2], Seconds(argv[6]), [&] { return Events(recorded, channel).size() >= count; },
          "the recorded predictions");
    }
    if (mode == "wait-stopped" && argc >= 5) {
      const std::string recorded = argv[3], channel = argv[4];
      return PokeUntil(
          argv[2], Seconds(argv[5]), [&] { return HasStopped(recorded, channel); },
          "a STOPPED status");
    }
    if (mode == "expect" && argc == 4) {
      std::printf("%zu\n", Replay(argv[2], argv[3]).size());
      return 0;
    }
    if (mode == "last-load" && argc == 4) return LastLoad(argv[2], argv[3]);
    if (mode == "wait-idle" && argc >= 5) {
      const std::string recorded = argv[3], channel = argv[4];
      return PokeUntil(
          argv[2], Seconds(argv[5]), [&] { return Idle(recorded, channel); }, "an idle twin");
    }
    if (mode == "timing" && argc == 4) return Timing(argv[2], argv[3]);
    if (mode == "flood" && (argc == 6 || argc == 7)) {
      return Flood(argv[2], argv[3], std::atof(argv[4]), std::atof(argv[5]),
                   argc == 7 ? std::atof(argv[6]) : 0.0);
    }
    if (mode == "split" && argc == 6) {
      return Split(argv[2], std::strtoul(argv[3], nullptr, 10), argv[4], argv[5]);
    }
    if (mode == "compare" && argc == 6) return Compare(argv[2], argv[3], argv[4], argv[5]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twin_live_check: error: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: see tests/twin/twin_live_check.cpp\n");
  return 2;
}
