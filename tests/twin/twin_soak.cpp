// The twin's soak (issue 17; CTest label long): thousands of strokes of the same billet through
// forge-twin's node, memory and predictions watched.
//
//   twin_soak CASE NOMINAL_CSV FAULTY_CSV LOG STROKES FAULTY_EVERY UTIME_BASE_US
//             [write:HASHES | compare:HASHES]
//
// 1. Writes the LCM log LOG (forge-log-convert's format, events stamped in press time): STROKES
//    strokes 10 s apart starting at press time UTIME_BASE_US, each the nominal 673 K press log
//    (6 s), every FAULTY_EVERY-th one the shared faulty log instead (NaN and out-of-range ram
//    positions, glitches, duplicates, time going backwards, a dropout, open thermocouples, NaN
//    loads), sequence numbers running on.
// 2. Reads LOG back as forge-replay does (presslog::PressLogReader) and publishes each event on
//    an in-process memq:// bus into a TwinNode on a TwinCore: the decode, validate, filter, step,
//    encode and publish path of forge-twin (without its socket).
// 3. Per stroke, an FNV-1a 64 hash of every prediction's stroke-independent fields (all but
//    utime, sequence and stroke). Every clean stroke must hash the same, every faulty one too;
//    VmRSS (/proc/self/status) at stroke 100 and at the end must agree within 1 %; the status's
//    counts must be those of STROKES strokes, add up, and the stroke number must be STROKES.
//    write:HASHES saves "clean HASH faulty HASH" and compare:HASHES requires the same, so that
//    two runs at different UTIME_BASE_US (0 and near 2^62 us) are compared: the same
//    predictions wherever the strokes fall in time. LOG is removed at the end (it is large).
// Prints the figures; exit 0 when every check holds, 1 otherwise.
#include <lcm/lcm.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "forgetwin/lcmt_twin_prediction.hpp"
#include "replay/presslog/csv_reader.hpp"
#include "replay/presslog/lcm_log.hpp"
#include "solver/sim/case.hpp"
#include "twin/checkpoint.hpp"
#include "twin/measurement_conversion.hpp"
#include "twin/twin_core.hpp"
#include "twin/twin_node.hpp"

namespace {

namespace twin = forgetwin::twin;
using forgetwin::lcmt_press_measurement;
using forgetwin::lcmt_twin_prediction;

constexpr std::int64_t kStrokePeriodUs = 10'000'000;  // 6 s of log and 4 s with the ram up

long VmRssKb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  }
  return -1;
}

std::vector<lcmt_press_measurement> Rows(const std::string& csv) {
  std::vector<lcmt_press_measurement> out;
  const std::vector<twin::PressSample> rows = forgetwin::presslog::ReadPressCsv(csv);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out.push_back(twin::ToMeasurement(rows[i], static_cast<std::int64_t>(i)));
  }
  return out;
}

// Hash of the fields of a prediction that do not depend on where its stroke falls.
std::uint64_t HashPrediction(const lcmt_twin_prediction& p, std::uint64_t h) {
  const double values[] = {p.measured_load_N,
                           p.predicted_load_N,
                           p.load_residual_N,
                           p.stroke_m,
                           p.true_strain,
                           p.mean_plastic_strain,
                           p.max_plastic_strain,
                           p.predicted_billet_temperature_K,
                           p.kinetic_to_internal_energy_ratio,
                           p.lag_s};
  h = twin::Fnv1a64(values, sizeof values, h);
  h = twin::Fnv1a64(&p.solver_status, sizeof p.solver_status, h);
  return twin::Fnv1a64(&p.solver_steps, sizeof p.solver_steps, h);
}

struct Expected {
  std::int64_t messages = 0, accepted = 0;
};

int Run(int argc, char** argv) {
  if (argc != 8 && argc != 9) {
    std::fprintf(stderr,
                 "usage: twin_soak CASE NOMINAL_CSV FAULTY_CSV LOG STROKES FAULTY_EVERY "
                 "UTIME_BASE_US [HASHES_OUT]\n");
    return 2;
  }
  const std::string case_path = argv[1], log_path = argv[4];
  const long strokes = std::strtol(argv[5], nullptr, 10);
  const long faulty_every = std::strtol(argv[6], nullptr, 10);
  const std::int64_t base = std::strtoll(argv[7], nullptr, 10);
  const std::vector<lcmt_press_measurement> nominal = Rows(argv[2]), faulty = Rows(argv[3]);
  const auto is_faulty = [&](long k) {
    return faulty_every > 0 && k % faulty_every == faulty_every - 1;
  };

  const auto t0 = std::chrono::steady_clock::now();
  {
    forgetwin::presslog::PressLogWriter writer(log_path);
    std::int64_t sequence = 0;
    for (long k = 0; k < strokes; ++k) {
      for (lcmt_press_measurement m : is_faulty(k) ? faulty : nominal) {
        m.utime += base + k * kStrokePeriodUs;
        m.sequence = sequence++;
        writer.Write(m);
      }
    }
    writer.Close();
    std::printf(
        "twin_soak: wrote %s: %ld strokes (every %ld-th faulty), %lld events, utime %lld "
        "to %lld us\n",
        log_path.c_str(), strokes, faulty_every, static_cast<long long>(writer.events_written()),
        static_cast<long long>(base),
        static_cast<long long>(base + (strokes - 1) * kStrokePeriodUs + nominal.back().utime));
  }
  const auto t1 = std::chrono::steady_clock::now();

  const forgetwin::sim::Case c = forgetwin::sim::ReadCase(case_path);
  twin::TwinCore core(c.press);
  lcm_t* lcm = lcm_create("memq://");
  if (lcm == nullptr) throw std::runtime_error("memq:// did not open");
  long rss_100 = -1;
  std::uint64_t clean_hash = 0, faulty_hash = 0;
  long clean_differ = 0, faulty_differ = 0, clean_strokes = 0, faulty_strokes = 0;
  std::int64_t events = 0;
  {
    twin::TwinNode node(lcm, core, twin::ChannelsWithPrefix(twin::kDefaultChannelPrefix));
    forgetwin::presslog::PressLogReader reader(log_path);
    std::vector<std::uint8_t> buffer(
        static_cast<std::size_t>(lcmt_press_measurement{}.getEncodedSize()));
    long stroke_index = -1;  // the log's stroke the current event belongs to
    std::uint64_t hash = twin::kFnvOffset;
    const auto close_stroke = [&] {
      if (stroke_index < 0) return;
      const bool f = is_faulty(stroke_index);
      std::uint64_t& first = f ? faulty_hash : clean_hash;
      long& count = f ? faulty_strokes : clean_strokes;
      if (count++ == 0) first = hash;
      if (hash != first) ++(f ? faulty_differ : clean_differ);
      if (stroke_index + 1 == 100) rss_100 = VmRssKb();
    };
    for (forgetwin::presslog::PressLogEvent e; reader.Next(e);) {
      const long k = static_cast<long>((e.timestamp_us - base) / kStrokePeriodUs);
      if (k != stroke_index) {
        close_stroke();
        stroke_index = k;
        hash = twin::kFnvOffset;
      }
      const int n = e.measurement.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
      lcm_publish(lcm, node.channels().measurement.c_str(), buffer.data(),
                  static_cast<unsigned int>(n));
      lcm_handle_timeout(lcm, 0);
      if (core.prediction_ready()) hash = HashPrediction(core.prediction(), hash);
      ++events;
    }
    close_stroke();
  }
  lcm_destroy(lcm);
  const long rss_end = VmRssKb();
  const auto t2 = std::chrono::steady_clock::now();

  // What the counts must be: STROKES copies of each log's own counts.
  twin::TwinCore one(c.press);
  for (const auto& m : nominal)
    one.Process(m);
  const std::int64_t nominal_accepted = one.counts().accepted;
  twin::TwinCore two(c.press);
  for (const auto& m : faulty)
    two.Process(m);
  const std::int64_t faulty_accepted = two.counts().accepted;
  const std::int64_t expected_messages = clean_strokes * static_cast<std::int64_t>(nominal.size()) +
                                         faulty_strokes * static_cast<std::int64_t>(faulty.size());
  const std::int64_t expected_accepted =
      clean_strokes * nominal_accepted + faulty_strokes * faulty_accepted;
  const twin::ValidatorCounts& n = core.counts();
  const double rss_change =
      rss_100 > 0 ? static_cast<double>(rss_end - rss_100) / static_cast<double>(rss_100) : 1.0;
  std::printf(
      "twin_soak: %ld strokes (%ld clean, %ld faulty), %lld events in %.1f s (%.1f ms a stroke; "
      "writing the log %.1f s)\n"
      "twin_soak: clean strokes' hash %016llx, %ld differ; faulty strokes' hash %016llx, %ld "
      "differ\n"
      "twin_soak: VmRSS %ld kB at stroke 100, %ld kB at the end (%+.3f %%)\n"
      "twin_soak: status: stroke %d, received %lld, accepted %lld (expected %lld), rejected %lld, "
      "adds up %s, last utime %lld us\n",
      strokes, clean_strokes, faulty_strokes, static_cast<long long>(events),
      std::chrono::duration<double>(t2 - t1).count(),
      1e3 * std::chrono::duration<double>(t2 - t1).count() / static_cast<double>(strokes),
      std::chrono::duration<double>(t1 - t0).count(), static_cast<unsigned long long>(clean_hash),
      clean_differ, static_cast<unsigned long long>(faulty_hash), faulty_differ, rss_100, rss_end,
      100 * rss_change, static_cast<int>(core.status().stroke), static_cast<long long>(n.received),
      static_cast<long long>(n.accepted), static_cast<long long>(expected_accepted),
      static_cast<long long>(n.rejected()), n.received == n.accepted + n.rejected() ? "yes" : "NO",
      static_cast<long long>(core.status().utime));
  std::filesystem::remove(log_path);
  bool ok = true;
  const auto check = [&](bool condition, const char* what) {
    if (!condition) {
      std::printf("twin_soak: FAIL: %s\n", what);
      ok = false;
    }
  };
  char hashes[64];
  std::snprintf(hashes, sizeof hashes, "clean %016llx faulty %016llx",
                static_cast<unsigned long long>(clean_hash),
                static_cast<unsigned long long>(faulty_hash));
  const std::string hash_arg = argc == 9 ? argv[8] : "";
  if (hash_arg.rfind("write:", 0) == 0) {
    std::ofstream(hash_arg.substr(6)) << hashes << "\n";
  } else if (hash_arg.rfind("compare:", 0) == 0) {
    std::ifstream in(hash_arg.substr(8));
    std::string other;
    std::getline(in, other);
    std::printf("twin_soak: hashes here: %s; in %s: %s\n", hashes, hash_arg.c_str() + 8,
                other.c_str());
    check(other == hashes, "the strokes' hashes differ from the other run's");
  }
  check(clean_differ == 0, "a clean stroke's predictions differ from the first clean stroke's");
  check(faulty_differ == 0, "a faulty stroke's predictions differ from the first faulty stroke's");
  check(strokes < 100 || (rss_change < 0.01 && rss_change > -0.01),
        "VmRSS moved by 1 % or more from stroke 100 to the end");
  check(core.status().stroke == strokes, "the status's stroke number is not the strokes played");
  check(n.received == expected_messages && n.received == events,
        "received is not the log's events");
  check(n.accepted == expected_accepted, "accepted is not the strokes' accepted samples");
  check(n.received == n.accepted + n.rejected(), "the counts do not add up");
  check(core.status().received == n.received && core.status().accepted == n.accepted,
        "the status message's counts are not the validator's");
  std::printf("twin_soak: %s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twin_soak: error: %s\n", e.what());
    return 1;
  }
}
