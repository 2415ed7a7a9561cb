// LCM log files (lcm::LogFile, the format of lcm-logger) of lcmt_press_measurement, with each
// event stamped with the PRESS time of its measurement (event timestamp = utime, us from the
// start of the press log) rather than the wall-clock time lcm-logger would write. A replay that
// slaves its clock to the event timestamps therefore runs in press time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "twin/press_sample.hpp"

namespace lcm {
class LogFile;
}

namespace forgetwin::presslog {

using twin::PressSample;

// Channel of press measurements, on the bus and in logs.
inline constexpr const char* kDefaultPressChannel = "FORGE_PRESS_MEASUREMENT";

// Longest channel name LCM accepts, characters (LCM_MAX_CHANNEL_NAME_LENGTH).
inline constexpr std::size_t kMaxChannelLength = 63;

// Throws std::runtime_error if `channel` is empty or longer than kMaxChannelLength.
void CheckChannel(const std::string& channel);

// Writes measurements to a new LCM log (an existing file is replaced).
class PressLogWriter {
 public:
  // Throws std::runtime_error naming the path if the file cannot be created, or the channel if
  // it is empty or longer than kMaxChannelLength.
  explicit PressLogWriter(const std::filesystem::path& path,
                          std::string channel = kDefaultPressChannel);
  ~PressLogWriter();
  PressLogWriter(const PressLogWriter&) = delete;
  PressLogWriter& operator=(const PressLogWriter&) = delete;

  // Appends one event stamped with `m.utime`. Throws std::runtime_error if the write fails.
  void Write(const lcmt_press_measurement& m);

  // Flushes and closes the file; throws std::runtime_error if that fails. The destructor closes
  // too, but cannot report an error.
  void Close();

  [[nodiscard]] std::int64_t events_written() const { return events_written_; }

 private:
  std::filesystem::path path_;
  std::string channel_;
  std::unique_ptr<lcm::LogFile> log_;
  std::vector<std::uint8_t> buffer_;  // encoded message, sized once for the fixed-size type
  std::int64_t events_written_ = 0;
};

// One press measurement read back from a log.
struct PressLogEvent {
  std::int64_t timestamp_us{};           // the event's log timestamp (press time), us
  lcmt_press_measurement measurement{};  // the decoded message
};

// Reads the press measurements of one channel of an LCM log, in file order.
class PressLogReader {
 public:
  // Throws std::runtime_error naming the path if it cannot be opened or is not an LCM log.
  explicit PressLogReader(const std::filesystem::path& path,
                          std::string channel = kDefaultPressChannel);
  ~PressLogReader();
  PressLogReader(const PressLogReader&) = delete;
  PressLogReader& operator=(const PressLogReader&) = delete;

  // Reads the next event on the channel into `out`; false at the end of the log. Events on other
  // channels are skipped (and counted). Throws std::runtime_error naming the file, the event
  // number and the channel if an event on the channel is not an lcmt_press_measurement.
  bool Next(PressLogEvent& out);

  // Events on other channels skipped so far, 1.
  [[nodiscard]] std::int64_t skipped_events() const { return skipped_events_; }

 private:
  std::filesystem::path path_;
  std::string channel_;
  std::unique_ptr<lcm::LogFile> log_;
  std::int64_t skipped_events_ = 0;
};

// Writes `samples` as press measurements (sequence = index in `samples`) to a new log at `path`
// on `channel`; returns the number of events written.
std::int64_t WritePressLog(const std::filesystem::path& path,
                           const std::vector<PressSample>& samples,
                           const std::string& channel = kDefaultPressChannel);

// Every press measurement on `channel` of the log at `path`.
std::vector<PressLogEvent> ReadPressLog(const std::filesystem::path& path,
                                        const std::string& channel = kDefaultPressChannel);

}  // namespace forgetwin::presslog
