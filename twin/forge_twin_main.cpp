// forge-twin: the live digital twin of the press on an LCM bus (issue 6).
//
//   forge-twin --case CASE.toml [--lcm-url URL] [--channel-prefix P] [--field-interval S]
//              [--max-steps-per-sample N] [--checkpoint DIR | --resume DIR]
//              [--checkpoint-interval S] [--checkpoint-journal N]
//
// Subscribes to P + "PRESS_MEASUREMENT" and publishes P + "TWIN_PREDICTION" (one per accepted
// measurement), P + "TWIN_FIELD" (every S seconds of press time) and P + "TWIN_STATUS" (1 Hz of
// press time and on every change). Message time drives the model: the wall clock never reaches
// the core. It only times the cycles, for P + "TWIN_TIMING" once a wall-clock second (how many
// times faster than the press the twin computes; twin/cycle_timing.hpp).
// SIGINT / SIGTERM: the cycle in progress finishes, a final status (STOPPED) is published, exit 0.
// --checkpoint DIR keeps the twin's state in DIR (twin/checkpoint.hpp); --resume DIR starts from
// it and goes on checkpointing there: a twin killed mid-stroke continues the stroke.
//
// Exit status: 0 after a signal; 2 bad arguments, case file, channel prefix, LCM URL or
// checkpoint (the message names it and what is wrong); 1 if the LCM loop fails.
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
#include "twin/checkpoint.hpp"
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
  std::string checkpoint_dir, resume_dir;
  double checkpoint_interval_s = forgetwin::twin::CheckpointConfig{}.interval_s;
  std::int64_t checkpoint_journal = forgetwin::twin::CheckpointConfig{}.journal_capacity;
};

// The settings besides the case file that change the twin's results: a checkpoint made with
// others is refused.
std::string ResultSettings(const Options& o) {
  char text[256];
  std::snprintf(text, sizeof text,
                "field_interval_s=%.17g max_steps_per_sample=%lld estimate=%d across=%d "
                "capacity_kN=%.17g forecast_percent=%.17g",
                o.field_interval_s, static_cast<long long>(o.max_steps_per_sample),
                o.estimator.enabled ? 1 : 0, o.estimator.particles_across_radius,
                o.estimator.press_capacity_kN, o.estimator.forecast_reduction_percent);
  return text;
}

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
  app.add_option("--checkpoint", o.checkpoint_dir,
                 "directory (created) where the twin keeps its state for a restart: a whole "
                 "checkpoint at every stroke end and every --checkpoint-interval of press time "
                 "(temp file, fsync, rename), every message in between appended to a journal "
                 "tail");
  app.add_option("--resume", o.resume_dir,
                 "start from the checkpoint in this directory (same case file and settings) and "
                 "go on checkpointing there; a stroke in progress continues. A missing, corrupt, "
                 "truncated or foreign checkpoint: exit 2, the message says what is wrong");
  app.add_option("--checkpoint-interval", o.checkpoint_interval_s,
                 "press time between whole checkpoints besides stroke ends, s (0: after every "
                 "message)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--checkpoint-journal", o.checkpoint_journal,
                 "messages one stroke's restart journal holds (memory sized at start-up: about 70 "
                 "bytes each); a longer stroke is not resumed (a restart waits for the next "
                 "stroke; the status says when the journal fills), messages")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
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
      "%lld, stale events %lld; strokes %d; publish errors %lld; lost (sequence numbers never "
      "received) %lld\n",
      static_cast<long long>(node.messages()), static_cast<long long>(c.accepted),
      static_cast<long long>(c.rejected_nan), static_cast<long long>(c.rejected_out_of_range),
      static_cast<long long>(c.rejected_time_backwards),
      static_cast<long long>(c.rejected_duplicate), static_cast<long long>(c.rejected_glitch),
      static_cast<long long>(c.rejected_bad_fingerprint), static_cast<long long>(c.dropped_nan),
      static_cast<long long>(c.dropped_out_of_range), static_cast<long long>(c.missing_values()),
      static_cast<long long>(c.sequence_gaps), static_cast<long long>(c.stale_events),
      static_cast<int>(core.status().stroke), static_cast<long long>(node.publish_errors()),
      static_cast<long long>(node.lost()));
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
bool RunLoop(lcm_t* lcm, const forgetwin::twin::TwinCore& core,
             const forgetwin::twin::TwinNode& node, const std::string& timing_channel) {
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
      message.measurements_lost = node.lost();
      PublishTiming(lcm, timing_channel, message, buffer);
      window_start = now;
    }
  }
  return true;
}

// Resumes `core` from the checkpoint (`resume`) or writes the first one; false (the message
// printed) when the checkpoint is refused.
bool StartCheckpoints(forgetwin::twin::Checkpointer& checkpointer, forgetwin::twin::TwinCore& core,
                      bool resume) {
  try {
    if (!resume) {
      checkpointer.Write(core);
      return true;
    }
    const forgetwin::twin::ResumeReport r = checkpointer.Resume(core);
    static constexpr const char* kModes[] = {"between strokes", "in a stroke, with its journal",
                                             "in a stroke, without its journal (abandoned)"};
    std::printf(
        "forge-twin: resumed from %s (generation %lld, %s): %lld journal and %lld tail "
        "messages re-fed%s%s; stroke %d, accepted %lld, received %lld\n",
        checkpointer.checkpoint_path().c_str(), static_cast<long long>(r.generation),
        kModes[r.mode], static_cast<long long>(r.journal), static_cast<long long>(r.tail),
        r.tail_torn ? "; a torn last tail record ignored" : "",
        r.tail_foreign ? "; a tail of another checkpoint ignored" : "",
        static_cast<int>(core.status().stroke), static_cast<long long>(core.counts().accepted),
        static_cast<long long>(core.counts().received));
    return true;
  } catch (const std::exception& e) {
    std::cerr << "forge-twin: error: " << e.what() << '\n';
    return false;
  }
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

  std::unique_ptr<twin::Checkpointer> checkpointer;
  if (!o.resume_dir.empty() && !o.checkpoint_dir.empty() && o.resume_dir != o.checkpoint_dir) {
    std::cerr << "forge-twin: error: --resume " << o.resume_dir << " and --checkpoint "
              << o.checkpoint_dir
              << ": a resumed twin checkpoints where it resumed from; give "
                 "one directory\n";
    return kBadInput;
  }
  if (!o.resume_dir.empty() || !o.checkpoint_dir.empty()) {
    try {
      checkpointer = std::make_unique<twin::Checkpointer>(
          *core, twin::CheckpointConfig{
                     .directory = o.resume_dir.empty() ? o.checkpoint_dir : o.resume_dir,
                     .interval_s = o.checkpoint_interval_s,
                     .journal_capacity = o.checkpoint_journal,
                     .case_fingerprint = twin::CaseFingerprint(o.case_path, ResultSettings(o)),
                     .channel = channels.measurement});
    } catch (const std::exception& e) {
      std::cerr << "forge-twin: error: " << e.what() << '\n';
      return kBadInput;
    }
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
    auto subscribed = std::make_unique<twin::TwinNode>(lcm, *core, channels);
    // Subscribed before the resume re-feeds the stroke, so that what the press sends meanwhile
    // waits in LCM's queue (1000 messages) instead of being lost.
    if (checkpointer && !StartCheckpoints(*checkpointer, *core, !o.resume_dir.empty())) {
      subscribed.reset();
      lcm_destroy(lcm);
      return kBadInput;
    }
    twin::TwinNode& node = *subscribed;
    node.SetCheckpointer(checkpointer.get());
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
    if (!RunLoop(lcm, *core, node, channels.timing)) {
      std::fprintf(stderr, "forge-twin: error: the LCM loop failed on %s\n", o.lcm_url.c_str());
      exit_status = kLoopFailure;
    }
    core->Stop(exit_status == 0 ? StopSignalName(g_stop_signal) : "LCM loop failure");
    node.PublishStatus();
    PrintSummary(*core, node);
    if (checkpointer) {
      std::printf("forge-twin: checkpoints written %lld to %s, write errors %lld\n",
                  static_cast<long long>(checkpointer->written()),
                  checkpointer->checkpoint_path().c_str(),
                  static_cast<long long>(checkpointer->write_errors()));
    }
  }
  lcm_destroy(lcm);
  return exit_status;
}
