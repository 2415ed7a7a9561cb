#include "replay/presslog/lcm_log.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include "twin/measurement_conversion.hpp"

namespace forgetwin::presslog {
namespace {

using twin::ToMeasurement;

// Every event of an LCM log starts with this sync word, big-endian (lcm/eventlog.c).
constexpr std::array<unsigned char, 4> kLogSyncWord = {0xED, 0xA1, 0xDA, 0x01};

std::int64_t BigEndian32(const unsigned char* b) {
  const std::uint32_t u = (std::uint32_t{b[0]} << 24U) | (std::uint32_t{b[1]} << 16U) |
                          (std::uint32_t{b[2]} << 8U) | std::uint32_t{b[3]};
  return static_cast<std::int32_t>(u);
}

std::runtime_error Damaged(const std::filesystem::path& path, std::uint64_t offset,
                           const std::string& what) {
  return std::runtime_error(path.string() + ": damaged LCM log at byte " + std::to_string(offset) +
                            ": " + what);
}

// LCM's reader (lcm/eventlog.c) takes a damaged event for the end of the log, so a log damaged
// in the middle would replay short without a word, and it first allocates what an event's header
// claims (up to 2 GiB). So the events are walked once here, before LCM reads them: a non-empty
// file must start with the sync word (else LCM would skip to the end looking for one and report
// an empty log), every event must start with it, name a channel of 1 to 999 bytes (LCM's limit)
// and hold no more bytes than the file has left. An empty file is a log with no events.
void CheckEvents(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    throw std::runtime_error(path.string() + ": cannot open the LCM log for reading");
  }
  const auto size = static_cast<std::uint64_t>(in.tellg());
  constexpr std::uint64_t kHeaderBytes = 28;  // sync, event number, timestamp, two lengths
  std::uint64_t at = 0;
  for (std::int64_t event = 0; at < size; ++event) {
    std::array<unsigned char, kHeaderBytes> header{};
    const std::uint64_t left = size - at;
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(header.data()),
            static_cast<std::streamsize>(std::min(left, kHeaderBytes)));
    if (!std::equal(kLogSyncWord.begin(), kLogSyncWord.end(), header.begin())) {
      if (event == 0) {
        throw std::runtime_error(path.string() +
                                 ": not an LCM log (its first bytes are not the event sync word "
                                 "0xEDA1DA01); expected a file written by forge-log-convert or "
                                 "lcm-logger");
      }
      throw Damaged(path, at,
                    "expected the sync word 0xEDA1DA01 of event " + std::to_string(event) +
                        " after the previous one");
    }
    if (left < kHeaderBytes) {
      throw Damaged(path, at, "event " + std::to_string(event) + " is cut off in its header");
    }
    const std::int64_t channel_bytes = BigEndian32(header.data() + 20);
    const std::int64_t data_bytes = BigEndian32(header.data() + 24);
    if (channel_bytes <= 0 || channel_bytes >= 1000 || data_bytes < 0) {
      throw Damaged(path, at,
                    "event " + std::to_string(event) + " has a channel of " +
                        std::to_string(channel_bytes) + " bytes and " + std::to_string(data_bytes) +
                        " bytes of data; expected 1 to 999 and >= 0");
    }
    const auto body = static_cast<std::uint64_t>(channel_bytes + data_bytes);
    if (body > left - kHeaderBytes) {
      throw Damaged(path, at,
                    "event " + std::to_string(event) + " claims " + std::to_string(body) +
                        " bytes, the file has " + std::to_string(left - kHeaderBytes) + " left");
    }
    at += kHeaderBytes + body;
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
  CheckEvents(path_);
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
