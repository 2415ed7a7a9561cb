// libFuzzer target (issue 17): the decode of the twin's own messages (lcmt_twin_prediction,
// lcmt_twin_field, lcmt_twin_status, lcmt_twin_timing) followed by what reads them,
// forge-monitor's state and the JSON its page is sent, on arbitrary field values. The first byte
// of the input picks the type, the rest is the message; the state and a client cursor live
// across the messages of one input (cut at the type's encoded size). A crash, a sanitizer report
// or an exception out of the view or its JSON (forge-monitor's server thread) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "forgetwin/lcmt_twin_field.hpp"
#include "forgetwin/lcmt_twin_prediction.hpp"
#include "forgetwin/lcmt_twin_status.hpp"
#include "forgetwin/lcmt_twin_timing.hpp"
#include "monitor/monitor_state.hpp"
#include "monitor/monitor_view.hpp"

namespace {

using namespace forgetwin;

constexpr auto kReplace = nlohmann::json::error_handler_t::replace;

// Decodes `n` bytes as a `Message` and hands it to `deliver`, or counts it undecodable.
template <typename Message, typename Deliver>
void Feed(monitor::MonitorState& state, const std::uint8_t* data, std::size_t n, double now_s,
          Deliver deliver) {
  static Message message{};  // decoded into in place, as forge-monitor does
  if (message.decode(data, 0, static_cast<int>(n)) < 0) {
    state.OnUndecodable(now_s);
  } else {
    deliver(message);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  monitor::MonitorState state(monitor::MonitorConfig{.max_points_per_stroke = 16});
  monitor::Cursor cursor;
  const std::uint8_t kind = data[0] % 4;
  ++data, --size;
  const std::size_t record = kind == 0   ? lcmt_twin_prediction{}.getEncodedSize()
                             : kind == 1 ? lcmt_twin_field{}.getEncodedSize()
                             : kind == 2 ? lcmt_twin_status{}.getEncodedSize()
                                         : lcmt_twin_timing{}.getEncodedSize();
  double now_s = 0;
  for (std::size_t at = 0; at < size || at == 0; at += record) {
    const std::size_t n = size - at < record ? size - at : record;
    now_s += 0.01;
    const std::uint8_t* bytes = data + at;
    switch (kind) {
      case 0:
        Feed<lcmt_twin_prediction>(state, bytes, n, now_s,
                                   [&](const auto& m) { state.OnPrediction(m, now_s); });
        break;
      case 1:
        Feed<lcmt_twin_field>(state, bytes, n, now_s,
                              [&](const auto& m) { state.OnField(m, now_s); });
        break;
      case 2:
        Feed<lcmt_twin_status>(state, bytes, n, now_s,
                               [&](const auto& m) { state.OnStatus(m, now_s); });
        break;
      default:
        Feed<lcmt_twin_timing>(state, bytes, n, now_s,
                               [&](const auto& m) { state.OnTiming(m, now_s); });
        break;
    }
    // What a page is sent, dumped as forge-monitor's hub dumps it (invalid UTF-8 replaced).
    const std::string update =
        monitor::NextUpdate(state, cursor, now_s).dump(-1, ' ', false, kReplace);
    if (update.empty()) __builtin_trap();
    if (size == 0) break;
  }
  // And what a new page gets (once: the field's grid makes it the slow part).
  if (monitor::Snapshot(state, now_s).dump(-1, ' ', false, kReplace).empty()) __builtin_trap();
  return 0;
}
