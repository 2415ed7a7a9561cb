// replay/presslog: the CSV reader on the three shared press logs (tests/data/press-logs), its
// error messages on bad input, PressSample <-> lcmt_press_measurement, and the CSV -> LCM log ->
// read-back round trip, which must reproduce every sample bit for bit, stamped in press time.
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm.h>
#include <lcm/lcm-cpp.hpp>

#include "forgetwin/lcmt_twin_status.hpp"
#include "replay/presslog/csv_reader.hpp"
#include "replay/presslog/lcm_log.hpp"
#include "tests/support/heap_guard.hpp"
#include "twin/measurement_conversion.hpp"

namespace forgetwin::presslog {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using twin::IsValid;
using twin::kValidAll;
using twin::kValidBilletTemperature;
using twin::kValidLoad;
using twin::kValidRamPosition;
using twin::kValidTopDieTemperature;
using twin::TimeToUtime;
using twin::ToMeasurement;
using twin::ToSample;

const std::filesystem::path kLogDir =
    std::filesystem::path(FORGETWIN_SOURCE_DIR) / "tests/data/press-logs";
const std::filesystem::path kNominal = kLogDir / "axial-7075-673K-2.54mm_s.csv";
const std::filesystem::path kFaulty = kLogDir / "axial-7075-673K-2.54mm_s-faulty.csv";
const std::filesystem::path kFast = kLogDir / "axial-7075-573K-25.4mm_s.csv";

constexpr const char* kHeader =
    "time_s,ram_position_mm,load_kN,billet_temperature_C,top_die_temperature_C,"
    "bottom_die_temperature_C\n";

// A scratch file in this build tree (not /tmp, which other build trees share), per test.
std::filesystem::path ScratchFile(const std::string& extension) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  const std::filesystem::path dir =
      std::filesystem::path(FORGETWIN_BINARY_DIR) / "tests/replay/scratch";
  std::filesystem::create_directories(dir);
  return dir / (name + extension);
}

// The message of the std::runtime_error that parsing `csv` throws ("" if it does not throw).
std::string ParseError(const std::string& csv) {
  std::istringstream in(csv);
  try {
    ParsePressCsv(in, "bad.csv");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Tolerance of the first/last value checks: EXPECT_DOUBLE_EQ, 4 ulp. The reader computes
// mm / 1000, kN * 1000 and C + 273.15 in double, which may differ from the decimal literal of
// the SI value by an ulp.
void ExpectSample(const PressSample& s, double time_s, double ram_mm, double load_kN,
                  double billet_C, double top_C, double bottom_C) {
  EXPECT_DOUBLE_EQ(s.time_s, time_s);
  EXPECT_DOUBLE_EQ(s.ram_position_m, ram_mm * 1e-3);
  EXPECT_DOUBLE_EQ(s.load_N, load_kN * 1e3);
  EXPECT_DOUBLE_EQ(s.billet_temperature_K, billet_C + 273.15);
  EXPECT_DOUBLE_EQ(s.top_die_temperature_K, top_C + 273.15);
  EXPECT_DOUBLE_EQ(s.bottom_die_temperature_K, bottom_C + 273.15);
  EXPECT_EQ(s.validity, kValidAll);
}

std::uint64_t Bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// Bit-for-bit equality of two samples (NaN payloads included).
void ExpectBitIdentical(const PressSample& actual, const PressSample& expected, std::size_t row) {
  EXPECT_EQ(Bits(actual.time_s), Bits(expected.time_s)) << "row " << row;
  EXPECT_EQ(Bits(actual.ram_position_m), Bits(expected.ram_position_m)) << "row " << row;
  EXPECT_EQ(Bits(actual.load_N), Bits(expected.load_N)) << "row " << row;
  EXPECT_EQ(Bits(actual.billet_temperature_K), Bits(expected.billet_temperature_K))
      << "row " << row;
  EXPECT_EQ(Bits(actual.top_die_temperature_K), Bits(expected.top_die_temperature_K))
      << "row " << row;
  EXPECT_EQ(Bits(actual.bottom_die_temperature_K), Bits(expected.bottom_die_temperature_K))
      << "row " << row;
  EXPECT_EQ(actual.validity, expected.validity) << "row " << row;
}

// --- the three shared logs ---------------------------------------------------------------------

TEST(ReadPressCsv, NominalLogHas601RowsWithTheFileFirstAndLastValues) {
  const std::vector<PressSample> s = ReadPressCsv(kNominal);
  ASSERT_EQ(s.size(), 601u);  // 0 to 6 s at 100 Hz
  ExpectSample(s.front(), 0.0, -1.2687, 0.043, 400.01, 399.85, 399.78);
  ExpectSample(s.back(), 6.0, 11.4291, -0.048, 399.82, 399.69, 400.08);
}

TEST(ReadPressCsv, FastLogHas601RowsWithTheFileFirstAndLastValues) {
  const std::vector<PressSample> s = ReadPressCsv(kFast);
  ASSERT_EQ(s.size(), 601u);  // 0 to 0.6 s at 1 kHz
  ExpectSample(s.front(), 0.0, -1.2677, -0.020, 300.08, 300.03, 300.17);
  ExpectSample(s.back(), 0.6, 11.4301, -0.040, 299.90, 300.28, 299.99);
}

TEST(ReadPressCsv, NominalLogHasNoInvalidValue) {
  for (const PressSample& s : ReadPressCsv(kNominal))
    EXPECT_EQ(s.validity, kValidAll);
}

TEST(ReadPressCsv, FaultyLogHas587RowsWithTheFileFirstAndLastValues) {
  const std::vector<PressSample> s = ReadPressCsv(kFaulty);
  ASSERT_EQ(s.size(), 587u);  // 601 + 1 duplicate - 15 dropped
  ExpectSample(s.front(), 0.0, -1.2687, 0.043, 400.01, 399.85, 399.78);
  ExpectSample(s.back(), 6.0, 11.4291, -0.048, 399.82, 399.69, 400.08);
}

TEST(ReadPressCsv, FaultyLogNanValuesAreInvalidAndNan) {
  const std::vector<PressSample> s = ReadPressCsv(kFaulty);
  // Data row index (0-based) -> the one quantity the file gives as `nan` there.
  const std::vector<std::pair<std::size_t, std::uint16_t>> nan_rows = {{196, kValidRamPosition},
                                                                       {249, kValidLoad},
                                                                       {288, kValidLoad},
                                                                       {298, kValidLoad},
                                                                       {396, kValidRamPosition}};
  std::size_t invalid_rows = 0;
  for (const PressSample& sample : s)
    invalid_rows += sample.validity != kValidAll ? 1u : 0u;
  EXPECT_EQ(invalid_rows, nan_rows.size());
  for (const auto& [row, bit] : nan_rows) {
    ASSERT_LT(row, s.size());
    EXPECT_EQ(s[row].validity, kValidAll & ~bit) << "row " << row;
  }
  EXPECT_DOUBLE_EQ(s[196].time_s, 1.96);
  EXPECT_TRUE(std::isnan(s[196].ram_position_m));
  EXPECT_DOUBLE_EQ(s[249].time_s, 2.48);
  EXPECT_TRUE(std::isnan(s[249].load_N));
  EXPECT_DOUBLE_EQ(s[396].time_s, 4.10);
  EXPECT_TRUE(std::isnan(s[396].ram_position_m));
  EXPECT_DOUBLE_EQ(s[396].load_N, 62599.0);  // the other values of the row are kept
}

TEST(ReadPressCsv, FaultyLogImplausibleRowsAreKeptAsRead) {
  const std::vector<PressSample> s = ReadPressCsv(kFaulty);
  // Out of order: 2.02 s then 2.01 s.
  EXPECT_DOUBLE_EQ(s[201].time_s, 2.02);
  EXPECT_DOUBLE_EQ(s[202].time_s, 2.01);
  // Duplicate: the 2.10 s row twice.
  EXPECT_DOUBLE_EQ(s[210].time_s, 2.10);
  EXPECT_EQ(Bits(s[211].ram_position_m), Bits(s[210].ram_position_m));
  EXPECT_DOUBLE_EQ(s[211].time_s, 2.10);
  // Dropout: nothing between 3.58 s and 3.74 s.
  EXPECT_DOUBLE_EQ(s[359].time_s, 3.58);
  EXPECT_DOUBLE_EQ(s[360].time_s, 3.74);
  // +5 mm glitch at 3.07 s, valid as far as the reader is concerned.
  EXPECT_DOUBLE_EQ(s[308].time_s, 3.07);
  EXPECT_DOUBLE_EQ(s[308].ram_position_m, 11.5277e-3);
  EXPECT_EQ(s[308].validity, kValidAll);
  // Open billet thermocouple: 1372 C = 1645.15 K, valid to the reader.
  std::size_t open_thermocouple_rows = 0;
  for (const PressSample& sample : s) {
    if (sample.billet_temperature_K == 1372.0 + 273.15) {
      ++open_thermocouple_rows;
      EXPECT_TRUE(IsValid(sample, kValidBilletTemperature));
    }
  }
  EXPECT_EQ(open_thermocouple_rows, 20u);  // 4.00 s to 4.19 s
}

// --- bad input ---------------------------------------------------------------------------------

TEST(ParsePressCsv, WrongHeaderColumnNamesTheLineTheColumnAndTheExpectedName) {
  const std::string error = ParseError(
      "# comment\ntime_s,ram_position_mm,load_N,billet_temperature_C,top_die_temperature_C,"
      "bottom_die_temperature_C\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:2:"), HasSubstr("header column 3 is 'load_N'"),
                           HasSubstr("expected 'load_kN'")));
}

TEST(ParsePressCsv, HeaderWithTooFewColumnsNamesTheCountAndTheExpectedHeader) {
  const std::string error = ParseError("time_s,ram_position_mm\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:1:"), HasSubstr("header has 2 columns"),
                           HasSubstr("expected the 6 columns"), HasSubstr("load_kN")));
}

TEST(ParsePressCsv, MissingHeaderIsAnError) {
  EXPECT_THAT(ParseError("# only comments\n\n"),
              AllOf(HasSubstr("bad.csv: no header line"), HasSubstr("expected 'time_s,")));
}

TEST(ParsePressCsv, NonNumericValueNamesTheLineTheColumnTheValueAndWhatWasExpected) {
  const std::string error =
      ParseError(std::string("# c\n") + kHeader + "0.00,-1.2,0.04,400.0,400.0,400.0\n" +
                 "0.01,-1.1,0.05,open,400.0,400.0\n");
  EXPECT_THAT(error,
              AllOf(HasSubstr("bad.csv:4:"), HasSubstr("column 'billet_temperature_C' (4 of 6)"),
                    HasSubstr("value 'open'"), HasSubstr("expected a number")));
}

TEST(ParsePressCsv, NumberWithTrailingCharactersIsAnError) {
  const std::string error = ParseError(std::string(kHeader) + "0.00,-1.2mm,0.04,400,400,400\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:2:"), HasSubstr("column 'ram_position_mm'"),
                           HasSubstr("value '-1.2mm'")));
}

TEST(ParsePressCsv, InfinityIsAnError) {
  const std::string error = ParseError(std::string(kHeader) + "0.00,-1.2,inf,400,400,400\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:2:"), HasSubstr("column 'load_kN'"),
                           HasSubstr("value 'inf'"), HasSubstr("not a finite decimal number")));
}

TEST(ParsePressCsv, EmptyCellIsAMissingValueAndCounted) {
  std::istringstream in(std::string(kHeader) + "0.00,-1.2,,400,400,400\n0.01,-1.1,0.1,,,400\n");
  CsvReadCounts counts;
  const std::vector<PressSample> s = ParsePressCsv(in, "daq.csv", &counts);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(counts.empty_cells, 3u);
  EXPECT_EQ(s[0].validity, kValidAll & ~kValidLoad);
  EXPECT_TRUE(std::isnan(s[0].load_N));
  EXPECT_EQ(s[1].validity, kValidAll & ~kValidBilletTemperature & ~kValidTopDieTemperature);
}

TEST(ParsePressCsv, EmptyTimeIsAnError) {
  const std::string error = ParseError(std::string(kHeader) + ",-1.2,0.04,400,400,400\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:2:"), HasSubstr("column 'time_s'"),
                           HasSubstr("empty value; expected the sample time")));
}

TEST(ParsePressCsv, ExportDialectByteOrderMarkCrlfAndTrailingCommasIsRead) {
  std::string header = kHeader;
  header.pop_back();  // its '\n'
  std::istringstream in("\xEF\xBB\xBF# exported\r\n" + header +
                        ",\r\n0.5,1.0,2.0,400,401,402,\r\n");
  const std::vector<PressSample> s = ParsePressCsv(in, "export.csv");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].time_s, 0.5);
  EXPECT_EQ(s[0].load_N, 2000.0);
  EXPECT_EQ(s[0].validity, kValidAll);
}

TEST(ParsePressCsv, TwoTrailingCommasAreAnExtraValue) {
  const std::string error = ParseError(std::string(kHeader) + "0.5,1.0,2.0,400,401,402,,\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:2:"), HasSubstr("row has 8 values; expected 6")));
}

TEST(ParsePressCsv, TooFewValuesNamesTheLineAndTheExpectedCount) {
  const std::string error = ParseError(std::string(kHeader) + "0.00,-1.2,0.04,400,400\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:2:"), HasSubstr("row has 5 values; expected 6")));
}

TEST(ParsePressCsv, TooManyValuesNamesTheLineAndTheExpectedCount) {
  const std::string error =
      ParseError(std::string(kHeader) + "0.00,-1.2,0.04,400,400,400\n0.01,1,2,3,4,5,6\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:3:"), HasSubstr("row has 7 values; expected 6")));
}

TEST(ParsePressCsv, NanTimeIsAnError) {
  const std::string error = ParseError(std::string(kHeader) + "nan,-1.2,0.04,400,400,400\n");
  EXPECT_THAT(error, AllOf(HasSubstr("bad.csv:2:"), HasSubstr("column 'time_s'"),
                           HasSubstr("value 'nan' cannot be a sample time")));
}

TEST(ParsePressCsv, NanIsAcceptedInAnyCaseAndSpacesAroundValuesAreIgnored) {
  std::istringstream in(std::string(kHeader) + " 0.5 , NaN ,+1.5,NAN,400,400\r\n");
  const std::vector<PressSample> s = ParsePressCsv(in, "ok.csv");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].time_s, 0.5);
  EXPECT_EQ(s[0].load_N, 1500.0);
  EXPECT_EQ(s[0].validity, kValidAll & ~kValidRamPosition & ~kValidBilletTemperature);
}

TEST(ReadPressCsv, MissingFileNamesThePath) {
  try {
    ReadPressCsv(kLogDir / "no-such-log.csv");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr("no-such-log.csv"), HasSubstr("cannot open")));
  }
}

// --- PressSample <-> lcmt_press_measurement ----------------------------------------------------

TEST(MeasurementConversion, UtimeIsTimeRoundedToTheMicrosecond) {
  EXPECT_EQ(TimeToUtime(0.0), 0);
  EXPECT_EQ(TimeToUtime(0.01), 10'000);
  EXPECT_EQ(TimeToUtime(1.96), 1'960'000);
  EXPECT_EQ(TimeToUtime(6.0), 6'000'000);
  EXPECT_EQ(TimeToUtime(0.0000004), 0);
  EXPECT_EQ(TimeToUtime(0.0000006), 1);
  EXPECT_EQ(TimeToUtime(-0.25), -250'000);
}

TEST(MeasurementConversion, SampleToMessageCopiesValuesSequenceAndValidity) {
  PressSample s{};
  s.time_s = 2.48;
  s.ram_position_m = 5.0291e-3;
  s.load_N = std::numeric_limits<double>::quiet_NaN();
  s.billet_temperature_K = 673.34;
  s.top_die_temperature_K = 672.61;
  s.bottom_die_temperature_K = 673.4;
  s.validity = kValidAll & ~kValidLoad;
  const lcmt_press_measurement m = ToMeasurement(s, 249);
  EXPECT_EQ(m.utime, 2'480'000);
  EXPECT_EQ(m.sequence, 249);
  EXPECT_EQ(m.ram_position_m, s.ram_position_m);
  EXPECT_TRUE(std::isnan(m.measured_load_N));
  EXPECT_EQ(m.billet_temperature_K, s.billet_temperature_K);
  EXPECT_EQ(m.top_die_temperature_K, s.top_die_temperature_K);
  EXPECT_EQ(m.bottom_die_temperature_K, s.bottom_die_temperature_K);
  EXPECT_EQ(m.validity, lcmt_press_measurement::VALID_ALL & ~lcmt_press_measurement::VALID_LOAD);
  ExpectBitIdentical(ToSample(m), s, 0);
}

TEST(MeasurementConversion, QuantityFlaggedInvalidBecomesNanInTheSample) {
  lcmt_press_measurement m{};
  m.measured_load_N = 0.0;  // a press may send 0 with the flag cleared
  m.validity = lcmt_press_measurement::VALID_ALL & ~lcmt_press_measurement::VALID_LOAD;
  const PressSample s = ToSample(m);
  EXPECT_TRUE(std::isnan(s.load_N));
  EXPECT_FALSE(IsValid(s, kValidLoad));
  EXPECT_TRUE(IsValid(s, kValidRamPosition | kValidBilletTemperature));
}

TEST(MeasurementConversion, AllocatesNothing) {
  // The twin converts every received message: that must not touch the heap.
  PressSample s{};
  s.time_s = 1.25;
  s.validity = kValidAll;
  lcmt_press_measurement m{};
  PressSample back{};
  EXPECT_NO_HEAP_ALLOCATION(m = ToMeasurement(s, 7); back = ToSample(m));
  EXPECT_EQ(back.time_s, 1.25);
}

// --- CSV -> LCM log -> read back ---------------------------------------------------------------

class LogRoundTrip : public ::testing::TestWithParam<std::filesystem::path> {};

TEST_P(LogRoundTrip, ReproducesEverySampleBitForBitInPressTime) {
  const std::vector<PressSample> samples = ReadPressCsv(GetParam());
  const std::filesystem::path log = ScratchFile(".lcmlog");
  ASSERT_EQ(WritePressLog(log, samples), static_cast<std::int64_t>(samples.size()));

  const std::vector<PressLogEvent> events = ReadPressLog(log);
  ASSERT_EQ(events.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const lcmt_press_measurement& m = events[i].measurement;
    // Press time, to the microsecond: the CSV's times have 4 decimals.
    ASSERT_EQ(events[i].timestamp_us, std::llround(samples[i].time_s * 1e6)) << "row " << i;
    ASSERT_EQ(m.utime, events[i].timestamp_us) << "row " << i;
    ASSERT_EQ(m.sequence, static_cast<std::int64_t>(i));
    ExpectBitIdentical(ToSample(m), samples[i], i);
  }
}

INSTANTIATE_TEST_SUITE_P(SharedLogs, LogRoundTrip, ::testing::Values(kNominal, kFaulty, kFast),
                         [](const auto& param_info) {
                           std::string name = param_info.param.stem().string();
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

// The log also plays through LCM's own file:// provider (what lcm-logplayer and an LCM-driven
// replay read), every message in file order. That provider stamps rbuf->recv_utime with the
// wall clock, not the event timestamp (seen with LCM 1.3.1, speed=0): a replay must take press
// time from the message's utime, which this test checks.
TEST(PressLogFile, PlaysThroughLcmFileProviderWithPressTimeInUtime) {
  const std::vector<PressSample> samples = ReadPressCsv(kFaulty);
  const std::filesystem::path log = ScratchFile(".lcmlog");
  WritePressLog(log, samples);

  // LCM's C API: the C++ wrapper's typed dispatch trips UBSan's vptr check inside
  // lcm-cpp-impl.hpp (LCM 1.3.1), and the twin uses the C API too.
  const std::string url = "file://" + log.string() + "?mode=r&speed=0";
  lcm_t* bus = lcm_create(url.c_str());
  ASSERT_NE(bus, nullptr);
  struct Received {
    std::vector<lcmt_press_measurement> messages;
    static void Handle(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* self) {
      lcmt_press_measurement m{};
      if (m.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) > 0) {
        static_cast<Received*>(self)->messages.push_back(m);
      }
    }
  } received;
  lcm_subscription_t* subscription =
      lcm_subscribe(bus, std::string(kDefaultPressChannel).c_str(), &Received::Handle, &received);
  // One handle per event, stopping at the last sample (the bound only guards against a hang).
  for (std::size_t i = 0;
       i < samples.size() + 10 && received.messages.size() < samples.size() && lcm_handle(bus) == 0;
       ++i) {
  }
  lcm_unsubscribe(bus, subscription);
  lcm_destroy(bus);
  ASSERT_EQ(received.messages.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ASSERT_EQ(received.messages[i].utime, TimeToUtime(samples[i].time_s)) << "row " << i;
    ASSERT_EQ(received.messages[i].sequence, static_cast<std::int64_t>(i));
  }
}

TEST(PressLogReader, ReadsOnlyItsChannelAndCountsTheOthers) {
  const std::filesystem::path log = ScratchFile(".lcmlog");
  {
    PressLogWriter press(log, "PRESS_A");
    PressSample s{};
    s.validity = kValidAll;
    for (int i = 0; i < 3; ++i) {
      s.time_s = 0.5 * i;
      press.Write(ToMeasurement(s, i));
    }
    press.Close();
  }
  EXPECT_EQ(ReadPressLog(log).size(), 0u);  // nothing on the default channel
  PressLogReader reader(log, "PRESS_A");
  std::vector<std::int64_t> stamps;
  for (PressLogEvent event; reader.Next(event);)
    stamps.push_back(event.timestamp_us);
  EXPECT_EQ(stamps, (std::vector<std::int64_t>{0, 500'000, 1'000'000}));
  EXPECT_EQ(reader.skipped_events(), 0);
  PressLogReader other(log, "PRESS_B");
  PressLogEvent event;
  EXPECT_FALSE(other.Next(event));
  EXPECT_EQ(other.skipped_events(), 3);
}

TEST(PressLogReader, EventOfAnotherTypeOnItsChannelIsAnErrorNamingTheEvent) {
  const std::filesystem::path log = ScratchFile(".lcmlog");
  {
    lcm::LogFile file(log.string(), "w");
    ASSERT_TRUE(file.good());
    lcmt_twin_status status{};
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(status.getEncodedSize()));
    status.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    lcm::LogEvent event{};
    event.timestamp = 42;
    event.channel = kDefaultPressChannel;
    event.datalen = static_cast<std::int32_t>(bytes.size());
    event.data = bytes.data();
    ASSERT_EQ(file.writeEvent(&event), 0);
  }
  try {
    ReadPressLog(log);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr(log.filename().string()), HasSubstr("event 0"),
                      HasSubstr("FORGE_PRESS_MEASUREMENT"),
                      HasSubstr("does not decode as forgetwin.lcmt_press_measurement")));
  }
}

TEST(PressLogReader, FileThatIsNotAnLcmLogIsAnError) {
  try {
    PressLogReader reader(kNominal);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr(kNominal.filename().string()), HasSubstr("not an LCM log")));
  }
}

// A log damaged in the middle (cut off, a length field overwritten, bytes between events) is an
// error naming the byte offset, not a log that ends early without a word (LCM's own reader takes
// a damaged event for the end of the log; the fuzzer also found it allocating what a damaged
// header claims, up to 2 GiB).
TEST(PressLogReader, DamagedLogIsAnErrorNamingTheOffset) {
  const std::filesystem::path log = ScratchFile(".lcmlog");
  const std::vector<PressSample> samples = {{0.0, -1e-3, 0, 673.15, 673.15, 673.15, kValidAll},
                                            {0.01, -0.9e-3, 0, 673.15, 673.15, 673.15, kValidAll}};
  WritePressLog(log, samples);
  std::string bytes;
  {
    std::ifstream in(log, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t event_bytes = bytes.size() / 2;
  auto expect_damaged = [&](const std::string& content, const std::string& what) {
    std::ofstream(log, std::ios::binary | std::ios::trunc) << content;
    try {
      ReadPressLog(log);
      FAIL() << "no exception for " << what;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(std::string(e.what()),
                  AllOf(HasSubstr(log.filename().string()), HasSubstr("damaged LCM log at byte"),
                        HasSubstr(what)));
    }
  };
  expect_damaged(bytes.substr(0, bytes.size() - 5), "claims");
  std::string huge = bytes;
  huge[event_bytes + 24] = '\x7f';  // the second event's data length
  expect_damaged(huge, "claims");
  expect_damaged(bytes.substr(0, event_bytes) + "junk" + bytes.substr(event_bytes),
                 "expected the sync word");
}

TEST(PressLogWriter, ChannelLongerThanLcmAllowsIsAnError) {
  EXPECT_THROW(PressLogWriter(ScratchFile(".lcmlog"), std::string(64, 'C')), std::runtime_error);
  EXPECT_THROW(PressLogWriter(ScratchFile(".lcmlog"), ""), std::runtime_error);
}

}  // namespace
}  // namespace forgetwin::presslog
