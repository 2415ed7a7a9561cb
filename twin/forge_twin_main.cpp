// forge-twin: the live digital twin of the press on an LCM bus (issue 6).
//
//   forge-twin --case CASE.toml [--lcm-url URL] [--channel-prefix P] [--field-interval S]
//              [--max-steps-per-sample N]
//
// Subscribes to P + "PRESS_MEASUREMENT" and publishes P + "TWIN_PREDICTION" (one per accepted
// measurement), P + "TWIN_FIELD" (every S seconds of press time) and P + "TWIN_STATUS" (1 Hz of
// press time and on every change). Message time drives the model: the wall clock never reaches
// the core. It only times the cycles, for P + "TWIN_TIMING" once a wall-clock second (how many
// times faster than the press the twin computes; twin/cycle_timing.hpp).
// SIGINT / SIGTERM: the cycle in progress finishes, a final status (STOPPED) is published, exit 0.
//
// Exit status: 0 after a signal; 2 bad arguments, case file, channel prefix or LCM URL (the
// message names it); 1 if the LCM loop fails.
#include <lcm/lcm.h>
#include <poll.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "forgetwin/lcmt_twin_timing.hpp"
#include "solver/sim/case.hpp"
#include "twin/cycle_timing.hpp"
#include "twin/estimator_cli.hpp"
#include "twin/stop_signals.hpp"
#include "twin/twin_core.hpp"
#include "twin/twin_node.hpp"

namespace {

constexpr int kLoopFailure = 1;
constexpr int kBadInput = 2;
constexpr int kPollMs = 100;            // poll(): how often the stop flag is looked at
constexpr double kTimingWindowS = 1.0;  // wall-clock time between timing messages, s

using SteadyClock = std::chrono::steady_clock;
using forgetwin::twin::g_stop_signal;
using forgetwin::twin::InstallStopSignals;
using forgetwin::twin::StopSignalName;

struct Options {
  std::string case_path;
  std::string lcm_url;
  std::string channel_prefix{forgetwin::twin::kDefaultChannelPrefix};
  double field_interval_s = forgetwin::twin::FieldConfig{}.interval_s;
  std::int64_t max_steps_per_sample = 0;
  forgetwin::twin::EstimatorCli estimator;
};

// Returns the exit status, or -1 when the arguments parsed.
int ParseArguments(CLI::App& app, Options& o, int argc, char** argv) {
  app.add_option("--case", o.case_path, "press case file (TOML, solver/sim/case.hpp)")->required();
  app.add_option("--lcm-url", o.lcm_url,
                 "LCM URL, e.g. udpm://239.255.76.67:7667?ttl=0 (default: $LCM_DEFAULT_URL, "
                 "else LCM's UDP multicast default)");
  app.add_option("--channel-prefix", o.channel_prefix, "prefix of the four channel names")
      ->capture_default_str();
  app.add_option("--field-interval", o.field_interval_s, "press time between field messages, s")
      ->capture_default_str();
  app.add_option("--max-steps-per-sample", o.max_steps_per_sample,
                 "solver steps allowed per measurement (0 = no limit); the rest is caught up "
                 "later, reported as lag_s and SOLVER_BEHIND")
      ->capture_default_str();
  forgetwin::twin::AddEstimatorOptions(app, o.estimator);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadInput;
  }
  return -1;
}

void PrintSummary(const forgetwin::twin::TwinCore& core, const forgetwin::twin::TwinNode& node) {
  const auto& c = core.counts();
  std::printf(
      "forge-twin: stopped after %lld messages: accepted %lld; rejected nan %lld, out of range "
      "%lld, time backwards %lld, duplicate %lld, glitch %lld, bad fingerprint %lld; values "
      "dropped from accepted samples: nan %lld, out of range %lld, missing %lld; sequence gaps "
      "%lld, stale events %lld; strokes %d; publish errors %lld\n",
      static_cast<long long>(node.messages()), static_cast<long long>(c.accepted),
      static_cast<long long>(c.rejected_nan), static_cast<long long>(c.rejected_out_of_range),
      static_cast<long long>(c.rejected_time_backwards),
      static_cast<long long>(c.rejected_duplicate), static_cast<long long>(c.rejected_glitch),
      static_cast<long long>(c.rejected_bad_fingerprint), static_cast<long long>(c.dropped_nan),
      static_cast<long long>(c.dropped_out_of_range), static_cast<long long>(c.missing_values()),
      static_cast<long long>(c.sequence_gaps), static_cast<long long>(c.stale_events),
      static_cast<int>(core.status().stroke), static_cast<long long>(node.publish_errors()));
}

double SecondsBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Publishes the closed timing window on `channel` (raw bytes into a buffer sized once).
void PublishTiming(lcm_t* lcm, const std::string& channel,
                   const forgetwin::lcmt_twin_timing& timing, std::vector<std::uint8_t>& buffer) {
  const int size = timing.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
  if (size > 0) lcm_publish(lcm, channel.c_str(), buffer.data(), static_cast<unsigned int>(size));
}

// Handles messages until a signal; false if LCM fails. The wait for a message (poll on LCM's
// socket) is outside the timed cycle, so lcmt_twin_timing counts only the twin's own work.
bool RunLoop(lcm_t* lcm, const forgetwin::twin::TwinCore& core, const std::string& timing_channel) {
  forgetwin::twin::CycleTiming timing;
  forgetwin::lcmt_twin_timing message{};
  std::vector<std::uint8_t> buffer(static_cast<std::size_t>(message.getEncodedSize()));
  pollfd fd{.fd = lcm_get_fileno(lcm), .events = POLLIN, .revents = 0};
  SteadyClock::time_point window_start = SteadyClock::now();
  while (g_stop_signal == 0) {
    const int ready = poll(&fd, 1, kPollMs);
    if (ready < 0 && errno != EINTR) return false;
    if (ready > 0) {
      const SteadyClock::time_point start = SteadyClock::now();
      if (lcm_handle(lcm) < 0) return g_stop_signal != 0;
      timing.Add(SecondsBetween(start, SteadyClock::now()), core.status().utime);
    }
    const SteadyClock::time_point now = SteadyClock::now();
    if (SecondsBetween(window_start, now) >= kTimingWindowS) {
      timing.Close(SecondsBetween(window_start, now), message);
      PublishTiming(lcm, timing_channel, message, buffer);
      window_start = now;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  namespace twin = forgetwin::twin;
  CLI::App app{"The live digital twin of the forging press over LCM."};
  Options o;
  if (const int status = ParseArguments(app, o, argc, argv); status >= 0) return status;

  twin::Channels channels;
  forgetwin::sim::Case press_case;
  try {
    channels = twin::ChannelsWithPrefix(o.channel_prefix);
    press_case = forgetwin::sim::ReadCase(o.case_path);
  } catch (const std::exception& e) {
    std::cerr << "forge-twin: error: " << e.what() << '\n';
    return kBadInput;
  }
  twin::TwinConfig config;
  config.scalar = press_case.scalar;
  config.field.interval_s = o.field_interval_s;
  config.max_steps_per_sample = o.max_steps_per_sample;
  std::unique_ptr<twin::TwinCore> core;
  try {
    config.estimator = twin::EstimatorConfigFor(o.estimator.ToOptions(), press_case.run.end_stroke,
                                                press_case.press.billet.DieGap());
    core = std::make_unique<twin::TwinCore>(press_case.press, config);
  } catch (const std::exception& e) {
    std::cerr << "forge-twin: error: case " << o.case_path << ": " << e.what() << '\n';
    return kBadInput;
  }

  lcm_t* lcm = lcm_create(o.lcm_url.empty() ? nullptr : o.lcm_url.c_str());
  if (lcm == nullptr) {
    std::cerr << "forge-twin: error: cannot open the LCM URL '" << o.lcm_url
              << "'; expected e.g. udpm://239.255.76.67:7667?ttl=0 or memq:// (a udpm URL also "
                 "needs a multicast route)\n";
    return kBadInput;
  }
  InstallStopSignals();
  int exit_status = 0;
  {
    twin::TwinNode node(lcm, *core, channels);
    node.PublishStatus();  // WAITING: the floor sees the twin before the first measurement
    std::printf("forge-twin: listening on %s for %s and %s; publishing %s, %s, %s, %s%s%s\n",
                o.lcm_url.empty() ? "the default LCM URL" : o.lcm_url.c_str(),
                channels.measurement.c_str(), channels.command.c_str(), channels.prediction.c_str(),
                channels.field.c_str(), channels.status.c_str(), channels.timing.c_str(),
                core->estimator() ? ", " : "", core->estimator() ? channels.estimate.c_str() : "");
    if (const twin::Estimator* e = core->estimator()) {
      std::printf(
          "forge-twin: estimator: %zu model copies at %d across, forecast at %.4g mm, capacity "
          "%.4g kN\n",
          e->members(), e->config().particles_across_radius, e->config().forecast_stroke_m * 1e3,
          e->config().press_capacity_N * 1e-3);
    }
    const twin::RamFilterConfig& filter = core->ram_filter_config();
    std::printf(
        "forge-twin: case %s: %zu particles in %s, %s %.4g s; ram filter window %.4g s, "
        "tau %.4g s; input stale after %.4g s\n",
        o.case_path.c_str(), core->model().particle_count(),
        forgetwin::solver::ScalarTypeName(core->model().scalar()),
        core->model().is_implicit() ? "implicit, largest increment" : "explicit, time step",
        core->model().time_step_s(), filter.window_s, filter.position_time_constant_s,
        filter.hold_s);
    std::fflush(stdout);
    if (!RunLoop(lcm, *core, channels.timing)) {
      std::fprintf(stderr, "forge-twin: error: the LCM loop failed on %s\n", o.lcm_url.c_str());
      exit_status = kLoopFailure;
    }
    core->Stop(exit_status == 0 ? StopSignalName(g_stop_signal) : "LCM loop failure");
    node.PublishStatus();
    PrintSummary(*core, node);
  }
  lcm_destroy(lcm);
  return exit_status;
}
