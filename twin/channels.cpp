#include "twin/channels.hpp"

#include <stdexcept>

namespace forgetwin::twin {

namespace {

// LCM_MAX_CHANNEL_NAME_LENGTH of LCM 1.3.1.
constexpr std::size_t kMaxChannelLength = 63;

bool IsChannelCharacter(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
}

}  // namespace

Channels ChannelsWithPrefix(std::string_view prefix) {
  for (const char c : prefix) {
    if (!IsChannelCharacter(c)) {
      throw std::invalid_argument("channel prefix '" + std::string(prefix) +
                                  "': expected only letters, digits and '_'");
    }
  }
  const std::string p(prefix);
  Channels c{p + "PRESS_MEASUREMENT", p + "TWIN_PREDICTION", p + "TWIN_FIELD",  p + "TWIN_STATUS",
             p + "TWIN_TIMING",       p + "TWIN_ESTIMATE",   p + "TWIN_COMMAND"};
  if (c.measurement.size() > kMaxChannelLength) {
    throw std::invalid_argument("channel prefix '" + p + "' makes the channel " + c.measurement +
                                " longer than LCM's " + std::to_string(kMaxChannelLength) +
                                " characters");
  }
  return c;
}

}  // namespace forgetwin::twin
