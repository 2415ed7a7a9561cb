// twin/twin_node on LCM's in-process memq:// transport: the same measurements give the same
// bytes on every channel, run after run; a message of another type on the measurement channel is
// counted, not fatal; and a receive-validate-step-encode-publish cycle allocates nothing.
#include "twin/twin_node.hpp"

#include <lcm/lcm.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "forgetwin/lcmt_twin_status.hpp"
#include "replay/presslog/lcm_log.hpp"
#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"

namespace forgetwin::twin {
namespace {

using M = lcmt_press_measurement;

struct Event {
  std::string channel;
  std::vector<std::uint8_t> bytes;
  bool operator==(const Event&) const = default;
};

// Records every message on the twin's output channels.
struct Recorder {
  std::vector<Event> events;
  static void Handle(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
    const auto* data = static_cast<const std::uint8_t*>(rbuf->data);
    static_cast<Recorder*>(self)->events.push_back(
        Event{channel, std::vector<std::uint8_t>(data, data + rbuf->data_size)});
  }
};

// A memq bus with the twin on it; the test plays the press.
class Bus {
 public:
  Bus() : lcm_(lcm_create("memq://")) {
    if (lcm_ == nullptr) throw std::runtime_error("memq:// did not open");
    core_ = std::make_unique<TwinCore>(test::TestCase().press);
    node_ = std::make_unique<TwinNode>(lcm_, *core_, ChannelsWithPrefix(kDefaultChannelPrefix));
    buffer_.resize(static_cast<std::size_t>(M{}.getEncodedSize()));
  }
  ~Bus() {
    node_.reset();
    lcm_destroy(lcm_);
  }
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  void Record(Recorder& r) { lcm_subscribe(lcm_, "FORGE_TWIN_.*", &Recorder::Handle, &r); }
  void Send(const M& m) {
    const int n = m.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
    SendBytes(buffer_.data(), n);
  }
  void SendBytes(const void* data, int size) {
    lcm_publish(lcm_, node_->channels().measurement.c_str(), data, static_cast<unsigned int>(size));
  }
  // Dispatches the next queued message (the measurement, or one of the twin's own).
  int HandleOne() { return lcm_handle_timeout(lcm_, 0); }
  void Drain() {
    while (HandleOne() > 0) {
    }
  }
  lcm_t* lcm() { return lcm_; }
  TwinCore& core() { return *core_; }
  TwinNode& node() { return *node_; }

 private:
  lcm_t* lcm_;
  std::unique_ptr<TwinCore> core_;
  std::unique_ptr<TwinNode> node_;
  std::vector<std::uint8_t> buffer_;
};

// The faulty log plus a message of another type, through a fresh twin on a fresh memq bus.
std::vector<Event> PlayFaultyLog() {
  Bus bus;
  Recorder recorder;
  bus.Record(recorder);
  bus.node().PublishStatus();
  const std::vector<M> log = test::ReadLog(test::kFaultyLog);
  for (std::size_t i = 0; i < log.size(); ++i) {
    bus.Send(log[i]);
    bus.Drain();
    if (i == 100) {
      const lcmt_twin_status wrong{};
      std::vector<std::uint8_t> bytes(static_cast<std::size_t>(wrong.getEncodedSize()));
      bus.SendBytes(bytes.data(), wrong.encode(bytes.data(), 0, static_cast<int>(bytes.size())));
      bus.Drain();
    }
  }
  bus.core().Stop("end of log");
  bus.node().PublishStatus();
  bus.Drain();
  return recorder.events;
}

TEST(TwinNode, SameMeasurementsGiveIdenticalBytesOnEveryChannelRunAfterRun) {
  const std::vector<Event> first = PlayFaultyLog();
  const std::vector<Event> second = PlayFaultyLog();
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i)
    ASSERT_EQ(first[i], second[i]) << "event " << i;
  std::size_t predictions = 0, fields = 0, statuses = 0;
  for (const Event& e : first) {
    predictions += e.channel == "FORGE_TWIN_PREDICTION";
    fields += e.channel == "FORGE_TWIN_FIELD";
    statuses += e.channel == "FORGE_TWIN_STATUS";
  }
  EXPECT_EQ(predictions, 582u);  // the faulty log's accepted samples
  EXPECT_GT(fields, 50u);
  EXPECT_GT(statuses, 6u);
  EXPECT_EQ(predictions + fields + statuses, first.size());
}

TEST(TwinNode, MessageOfAnotherTypeIsCountedAsBadFingerprint) {
  Bus bus;
  const lcmt_twin_status wrong{};
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(wrong.getEncodedSize()));
  bus.SendBytes(bytes.data(), wrong.encode(bytes.data(), 0, static_cast<int>(bytes.size())));
  const std::uint8_t truncated[5] = {1, 2, 3, 4, 5};
  bus.SendBytes(truncated, 5);
  bus.Drain();
  EXPECT_EQ(bus.core().counts().rejected_bad_fingerprint, 2);
  EXPECT_EQ(bus.core().status().rejected_bad_fingerprint, 2);
  bus.Send(test::Sample(0, -1e-3, 0));
  bus.Drain();
  EXPECT_EQ(bus.core().counts().accepted, 1);  // and the twin carries on
}

// Per cycle: the test publishes a measurement (outside the guard: memq copies a message into its
// queue with 3 mallocs when the channel has a subscriber, here the twin); under the guard one
// lcm_handle dispatches it: decode, validate, filter, step, encode, lcm_publish. Nothing listens
// to the twin's channels on this bus, so memq drops those messages without copying them, and the
// guard sees the twin's own allocations only: there must be none. Over the whole faulty log
// (rejections, fields, statuses included) after the first 60 samples (set-up, the first
// messages on each channel). tests/twin/twin_node_udpm_test.cpp checks the same over udpm,
// where the messages really go out.
TEST(TwinNode, CycleOverMemqAllocatesNothing) {
  Bus bus;
  const std::vector<M> log = test::ReadLog(test::kFaultyLog);
  for (std::size_t i = 0; i < 60; ++i) {
    bus.Send(log[i]);
    bus.Drain();
  }
  std::int64_t published = 0;
  for (std::size_t i = 60; i < log.size(); ++i) {
    bus.Send(log[i]);
    {
      forgetwin::test::HeapGuard guard("one twin cycle over memq");
      ASSERT_GT(bus.HandleOne(), 0);
    }
    published += (bus.core().prediction_ready() ? 1 : 0) + (bus.core().field_ready() ? 1 : 0) +
                 (bus.core().status_ready() ? 1 : 0);
  }
  EXPECT_GT(published, 527);  // a prediction per accepted sample, plus fields and statuses
  EXPECT_EQ(bus.node().publish_errors(), 0);
}

// Sequence numbers the twin never received are counted lost (LCM's bounded queue drops them when
// the twin falls behind); a sequence that goes back (a source restarting) counts none.
TEST(TwinNode, SkippedSequenceNumbersAreCountedLost) {
  Bus bus;
  for (const std::int64_t seq : {0, 1, 5, 6}) {
    bus.Send(test::Sample(seq * 10'000, -1e-3, seq));
    bus.Drain();
  }
  EXPECT_EQ(bus.node().lost(), 3);
  bus.Send(test::Sample(70'000, -1e-3, 0));
  bus.Send(test::Sample(80'000, -1e-3, 1));
  bus.Drain();
  EXPECT_EQ(bus.node().lost(), 3);
}

TEST(TwinNode, DefaultMeasurementChannelIsTheLogConvertersDefault) {
  const Channels c = ChannelsWithPrefix(kDefaultChannelPrefix);
  EXPECT_EQ(c.measurement, presslog::kDefaultPressChannel);
  EXPECT_EQ(c.prediction, "FORGE_TWIN_PREDICTION");
  EXPECT_EQ(c.field, "FORGE_TWIN_FIELD");
  EXPECT_EQ(c.status, "FORGE_TWIN_STATUS");
}

TEST(TwinNode, PrefixWithRegexCharactersOrTooLongIsRejected) {
  EXPECT_THROW(ChannelsWithPrefix("FT.*"), std::invalid_argument);
  EXPECT_THROW(ChannelsWithPrefix(std::string(50, 'P')), std::invalid_argument);
  EXPECT_EQ(ChannelsWithPrefix("FT_").measurement, "FT_PRESS_MEASUREMENT");
}

}  // namespace
}  // namespace forgetwin::twin
