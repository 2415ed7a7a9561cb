// The twin on the LCM bus (issue 6): a thin adapter around TwinCore. It subscribes to the press
// measurements with LCM's C API and a raw handler that decodes into a long-lived message, and
// publishes the core's messages as raw bytes (lcm_publish) encoded into buffers sized once. So a
// cycle (receive, validate, step, encode, publish) allocates nothing after start-up: LCM's C++
// typed publish and subscribe would allocate per message, and its std::string channel arguments
// would allocate for names over 15 characters. The C API takes the channels as const char*.
#pragma once

#include <lcm/lcm.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "forgetwin/lcmt_twin_command.hpp"
#include "twin/channels.hpp"
#include "twin/checkpoint.hpp"
#include "twin/twin_core.hpp"

namespace forgetwin::twin {

class TwinNode {
 public:
  // Subscribes to channels.measurement on `lcm` (not owned; it must outlive the node) and sizes
  // the publish buffers. `core` must outlive the node. Throws std::runtime_error if LCM refuses
  // the subscription.
  TwinNode(lcm_t* lcm, TwinCore& core, Channels channels);
  ~TwinNode();
  TwinNode(const TwinNode&) = delete;
  TwinNode& operator=(const TwinNode&) = delete;

  // Publishes the core's current status now (at start-up, and after TwinCore::Stop()).
  void PublishStatus();
  // Journals every message into `checkpointer` (not owned; null: none) and lets it write
  // checkpoints (twin/checkpoint.hpp).
  void SetCheckpointer(Checkpointer* checkpointer) { checkpointer_ = checkpointer; }

  const Channels& channels() const { return channels_; }
  std::int64_t messages() const { return messages_; }              // measurements received, 1
  std::int64_t publish_errors() const { return publish_errors_; }  // failed lcm_publish calls, 1
  std::int64_t commands() const { return commands_; }          // commands received and obeyed, 1
  std::int64_t bad_commands() const { return bad_commands_; }  // undecodable or unknown, 1
  // Measurements the source numbered but the twin never received (sequence numbers skipped:
  // dropped by LCM's bounded subscription queue when the twin falls behind, or by the network;
  // a source's restart, its sequence going back, counts none), 1.
  std::int64_t lost() const { return lost_; }

 private:
  static void OnMeasurement(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  static void OnCommand(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  void HandleCommand(const lcm_recv_buf_t& rbuf);
  void Handle(const lcm_recv_buf_t& rbuf, const char* channel);
  void CountLost(std::int64_t sequence);
  void PublishReady();
  template <typename Message>
  void Publish(const std::string& channel, const Message& message,
               std::vector<std::uint8_t>& buffer);

  lcm_t* lcm_;
  TwinCore& core_;
  Channels channels_;
  lcm_subscription_t* subscription_ = nullptr;
  lcm_subscription_t* command_subscription_ = nullptr;
  lcmt_press_measurement incoming_{};  // decoded into in place: no allocation
  lcmt_twin_command command_{};
  std::vector<std::uint8_t> prediction_buffer_, field_buffer_, status_buffer_, estimate_buffer_;
  std::int64_t commands_ = 0, bad_commands_ = 0;
  std::int64_t messages_ = 0;
  std::int64_t publish_errors_ = 0;
  Checkpointer* checkpointer_ = nullptr;
  bool has_sequence_ = false;
  std::int64_t last_sequence_ = 0;
  std::int64_t lost_ = 0;
};

}  // namespace forgetwin::twin
