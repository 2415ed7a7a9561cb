// The replay's LCM side: press logs in LCM's log format in, the twin's messages out to one
// (replay_run.cpp is the rest, and builds without LCM's library).
#include <algorithm>
#include <cctype>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

#include "replay/forge_replay/replay_run.hpp"
#include "replay/presslog/lcm_log.hpp"
#include "twin/twin_node.hpp"

namespace forgetwin::replay {
namespace {

bool IsCsv(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".csv";
}

}  // namespace

std::vector<lcmt_press_measurement> ReadMeasurements(const std::filesystem::path& log,
                                                     std::size_t* empty_cells) {
  std::vector<lcmt_press_measurement> out;
  if (IsCsv(log)) {
    out = ReadCsvMeasurements(log, empty_cells);
  } else {
    const std::vector<presslog::PressLogEvent> events = presslog::ReadPressLog(log);
    out.reserve(events.size());
    for (const presslog::PressLogEvent& e : events)
      out.push_back(e.measurement);
  }
  if (out.empty()) {
    throw std::runtime_error(log.string() +
                             ": no samples; expected a press log with at least one sample (a CSV "
                             "data row after the header, or an LCM event on " +
                             std::string(presslog::kDefaultPressChannel) + ")");
  }
  return out;
}

TwinOutputLog::TwinOutputLog(const std::filesystem::path& path) : path_(path) {
  const twin::Channels channels = twin::ChannelsWithPrefix(twin::kDefaultChannelPrefix);
  prediction_channel_ = channels.prediction;
  field_channel_ = channels.field;
  status_channel_ = channels.status;
  estimate_channel_ = channels.estimate;
  log_ = std::make_unique<lcm::LogFile>(path_.string(), "w");
  if (!log_->good()) {
    throw std::runtime_error(path_.string() + ": cannot create the LCM log for writing");
  }
  prediction_buffer_.resize(static_cast<std::size_t>(lcmt_twin_prediction{}.getEncodedSize()));
  field_buffer_.resize(static_cast<std::size_t>(lcmt_twin_field{}.getEncodedSize()));
  status_buffer_.resize(static_cast<std::size_t>(lcmt_twin_status{}.getEncodedSize()));
  estimate_buffer_.resize(static_cast<std::size_t>(lcmt_twin_estimate{}.getEncodedSize()));
}

TwinOutputLog::~TwinOutputLog() = default;

void TwinOutputLog::WriteEvent(const std::string& channel, std::int64_t utime,
                               const std::uint8_t* data, int size) {
  if (!log_) throw std::runtime_error(path_.string() + ": write after Close()");
  lcm::LogEvent event{};
  event.timestamp = utime;  // press time, not wall-clock time
  event.channel = channel;
  event.datalen = size;
  event.data = const_cast<std::uint8_t*>(data);  // LogFile only reads it
  if (log_->writeEvent(&event) != 0) {
    throw std::runtime_error(path_.string() + ": cannot write event " + std::to_string(events_) +
                             " (disk full?)");
  }
  ++events_;
}

template <typename Message>
void TwinOutputLog::WriteMessage(const std::string& channel, std::int64_t utime,
                                 const Message& message, std::vector<std::uint8_t>& buffer) {
  const int size = static_cast<int>(buffer.size());
  if (message.encode(buffer.data(), 0, size) != size) {
    throw std::runtime_error(path_.string() + ": cannot encode a message for " + channel);
  }
  WriteEvent(channel, utime, buffer.data(), size);
}

void TwinOutputLog::WriteReady(const twin::TwinCore& core, std::int64_t press_utime) {
  if (core.prediction_ready()) {
    WriteMessage(prediction_channel_, press_utime, core.prediction(), prediction_buffer_);
  }
  if (core.field_ready()) WriteMessage(field_channel_, press_utime, core.field(), field_buffer_);
  if (core.estimate_ready()) {
    WriteMessage(estimate_channel_, press_utime, core.estimate(), estimate_buffer_);
  }
  if (core.status_ready()) WriteStatus(core, press_utime);
}

void TwinOutputLog::WriteStatus(const twin::TwinCore& core, std::int64_t press_utime) {
  WriteMessage(status_channel_, press_utime, core.status(), status_buffer_);
}

void TwinOutputLog::Close() {
  if (!log_) return;
  const bool ok = log_->good();
  log_.reset();
  if (!ok) throw std::runtime_error(path_.string() + ": error writing the LCM log");
}

}  // namespace forgetwin::replay
