#include "replay/presslog/lcm_log.hpp"

#include <array>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include "twin/measurement_conversion.hpp"

namespace forgetwin::presslog {
namespace {

using twin::ToMeasurement;

using twin::ToMeasurement;

// Every event of an LCM log starts with this sync word, big-endian (lcm/eventlog.c).
constexpr std::array<unsigned char, 4> kLogSyncWord = {0xED, 0xA1, 0xDA, 0x01};

// An empty file is a log with no events; a non-empty one must start with the sync word, because
// LCM's reader would otherwise skip to the end looking for one and report an empty log.
void CheckIsLcmLog(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path.string() + ": cannot open the LCM log for reading");
  }
  std::array<char, 4> head{};
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (in.gcount() == 0) return;
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (static_cast<unsigned char>(head[i]) != kLogSyncWord[i]) {
      throw std::runtime_error(path.string() +
                               ": not an LCM log (its first bytes are not the event sync word "
                               "0xEDA1DA01); expected a file written by forge-log-convert or "
                               "lcm-logger");
    }
  }
}

}  // namespace

void CheckChannel(const std::string& channel) {
  if (channel.empty() || channel.size() > kMaxChannelLength) {
    throw std::runtime_error("LCM channel '" + channel + "' has " + std::to_string(channel.size()) +
                             " characters; expected 1 to " + std::to_string(kMaxChannelLength));
  }
}

PressLogWriter::PressLogWriter(const std::filesystem::path& path, std::string channel)
    : path_(path), channel_(std::move(channel)) {
  CheckChannel(channel_);
  log_ = std::make_unique<lcm::LogFile>(path_.string(), "w");
  if (!log_->good()) {
    throw std::runtime_error(path_.string() + ": cannot create the LCM log for writing");
  }
  buffer_.resize(static_cast<std::size_t>(lcmt_press_measurement{}.getEncodedSize()));
}

PressLogWriter::~PressLogWriter() = default;

void PressLogWriter::Write(const lcmt_press_measurement& m) {
  if (!log_) throw std::runtime_error(path_.string() + ": write after Close()");
  const int size = static_cast<int>(buffer_.size());
  if (m.encode(buffer_.data(), 0, size) != size) {
    throw std::runtime_error(path_.string() + ": cannot encode measurement " +
                             std::to_string(m.sequence));
  }
  lcm::LogEvent event{};
  event.timestamp = m.utime;  // press time, not wall-clock time
  event.channel = channel_;
  event.datalen = size;
  event.data = buffer_.data();
  if (log_->writeEvent(&event) != 0) {
    throw std::runtime_error(path_.string() + ": cannot write event " +
                             std::to_string(events_written_) + " (disk full?)");
  }
  ++events_written_;
}

void PressLogWriter::Close() {
  if (!log_) return;
  const bool flushed = std::fflush(log_->getFilePtr()) == 0;
  log_.reset();
  if (!flushed) throw std::runtime_error(path_.string() + ": cannot flush the LCM log");
}

PressLogReader::PressLogReader(const std::filesystem::path& path, std::string channel)
    : path_(path), channel_(std::move(channel)) {
  CheckChannel(channel_);
  CheckIsLcmLog(path_);
  log_ = std::make_unique<lcm::LogFile>(path_.string(), "r");
  if (!log_->good()) {
    throw std::runtime_error(path_.string() + ": cannot open the LCM log for reading");
  }
}

PressLogReader::~PressLogReader() = default;

bool PressLogReader::Next(PressLogEvent& out) {
  for (const lcm::LogEvent* event = log_->readNextEvent(); event != nullptr;
       event = log_->readNextEvent()) {
    if (event->channel != channel_) {
      ++skipped_events_;
      continue;
    }
    if (out.measurement.decode(event->data, 0, event->datalen) != event->datalen) {
      throw std::runtime_error(path_.string() + ": event " + std::to_string(event->eventnum) +
                               " on channel '" + channel_ + "' (" + std::to_string(event->datalen) +
                               " bytes) does not decode as forgetwin.lcmt_press_measurement; "
                               "expected its fingerprint and " +
                               std::to_string(out.measurement.getEncodedSize()) + " bytes");
    }
    out.timestamp_us = event->timestamp;
    return true;
  }
  return false;
}

std::int64_t WritePressLog(const std::filesystem::path& path,
                           const std::vector<PressSample>& samples, const std::string& channel) {
  PressLogWriter writer(path, channel);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    writer.Write(ToMeasurement(samples[i], static_cast<std::int64_t>(i)));
  }
  writer.Close();
  return writer.events_written();
}

std::vector<PressLogEvent> ReadPressLog(const std::filesystem::path& path,
                                        const std::string& channel) {
  PressLogReader reader(path, channel);
  std::vector<PressLogEvent> events;
  for (PressLogEvent event; reader.Next(event);)
    events.push_back(event);
  return events;
}

}  // namespace forgetwin::presslog
