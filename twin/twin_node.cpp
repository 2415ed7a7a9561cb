#include "twin/twin_node.hpp"

#include <cstdint>
#include <stdexcept>
#include <utility>

namespace forgetwin::twin {

namespace {

// Messages the subscription may queue while the twin is busy: 10 s at 100 Hz. LCM discards
// messages beyond it rather than growing.
constexpr int kQueueCapacity = 1000;

template <typename Message>
std::vector<std::uint8_t> BufferFor(const Message& message) {
  return std::vector<std::uint8_t>(static_cast<std::size_t>(message.getEncodedSize()));
}

}  // namespace

TwinNode::TwinNode(lcm_t* lcm, TwinCore& core, Channels channels)
    : lcm_(lcm), core_(core), channels_(std::move(channels)) {
  // Every message is fixed-size: its encoded size is known before any is filled.
  prediction_buffer_ = BufferFor(core_.prediction());
  field_buffer_ = BufferFor(core_.field());
  status_buffer_ = BufferFor(core_.status());
  estimate_buffer_ = BufferFor(core_.estimate());
  subscription_ =
      lcm_subscribe(lcm_, channels_.measurement.c_str(), &TwinNode::OnMeasurement, this);
  if (subscription_ == nullptr) {
    throw std::runtime_error("LCM refused the subscription to " + channels_.measurement);
  }
  lcm_subscription_set_queue_capacity(subscription_, kQueueCapacity);
  command_subscription_ =
      lcm_subscribe(lcm_, channels_.command.c_str(), &TwinNode::OnCommand, this);
  if (command_subscription_ == nullptr) {
    lcm_unsubscribe(lcm_, subscription_);
    throw std::runtime_error("LCM refused the subscription to " + channels_.command);
  }
}

TwinNode::~TwinNode() {
  if (command_subscription_ != nullptr) lcm_unsubscribe(lcm_, command_subscription_);
  if (subscription_ != nullptr) lcm_unsubscribe(lcm_, subscription_);
}

void TwinNode::OnCommand(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* self) {
  static_cast<TwinNode*>(self)->HandleCommand(*rbuf);
}

// Commands act between measurements (LCM calls one handler at a time): a new campaign takes
// effect at the next stroke's start.
void TwinNode::HandleCommand(const lcm_recv_buf_t& rbuf) {
  if (command_.decode(rbuf.data, 0, static_cast<int>(rbuf.data_size)) < 0 ||
      command_.command != lcmt_twin_command::NEW_CAMPAIGN) {
    ++bad_commands_;
    return;
  }
  core_.NewCampaign();
  ++commands_;
}

void TwinNode::OnMeasurement(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
  static_cast<TwinNode*>(self)->Handle(*rbuf, channel);
}

void TwinNode::Handle(const lcm_recv_buf_t& rbuf, const char* channel) {
  ++messages_;
  if (checkpointer_ != nullptr) checkpointer_->Before(core_);
  const int size = static_cast<int>(rbuf.data_size);
  if (incoming_.decode(rbuf.data, 0, size) < 0) {
    core_.ProcessUndecodable(size, channel);
    if (checkpointer_ != nullptr) checkpointer_->AfterUndecodable(core_, size);
  } else {
    CountLost(incoming_.sequence);
    core_.Process(incoming_);
    if (checkpointer_ != nullptr) checkpointer_->AfterMeasurement(core_, incoming_);
  }
  PublishReady();
}

// Sequence numbers skipped since the last one received (saturating: a source may send any).
void TwinNode::CountLost(std::int64_t sequence) {
  std::int64_t skipped = 0;
  if (has_sequence_ && sequence > last_sequence_ &&
      !__builtin_sub_overflow(sequence, last_sequence_, &skipped) && skipped > 1 &&
      __builtin_add_overflow(lost_, skipped - 1, &lost_)) {
    lost_ = INT64_MAX;
  }
  has_sequence_ = true;
  last_sequence_ = sequence;
}

void TwinNode::PublishReady() {
  if (core_.prediction_ready())
    Publish(channels_.prediction, core_.prediction(), prediction_buffer_);
  if (core_.field_ready()) Publish(channels_.field, core_.field(), field_buffer_);
  if (core_.status_ready()) Publish(channels_.status, core_.status(), status_buffer_);
  if (core_.estimate_ready()) Publish(channels_.estimate, core_.estimate(), estimate_buffer_);
}

void TwinNode::PublishStatus() {
  Publish(channels_.status, core_.status(), status_buffer_);
}

template <typename Message>
void TwinNode::Publish(const std::string& channel, const Message& message,
                       std::vector<std::uint8_t>& buffer) {
  const int size = message.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
  if (size < 0 ||
      lcm_publish(lcm_, channel.c_str(), buffer.data(), static_cast<unsigned int>(size)) < 0) {
    ++publish_errors_;
  }
}

}  // namespace forgetwin::twin
