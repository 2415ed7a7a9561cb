// One sample of the press in SI units, as plain data: what the press-log CSV reader
// (replay/presslog) returns and what the LCM message lcmt_press_measurement carries
// (measurement_conversion.hpp converts between them). It lives in twin/ because the twin consumes
// it; replay/ depends on twin/, never the reverse.
#pragma once

#include <cstdint>

namespace forgetwin::twin {

// Bits of PressSample::validity, one per measured quantity. Same values as
// lcmt_press_measurement::VALID_* (measurement_conversion.hpp checks this at compile time).
inline constexpr std::uint16_t kValidRamPosition = 1U << 0U;
inline constexpr std::uint16_t kValidLoad = 1U << 1U;
inline constexpr std::uint16_t kValidBilletTemperature = 1U << 2U;
inline constexpr std::uint16_t kValidTopDieTemperature = 1U << 3U;
inline constexpr std::uint16_t kValidBottomDieTemperature = 1U << 4U;
inline constexpr std::uint16_t kValidAll = kValidRamPosition | kValidLoad |
                                           kValidBilletTemperature | kValidTopDieTemperature |
                                           kValidBottomDieTemperature;

// A quantity whose validity bit is clear holds NaN. The values are as the press reported them
// (converted to SI): nothing here judges whether they are physically plausible.
struct PressSample {
  double time_s{};                    // press time from the start of the log, s
  double ram_position_m{};            // top die position, m; 0 at first contact, downwards +
  double load_N{};                    // press load, N; compressive positive
  double billet_temperature_K{};      // billet thermocouple, K
  double top_die_temperature_K{};     // top die thermocouple, K
  double bottom_die_temperature_K{};  // bottom die thermocouple, K
  std::uint16_t validity{};           // bitmask of kValid* above, 1
};

// True when every bit of `bits` is set in the sample's validity.
constexpr bool IsValid(const PressSample& sample, std::uint16_t bits) {
  return (sample.validity & bits) == bits;
}

}  // namespace forgetwin::twin
