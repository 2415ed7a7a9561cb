// A press log turned back into a flow curve (issue 7's second path: a press's own tests calibrate
// its twin). Under uniform deformation of a cylindrical billet (frictionless flat dies, constant
// volume), with H = H0 - x the billet height at ram position x (0 at first contact, downwards
// positive) and v the ram speed:
//   true strain  eps   = ln(H0 / H)
//   strain rate  rate  = v / H
//   flow stress  sigma = F H / (A0 H0),  A0 = pi D0^2 / 4
// and T = the billet thermocouple of the same sample. This is the relation by which the shared
// press logs were made from the flow curves (shared/data/README.md), so on them it gives the
// curves back; on a real test friction and barrelling raise the load, and sigma comes out a few
// percent high.
//
// Which samples: the twin's own input validation (twin/input_validator.hpp, default limits)
// drops NaN, out-of-range, out-of-order, duplicate and glitch samples exactly as the twin would;
// a point then needs the sample's own load and billet temperature (a value the validator dropped
// or the source flagged invalid gives no point, rather than a held one). Of those, the
// compression window of forge-replay's accuracy (replay/forge_replay/accuracy.hpp): the ram moving
// down (position above that of the previous accepted sample) and the load above load_fraction of
// the largest accepted load.
//
// The ram speed v of a point: the least-squares slope of ram position against time over the
// accepted samples around it that lie within rate_half_travel_m of its position on either side
// and in the same run of downward motion (so neither the approach's stop nor the retraction
// enters). Centred, so a constant speed comes out without lag; with the 1 um position noise of
// the shared logs and +-0.25 mm (about 20 samples at both 100 Hz, 2.54 mm/s and 1 kHz, 25.4 mm/s)
// the rate carries about 0.15 % noise, against 3-6 % for a difference of neighbouring samples.
// A point must also exceed the previous point's strain, so the curve's strain increases.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "twin/press_sample.hpp"

namespace forgetwin::replay {

// Bad press-log input (unreadable file, wrong format, no compression window): the message names
// the file and, where there is one, the line, column and value.
class PressLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PressLogCurveOptions {
  double billet_height_m{0.0254};      // H0, initial billet height, m (the seed's 25.4 mm)
  double billet_diameter_m{0.0254};    // D0, initial billet diameter, m (the seed's 25.4 mm)
  double load_fraction{0.05};          // window: load above this x its maximum, 1
  double rate_half_travel_m{0.25e-3};  // ram-speed fit: samples within this travel either side, m
};

// One point of the flow curve, from one press sample.
struct PressLogPoint {
  double time_s{};             // s, the sample's press time
  double temperature_K{};      // K, billet thermocouple
  double strain_rate_per_s{};  // 1/s, v / H
  double true_strain{};        // 1, ln(H0 / H)
  double true_stress_Pa{};     // Pa, F H / (A0 H0)
};

// The flow-curve points of `samples` (in log order), in increasing strain. Throws
// std::invalid_argument on options out of range, PressLogError naming `source_name` when no
// sample lies in the compression window.
std::vector<PressLogPoint> FlowCurveFromPressLog(const std::vector<twin::PressSample>& samples,
                                                 const PressLogCurveOptions& options,
                                                 const std::string& source_name);

// Reads the CSV press log at `path` (replay/presslog) and converts it; reader errors come back as
// PressLogError with the reader's file:line:column message.
std::vector<PressLogPoint> FlowCurveFromPressLogFile(const std::filesystem::path& path,
                                                     const PressLogCurveOptions& options);

// The points as a flow-curve CSV (replay/calibrate/flow_curves.hpp, the columns of
// tests/data/flow-curves): `comment` lines as '#' lines, the header, one row per point with
// temperature to 0.01 K, rate to 9 significant digits, strain to 1e-6 and stress to 1e-4 MPa.
// Each row has its own temperature and rate, so the flow-curve reader sees one-point curves
// (rows sharing both run together); 9 digits keep two rows' rates from coinciding.
std::string FlowCurveCsv(const std::vector<PressLogPoint>& points, std::string_view comment);

}  // namespace forgetwin::replay
