// libFuzzer target (issue 17): lcmt_press_measurement's decode followed by the twin's core on
// arbitrary field values. The input is cut into messages of the encoded size (66 bytes; the
// last, shorter piece is a truncated message); each is decoded as forge-twin decodes it and
// handed to TwinCore::Process, or to ProcessUndecodable when it does not decode. Checked after
// every message: the status's counts add up (accepted + rejected = received), a prediction that
// the solver did not fail has finite values, and nothing crashes or trips a sanitizer. The twin
// runs the test case (tests/twin/data/twin-673K.toml: explicit) at 2 particles across instead of
// 4 (a stroke's start costs about 2 s of CPU at 4 across under the sanitizers, 8 times less at
// 2), fresh per input.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "solver/sim/case.hpp"
#include "twin/twin_core.hpp"

namespace {

using forgetwin::lcmt_press_measurement;
using forgetwin::lcmt_twin_prediction;
using forgetwin::lcmt_twin_status;

const forgetwin::solver::PressConfig<double>& Press() {
  static const forgetwin::solver::PressConfig<double> press = [] {
    forgetwin::sim::Case c =
        forgetwin::sim::ReadCase(FORGETWIN_SOURCE_DIR "/tests/twin/data/twin-673K.toml");
    c.press.billet.particles_across_radius = 2;
    return c.press;
  }();
  return press;
}

std::int64_t Rejected(const lcmt_twin_status& s) {
  return s.rejected_nan + s.rejected_out_of_range + s.rejected_time_backwards +
         s.rejected_duplicate + s.rejected_glitch + s.rejected_bad_fingerprint;
}

void CheckInvariants(const forgetwin::twin::TwinCore& core, std::int64_t received) {
  const lcmt_twin_status& s = core.status();
  if (s.received != received || s.accepted + Rejected(s) != received) std::abort();
  if (s.last_error_length < 0 || s.last_error_length > lcmt_twin_status::MAX_ERROR_LENGTH) {
    std::abort();
  }
  if (!core.prediction_ready()) return;
  const lcmt_twin_prediction& p = core.prediction();
  if (p.solver_status != lcmt_twin_prediction::SOLVER_FAILED &&
      !(std::isfinite(p.predicted_load_N) && std::isfinite(p.stroke_m) &&
        std::isfinite(p.mean_plastic_strain) && std::isfinite(p.lag_s))) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  forgetwin::twin::TwinCore core(Press());
  lcmt_press_measurement m{};
  const auto record = static_cast<std::size_t>(m.getEncodedSize());
  std::int64_t received = 0;
  for (std::size_t at = 0; at < size; at += record) {
    const std::size_t n = size - at < record ? size - at : record;
    if (m.decode(data + at, 0, static_cast<int>(n)) < 0) {
      core.ProcessUndecodable(static_cast<std::int64_t>(n), "FUZZ");
    } else {
      core.Process(m);
    }
    CheckInvariants(core, ++received);
  }
  return 0;
}
