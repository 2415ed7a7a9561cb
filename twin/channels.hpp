// The twin's LCM channel names (issue 6), shared by forge-twin, forge-replay and forge-monitor:
// a small library of its own so that the monitor does not link the solver.
#pragma once

#include <string>
#include <string_view>

namespace forgetwin::twin {

// Default prefix of the twin's channels; with it the measurement channel is
// FORGE_PRESS_MEASUREMENT, the default of forge-log-convert.
inline constexpr std::string_view kDefaultChannelPrefix = "FORGE_";

struct Channels {
  std::string measurement;  // press measurements in: P + "PRESS_MEASUREMENT"
  std::string prediction;   // P + "TWIN_PREDICTION"
  std::string field;        // P + "TWIN_FIELD"
  std::string status;       // P + "TWIN_STATUS"
  std::string timing;       // P + "TWIN_TIMING" (forge-twin's cycle times, lcmt_twin_timing)
  std::string estimate;     // P + "TWIN_ESTIMATE" (the estimator's, lcmt_twin_estimate)
  std::string command;      // P + "TWIN_COMMAND" (operator commands in, lcmt_twin_command)
};

// The channels for `prefix`. Throws std::invalid_argument naming the prefix if it holds other
// than letters, digits and '_' (LCM subscribes by regular expression) or makes a channel longer
// than LCM's 63 characters.
Channels ChannelsWithPrefix(std::string_view prefix);

}  // namespace forgetwin::twin
