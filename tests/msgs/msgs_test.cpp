// The LCM types of msgs/: every type survives encode -> decode bit for bit, a buffer of another
// type (another fingerprint) or a truncated buffer is refused, encoding and decoding into
// buffers made beforehand allocate nothing, and every field of every .lcm file states its unit.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "forgetwin/lcmt_twin_field.hpp"
#include "forgetwin/lcmt_twin_prediction.hpp"
#include "forgetwin/lcmt_twin_status.hpp"
#include "forgetwin/lcmt_twin_timing.hpp"
#include "tests/support/heap_guard.hpp"

namespace forgetwin::msgs {
namespace {

// Larger than the largest encoded type (lcmt_twin_field: 8 + 44 + 2 * 32 * 64 * 4 bytes).
constexpr int kBufferBytes = 20000;
using Buffer = std::array<std::uint8_t, kBufferBytes>;

// A quiet NaN with a payload, to prove that NaNs travel bit for bit, not just "as NaN".
double NanWithPayload() {
  return std::bit_cast<double>(std::uint64_t{0x7ff8'0000'dead'beefULL});
}

std::uint64_t Bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}
std::uint32_t Bits(float x) {
  return std::bit_cast<std::uint32_t>(x);
}

template <class Message>
std::vector<std::uint8_t> Encode(const Message& message) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(message.getEncodedSize()));
  const int size = static_cast<int>(bytes.size());
  EXPECT_EQ(message.encode(bytes.data(), 0, size), size);
  return bytes;
}

// Decodes `bytes` into a fresh message and checks that re-encoding it gives the same bytes: LCM
// writes every field verbatim (big-endian), so equal bytes mean every field is bit-identical.
template <class Message>
std::unique_ptr<Message> DecodeAndCheckReencoding(const std::vector<std::uint8_t>& bytes) {
  auto decoded = std::make_unique<Message>();
  const int size = static_cast<int>(bytes.size());
  EXPECT_EQ(decoded->decode(bytes.data(), 0, size), size);
  EXPECT_EQ(Encode(*decoded), bytes);
  return decoded;
}

lcmt_press_measurement MakeMeasurement() {
  lcmt_press_measurement m{};
  m.utime = 4'100'000;
  m.sequence = 403;
  m.ram_position_m = NanWithPayload();
  m.measured_load_N = 62599.0;
  m.billet_temperature_K = 1645.15;
  m.top_die_temperature_K = -0.0;
  m.bottom_die_temperature_K = std::numeric_limits<double>::denorm_min();
  m.validity = lcmt_press_measurement::VALID_ALL & ~lcmt_press_measurement::VALID_RAM_POSITION;
  return m;
}

lcmt_twin_prediction MakePrediction() {
  lcmt_twin_prediction p{};
  p.utime = -1;  // before the log's start: signed times must survive too
  p.stroke = 2'000'000'001;
  p.sequence = std::numeric_limits<std::int64_t>::max();
  p.predicted_load_N = 61234.5;
  p.measured_load_N = 62599.0;
  p.load_residual_N = 1364.5;
  p.stroke_m = 0.0091440;
  p.true_strain = 0.4345;
  p.mean_plastic_strain = 0.41;
  p.max_plastic_strain = 0.97;
  p.predicted_billet_temperature_K = 677.3;
  p.kinetic_to_internal_energy_ratio = 1.25e-7;
  p.solver_status = lcmt_twin_prediction::SOLVER_BEHIND;
  p.lag_s = 0.0125;
  p.solver_steps = 123456789012;
  return p;
}

std::unique_ptr<lcmt_twin_field> MakeField() {
  auto f = std::make_unique<lcmt_twin_field>();
  f->utime = 3'000'000;
  f->stroke = 1;
  f->nr = 20;
  f->nz = 40;
  f->dr_m = 0.635e-3;
  f->dz_m = 0.3175e-3;
  f->origin_r_m = 0.0;
  f->origin_z_m = 0.3175e-3;
  for (int i = 0; i < lcmt_twin_field::MAX_NR; ++i) {
    for (int j = 0; j < lcmt_twin_field::MAX_NZ; ++j) {
      // Distinct values everywhere, so a swapped or shifted row would show.
      f->plastic_strain[i][j] = static_cast<float>(i * 1000 + j) * 1e-3f;
      f->temperature_K[i][j] = 673.15f + static_cast<float>(i) + static_cast<float>(j) * 1e-2f;
    }
  }
  f->temperature_K[31][63] = std::numeric_limits<float>::quiet_NaN();
  return f;
}

lcmt_twin_status MakeStatus() {
  lcmt_twin_status s{};
  s.utime = 6'000'000;
  s.state = lcmt_twin_status::STALE;
  s.stroke = 3;
  s.accepted = 580;
  s.rejected_nan = 5;
  s.rejected_out_of_range = 18;
  s.rejected_time_backwards = 1;
  s.rejected_duplicate = 1;
  s.rejected_glitch = 1;
  s.rejected_bad_fingerprint = 2;
  s.sequence_gaps = 2;
  s.stale_events = 1;
  const std::string text = "billet thermocouple 1372 C: open circuit";
  std::memcpy(s.last_error, text.data(), text.size());
  s.last_error_length = static_cast<std::int16_t>(text.size());
  return s;
}

TEST(PressMeasurement, RoundTripIsBitExact) {
  const lcmt_press_measurement original = MakeMeasurement();
  const auto decoded = DecodeAndCheckReencoding<lcmt_press_measurement>(Encode(original));
  EXPECT_EQ(decoded->utime, original.utime);
  EXPECT_EQ(decoded->sequence, original.sequence);
  EXPECT_EQ(Bits(decoded->ram_position_m), Bits(original.ram_position_m));  // NaN payload kept
  EXPECT_EQ(Bits(decoded->measured_load_N), Bits(original.measured_load_N));
  EXPECT_EQ(Bits(decoded->billet_temperature_K), Bits(original.billet_temperature_K));
  EXPECT_EQ(Bits(decoded->top_die_temperature_K), Bits(original.top_die_temperature_K));  // -0
  EXPECT_EQ(Bits(decoded->bottom_die_temperature_K), Bits(original.bottom_die_temperature_K));
  EXPECT_EQ(decoded->validity, original.validity);
}

TEST(TwinPrediction, RoundTripIsBitExact) {
  const lcmt_twin_prediction original = MakePrediction();
  const auto decoded = DecodeAndCheckReencoding<lcmt_twin_prediction>(Encode(original));
  EXPECT_EQ(decoded->utime, original.utime);
  EXPECT_EQ(decoded->stroke, original.stroke);
  EXPECT_EQ(decoded->sequence, original.sequence);
  EXPECT_EQ(Bits(decoded->predicted_load_N), Bits(original.predicted_load_N));
  EXPECT_EQ(Bits(decoded->measured_load_N), Bits(original.measured_load_N));
  EXPECT_EQ(Bits(decoded->load_residual_N), Bits(original.load_residual_N));
  EXPECT_EQ(Bits(decoded->stroke_m), Bits(original.stroke_m));
  EXPECT_EQ(Bits(decoded->true_strain), Bits(original.true_strain));
  EXPECT_EQ(Bits(decoded->mean_plastic_strain), Bits(original.mean_plastic_strain));
  EXPECT_EQ(Bits(decoded->max_plastic_strain), Bits(original.max_plastic_strain));
  EXPECT_EQ(Bits(decoded->predicted_billet_temperature_K),
            Bits(original.predicted_billet_temperature_K));
  EXPECT_EQ(Bits(decoded->kinetic_to_internal_energy_ratio),
            Bits(original.kinetic_to_internal_energy_ratio));
  EXPECT_EQ(decoded->solver_status, original.solver_status);
  EXPECT_EQ(Bits(decoded->lag_s), Bits(original.lag_s));
  EXPECT_EQ(decoded->solver_steps, original.solver_steps);
}

TEST(TwinField, RoundTripIsBitExact) {
  const auto original = MakeField();
  const auto decoded = DecodeAndCheckReencoding<lcmt_twin_field>(Encode(*original));
  EXPECT_EQ(decoded->utime, original->utime);
  EXPECT_EQ(decoded->stroke, original->stroke);
  EXPECT_EQ(decoded->nr, original->nr);
  EXPECT_EQ(decoded->nz, original->nz);
  EXPECT_EQ(Bits(decoded->dr_m), Bits(original->dr_m));
  EXPECT_EQ(Bits(decoded->dz_m), Bits(original->dz_m));
  EXPECT_EQ(Bits(decoded->origin_r_m), Bits(original->origin_r_m));
  EXPECT_EQ(Bits(decoded->origin_z_m), Bits(original->origin_z_m));
  for (int i = 0; i < lcmt_twin_field::MAX_NR; ++i) {
    for (int j = 0; j < lcmt_twin_field::MAX_NZ; ++j) {
      ASSERT_EQ(Bits(decoded->plastic_strain[i][j]), Bits(original->plastic_strain[i][j]))
          << "at [" << i << "][" << j << "]";
      ASSERT_EQ(Bits(decoded->temperature_K[i][j]), Bits(original->temperature_K[i][j]))
          << "at [" << i << "][" << j << "]";
    }
  }
}

TEST(TwinStatus, RoundTripIsBitExact) {
  const lcmt_twin_status original = MakeStatus();
  const auto decoded = DecodeAndCheckReencoding<lcmt_twin_status>(Encode(original));
  EXPECT_EQ(decoded->utime, original.utime);
  EXPECT_EQ(decoded->state, original.state);
  EXPECT_EQ(decoded->stroke, original.stroke);
  EXPECT_EQ(decoded->accepted, original.accepted);
  EXPECT_EQ(decoded->rejected_nan, original.rejected_nan);
  EXPECT_EQ(decoded->rejected_out_of_range, original.rejected_out_of_range);
  EXPECT_EQ(decoded->rejected_time_backwards, original.rejected_time_backwards);
  EXPECT_EQ(decoded->rejected_duplicate, original.rejected_duplicate);
  EXPECT_EQ(decoded->rejected_glitch, original.rejected_glitch);
  EXPECT_EQ(decoded->rejected_bad_fingerprint, original.rejected_bad_fingerprint);
  EXPECT_EQ(decoded->sequence_gaps, original.sequence_gaps);
  EXPECT_EQ(decoded->stale_events, original.stale_events);
  ASSERT_EQ(decoded->last_error_length, original.last_error_length);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(decoded->last_error),
                        static_cast<std::size_t>(decoded->last_error_length)),
            "billet thermocouple 1372 C: open circuit");
}

TEST(TwinTiming, RoundTripIsBitExact) {
  lcmt_twin_timing original{};
  original.utime = 4'250'000;
  original.cycles = 100;
  original.window_s = 1.0000123;
  original.press_time_s = 0.99;
  original.compute_s = 0.0123;
  original.max_cycle_s = 0.0009;
  original.real_time_factor = 0.99 / 0.0123;
  original.measurements_lost = 12'345;
  const auto decoded = DecodeAndCheckReencoding<lcmt_twin_timing>(Encode(original));
  EXPECT_EQ(decoded->utime, original.utime);
  EXPECT_EQ(decoded->cycles, original.cycles);
  EXPECT_EQ(Bits(decoded->real_time_factor), Bits(original.real_time_factor));
  EXPECT_EQ(decoded->measurements_lost, original.measurements_lost);
  EXPECT_EQ(lcmt_twin_timing{}.getEncodedSize(), 8 + 3 * 8 + 5 * 8);
}

// lcm_coretypes.h writes a double through an int64_t pointer: without -fno-strict-aliasing
// (cmake/FindLCM.cmake) GCC at -O2 keeps the zeros of a fresh local message it can see, and every
// double decodes as 0.0 while the integers decode right.
TEST(Decode, FreshLocalMessageGetsItsDoubles) {
  const std::vector<std::uint8_t> bytes = Encode(MakePrediction());
  lcmt_twin_prediction p{};
  ASSERT_EQ(p.decode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  EXPECT_EQ(p.sequence, MakePrediction().sequence);
  EXPECT_EQ(Bits(p.predicted_load_N), Bits(MakePrediction().predicted_load_N));
  EXPECT_NE(p.predicted_load_N, 0.0);
}

TEST(Fingerprint, AnotherTypesBufferIsRefused) {
  const std::vector<std::uint8_t> prediction = Encode(MakePrediction());
  lcmt_press_measurement measurement{};
  // The prediction is longer than a measurement, so only the fingerprint can refuse it.
  ASSERT_GT(prediction.size(), static_cast<std::size_t>(measurement.getEncodedSize()));
  EXPECT_LT(measurement.decode(prediction.data(), 0, static_cast<int>(prediction.size())), 0);

  const std::vector<std::uint8_t> status = Encode(MakeStatus());
  lcmt_twin_prediction into_prediction{};
  EXPECT_LT(into_prediction.decode(status.data(), 0, static_cast<int>(status.size())), 0);
}

TEST(Fingerprint, OneFlippedFingerprintBitIsRefused) {
  std::vector<std::uint8_t> bytes = Encode(MakeMeasurement());
  bytes[7] ^= 0x01;  // last byte of the big-endian 64-bit fingerprint
  lcmt_press_measurement decoded{};
  EXPECT_LT(decoded.decode(bytes.data(), 0, static_cast<int>(bytes.size())), 0);
}

TEST(Decode, TruncatedBufferIsRefused) {
  const std::vector<std::uint8_t> bytes = Encode(MakeStatus());
  lcmt_twin_status decoded{};
  EXPECT_LT(decoded.decode(bytes.data(), 0, static_cast<int>(bytes.size()) - 1), 0);
}

TEST(EncodedSize, DoesNotDependOnContent) {
  // Fixed-size types: the size a subscriber must budget for is known at start-up.
  lcmt_twin_field empty_field{};
  EXPECT_EQ(empty_field.getEncodedSize(), MakeField()->getEncodedSize());
  EXPECT_EQ(empty_field.getEncodedSize(), 8 + 8 + 4 + 2 + 2 + 4 * 8 + 2 * 32 * 64 * 4);
  lcmt_twin_status empty_status{};
  EXPECT_EQ(empty_status.getEncodedSize(), MakeStatus().getEncodedSize());
  EXPECT_EQ(lcmt_press_measurement{}.getEncodedSize(), 8 + 2 * 8 + 5 * 8 + 2);
}

TEST(Constants, MatchTheArrayExtents) {
  static_assert(std::extent_v<decltype(lcmt_twin_field::plastic_strain), 0> ==
                lcmt_twin_field::MAX_NR);
  static_assert(std::extent_v<decltype(lcmt_twin_field::plastic_strain), 1> ==
                lcmt_twin_field::MAX_NZ);
  static_assert(std::extent_v<decltype(lcmt_twin_field::temperature_K), 0> ==
                lcmt_twin_field::MAX_NR);
  static_assert(std::extent_v<decltype(lcmt_twin_field::temperature_K), 1> ==
                lcmt_twin_field::MAX_NZ);
  static_assert(std::extent_v<decltype(lcmt_twin_status::last_error)> ==
                lcmt_twin_status::MAX_ERROR_LENGTH);
  // Odr-use (binding to a const reference) links: the constants are inline constexpr.
  EXPECT_EQ(std::max(lcmt_twin_field::MAX_NR, std::int16_t{0}), 32);
}

TEST(Constants, ValidityBitsAreDistinctAndMakeValidAll) {
  using M = lcmt_press_measurement;
  const std::array<int, 5> bits = {M::VALID_RAM_POSITION, M::VALID_LOAD,
                                   M::VALID_BILLET_TEMPERATURE, M::VALID_TOP_DIE_TEMPERATURE,
                                   M::VALID_BOTTOM_DIE_TEMPERATURE};
  int all = 0;
  for (const int bit : bits) {
    EXPECT_TRUE(std::has_single_bit(static_cast<unsigned>(bit))) << bit;
    EXPECT_EQ(all & bit, 0) << "bit " << bit << " used twice";
    all |= bit;
  }
  EXPECT_EQ(all, M::VALID_ALL);
}

TEST(Constants, StatusStatesAreDistinct) {
  using S = lcmt_twin_status;
  const std::set<int> states = {S::STARTING, S::WAITING,    S::APPROACH, S::CONTACT,
                                S::FORMING,  S::RETRACTION, S::STALE,    S::STOPPED};
  EXPECT_EQ(states.size(), 8u);
}

// Encoding into and decoding from buffers made beforehand, into messages made beforehand, is
// what the twin's receive-step-publish cycle does: it must not touch the heap.
TEST(Allocation, EncodeAndDecodeIntoPremadeBuffersAllocateNothing) {
  auto buffer = std::make_unique<Buffer>();
  const lcmt_press_measurement measurement = MakeMeasurement();
  const lcmt_twin_prediction prediction = MakePrediction();
  const auto field = MakeField();
  const lcmt_twin_status status = MakeStatus();
  lcmt_press_measurement measurement_in{};
  lcmt_twin_prediction prediction_in{};
  auto field_in = std::make_unique<lcmt_twin_field>();
  lcmt_twin_status status_in{};
  std::array<int, 8> results{};
  {
    forgetwin::test::HeapGuard guard("encode/decode of the four types");
    results[0] = measurement.encode(buffer->data(), 0, kBufferBytes);
    results[1] = measurement_in.decode(buffer->data(), 0, kBufferBytes);
    results[2] = prediction.encode(buffer->data(), 0, kBufferBytes);
    results[3] = prediction_in.decode(buffer->data(), 0, kBufferBytes);
    results[4] = field->encode(buffer->data(), 0, kBufferBytes);
    results[5] = field_in->decode(buffer->data(), 0, kBufferBytes);
    results[6] = status.encode(buffer->data(), 0, kBufferBytes);
    results[7] = status_in.decode(buffer->data(), 0, kBufferBytes);
  }
  for (std::size_t k = 0; k < results.size(); k += 2) {
    EXPECT_GT(results[k], 0) << "encode " << k / 2;
    EXPECT_EQ(results[k + 1], results[k]) << "decode " << k / 2;
  }
}

// --- Conventions of the .lcm files themselves -------------------------------------------------

std::string ReadLcmFile(const std::string& name) {
  const std::string path = std::string(FORGETWIN_SOURCE_DIR) + "/msgs/" + name;
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot open " << path;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The field declarations (not constants) of a .lcm file, as (declaration, comment) pairs; the
// declaration is the text up to its `;`.
std::vector<std::pair<std::string, std::string>> Fields(const std::string& text) {
  static const std::regex field(
      R"(^\s*((int8_t|int16_t|int32_t|int64_t|float|double|byte|boolean|string)\s+)"
      R"([A-Za-z_][A-Za-z0-9_]*[^;]*;)\s*(//(.*))?$)");
  std::vector<std::pair<std::string, std::string>> fields;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_match(line, match, field)) fields.emplace_back(match[1].str(), match[4].str());
  }
  return fields;
}

// The unit is the first word after the first comma of the comment ("top die position, m; ...").
std::string UnitOf(const std::string& comment) {
  const std::size_t comma = comment.find(", ");
  if (comma == std::string::npos) return "";
  std::string unit = comment.substr(comma + 2);
  unit = unit.substr(0, unit.find_first_of(" ;:()"));
  return unit;
}

class LcmFile : public ::testing::TestWithParam<const char*> {};

TEST_P(LcmFile, FirstFieldIsUtimeInMicroseconds) {
  const auto fields = Fields(ReadLcmFile(GetParam()));
  ASSERT_FALSE(fields.empty());
  EXPECT_NE(fields.front().first.find("int64_t utime;"), std::string::npos) << fields.front().first;
  EXPECT_EQ(UnitOf(fields.front().second), "us");
}

TEST_P(LcmFile, EveryFieldCommentStatesAnSiUnit) {
  const std::set<std::string> units = {"us", "s", "m", "N", "K", "1"};
  for (const auto& [declaration, comment] : Fields(ReadLcmFile(GetParam()))) {
    EXPECT_TRUE(units.contains(UnitOf(comment)))
        << GetParam() << ": `" << declaration << "` has no unit (one of us, s, m, N, K, 1) "
        << "after the first comma of its comment";
  }
}

TEST_P(LcmFile, HasNoVariableLengthFields) {
  // A string or a variable-length array allocates on every decode (BUILD-NOTES.md).
  for (const auto& [declaration, comment] : Fields(ReadLcmFile(GetParam()))) {
    EXPECT_EQ(declaration.find("string "), std::string::npos) << declaration;
    EXPECT_FALSE(std::regex_search(declaration, std::regex(R"(\[\s*[A-Za-z_])"))) << declaration;
  }
}

INSTANTIATE_TEST_SUITE_P(Msgs, LcmFile,
                         ::testing::Values("lcmt_press_measurement.lcm", "lcmt_twin_prediction.lcm",
                                           "lcmt_twin_field.lcm", "lcmt_twin_status.lcm",
                                           "lcmt_twin_timing.lcm"));

}  // namespace
}  // namespace forgetwin::msgs
