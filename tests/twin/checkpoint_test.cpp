// twin/checkpoint: restart without losing the stroke (issue 17). A checkpoint reads back as it
// was written; a corrupt, truncated or foreign one is refused naming the file and the fault; a
// core resumed mid-stroke from a checkpoint (and from the journal tail written after it) gives
// the uninterrupted core's predictions bit for bit, with its counts; a stroke that outgrew its
// journal is abandoned, saying so; journaling and writing allocate nothing.
#include "twin/checkpoint.hpp"

#include <unistd.h>

#include <lcm/lcm.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/heap_guard.hpp"
#include "tests/twin/twin_test_support.hpp"
#include "twin/twin_node.hpp"

namespace forgetwin::twin {
namespace {

namespace fs = std::filesystem;
using M = lcmt_press_measurement;
using P = lcmt_twin_prediction;

constexpr std::uint64_t kFingerprint = 0x1234'5678'9abc'def0ULL;
constexpr std::size_t kGenerationOffset = 8 + 4 + 4 + 8 + 8;  // magic, version, mode, two hashes

// A fresh directory per test under the system's temporary directory.
fs::path TestDirectory() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d =
      fs::temp_directory_path() / (std::string("forgetwin-checkpoint-") + info->name() + "-" +
                                   std::to_string(static_cast<long long>(::getpid())));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

CheckpointConfig ConfigIn(const fs::path& dir, double interval_s = 1e9,
                          std::int64_t journal = 65536) {
  return {.directory = dir.string(),
          .interval_s = interval_s,
          .journal_capacity = journal,
          .case_fingerprint = kFingerprint,
          .channel = "FORGE_PRESS_MEASUREMENT"};
}

std::unique_ptr<TwinCore> MakeCore() {
  return std::make_unique<TwinCore>(test::TestCase().press);
}

// What TwinNode does per message; the prediction when the sample was accepted.
void Feed(TwinCore& core, Checkpointer* c, const M& m, std::vector<P>* out) {
  if (c != nullptr) c->Before(core);
  const bool accepted = core.Process(m);
  if (c != nullptr) c->AfterMeasurement(core, m);
  if (accepted && out != nullptr) out->push_back(core.prediction());
}

// The nominal log's stroke, then the faulty log's 10 s later (two strokes, rejections, dropped
// values and a dropout in the second).
std::vector<M> TwoStrokes() {
  std::vector<M> log = test::ReadLog(test::kNominalLog);
  const std::size_t n = log.size();
  for (M m : test::ReadLog(test::kFaultyLog)) {
    m.utime += 10'000'000;
    m.sequence += static_cast<std::int64_t>(n);
    log.push_back(m);
  }
  return log;
}

std::vector<std::uint8_t> ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

// A valid checkpoint in `dir` of a core stopped in the middle of the second stroke.
void MakeCheckpoint(const fs::path& dir) {
  const std::vector<M> log = TwoStrokes();
  const auto core = MakeCore();
  Checkpointer c(*core, ConfigIn(dir));
  for (std::size_t i = 0; i < 900; ++i)
    Feed(*core, &c, log[i], nullptr);
  c.Write(*core);
}

// Resume() on a fresh core must throw naming the checkpoint file and containing `fault`.
void ExpectRefused(const fs::path& dir, const std::string& fault,
                   std::uint64_t fingerprint = kFingerprint) {
  const auto core = MakeCore();
  CheckpointConfig config = ConfigIn(dir);
  config.case_fingerprint = fingerprint;
  Checkpointer c(*core, config);
  try {
    c.Resume(*core);
    ADD_FAILURE() << "resumed from a checkpoint that should be refused (" << fault << ")";
  } catch (const CheckpointError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "checkpoint").string()), std::string::npos) << what;
    EXPECT_NE(what.find(fault), std::string::npos) << what;
  }
}

void Recompute(std::vector<std::uint8_t>& bytes) {
  const std::uint64_t sum = Fnv1a64(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
}

// Predictions equal bit for bit (NaN included).
void ExpectSamePredictions(const std::vector<P>& a, const std::vector<P>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].utime, b[i].utime) << i;
    EXPECT_EQ(a[i].stroke, b[i].stroke) << i;
    EXPECT_EQ(std::memcmp(&a[i].predicted_load_N, &b[i].predicted_load_N, 8), 0)
        << i << ": " << a[i].predicted_load_N << " against " << b[i].predicted_load_N;
    EXPECT_EQ(std::memcmp(&a[i].mean_plastic_strain, &b[i].mean_plastic_strain, 8), 0) << i;
    EXPECT_EQ(
        std::memcmp(&a[i].predicted_billet_temperature_K, &b[i].predicted_billet_temperature_K, 8),
        0)
        << i;
    EXPECT_EQ(a[i].solver_status, b[i].solver_status) << i;
    EXPECT_EQ(a[i].solver_steps, b[i].solver_steps) << i;
  }
}

void ExpectSameCounts(const TwinCore& a, const TwinCore& b) {
  const lcmt_twin_status &x = a.status(), &y = b.status();
  EXPECT_EQ(x.received, y.received);
  EXPECT_EQ(x.accepted, y.accepted);
  EXPECT_EQ(x.rejected_nan, y.rejected_nan);
  EXPECT_EQ(x.rejected_out_of_range, y.rejected_out_of_range);
  EXPECT_EQ(x.rejected_glitch, y.rejected_glitch);
  EXPECT_EQ(x.rejected_duplicate, y.rejected_duplicate);
  EXPECT_EQ(x.dropped_nan, y.dropped_nan);
  EXPECT_EQ(x.dropped_out_of_range, y.dropped_out_of_range);
  EXPECT_EQ(x.missing_values, y.missing_values);
  EXPECT_EQ(x.sequence_gaps, y.sequence_gaps);
  EXPECT_EQ(x.stale_events, y.stale_events);
  EXPECT_EQ(x.stroke, y.stroke);
  EXPECT_EQ(x.state, y.state);
}

// Written and read back: the resumed checkpointer writes the same bytes as the one it resumed
// from, but its generation, its checksum and the twin state's padding (TwinCore::LightState is
// copied whole; its padding bytes are indeterminate), and the resumed core's counts and stroke
// are the checkpointed core's.
TEST(Checkpoint, FormatRoundTrips) {
  const fs::path dir = TestDirectory();
  MakeCheckpoint(dir);
  std::vector<std::uint8_t> before = ReadBytes(dir / "checkpoint");
  const auto core = MakeCore();
  Checkpointer c(*core, ConfigIn(dir));
  const ResumeReport r = c.Resume(*core);
  EXPECT_EQ(r.mode, 1);       // in a stroke, with its journal
  EXPECT_GT(r.journal, 200);  // from the second stroke's contact (near sample 651) on
  EXPECT_LT(r.journal, 250);
  EXPECT_EQ(core->status().received, 900);
  EXPECT_EQ(core->status().stroke, 2);
  std::vector<std::uint8_t> after = ReadBytes(dir / "checkpoint");
  ASSERT_EQ(before.size(), after.size());
  std::uint64_t g0 = 0, g1 = 0;
  std::memcpy(&g0, before.data() + kGenerationOffset, 8);
  std::memcpy(&g1, after.data() + kGenerationOffset, 8);
  EXPECT_EQ(g1, g0 + 1);
  const std::size_t state = kGenerationOffset + 8 + 8,
                    state_end = state + sizeof(TwinCore::LightState);
  for (std::size_t i = 0; i + 8 < before.size(); ++i) {
    if (i >= kGenerationOffset && i < kGenerationOffset + 8) continue;
    if (i >= state && i < state_end) continue;
    ASSERT_EQ(before[i], after[i]) << "byte " << i << " of " << before.size();
  }
}

TEST(Checkpoint, MissingIsRefused) {
  ExpectRefused(TestDirectory(), "missing");
}

TEST(Checkpoint, CorruptIsRefused) {
  const fs::path dir = TestDirectory();
  MakeCheckpoint(dir);
  std::vector<std::uint8_t> bytes = ReadBytes(dir / "checkpoint");
  bytes[bytes.size() / 2] ^= 0x10;
  WriteBytes(dir / "checkpoint", bytes);
  ExpectRefused(dir, "corrupt or truncated: its FNV-1a checksum does not match");
}

TEST(Checkpoint, TruncatedIsRefused) {
  const fs::path dir = TestDirectory();
  MakeCheckpoint(dir);
  std::vector<std::uint8_t> bytes = ReadBytes(dir / "checkpoint");
  bytes.resize(bytes.size() * 2 / 3);
  WriteBytes(dir / "checkpoint", bytes);
  ExpectRefused(dir, "corrupt or truncated");
}

TEST(Checkpoint, AnotherFileIsRefused) {
  const fs::path dir = TestDirectory();
  WriteBytes(dir / "checkpoint", std::vector<std::uint8_t>(100, 'x'));
  ExpectRefused(dir, "not a forge-twin checkpoint");
}

TEST(Checkpoint, AnotherCaseOrSettingsIsRefused) {
  const fs::path dir = TestDirectory();
  MakeCheckpoint(dir);
  ExpectRefused(dir, "made for another case file or other settings", kFingerprint + 1);
}

TEST(Checkpoint, AnotherVersionIsRefused) {
  const fs::path dir = TestDirectory();
  MakeCheckpoint(dir);
  std::vector<std::uint8_t> bytes = ReadBytes(dir / "checkpoint");
  const std::uint32_t version = 2;
  std::memcpy(bytes.data() + 8, &version, 4);
  Recompute(bytes);
  WriteBytes(dir / "checkpoint", bytes);
  ExpectRefused(dir, "format version 2; this forge-twin reads version 1");
}

// The case fingerprint covers the case file's bytes and the settings text.
TEST(Checkpoint, CaseFingerprintChangesWithTheFileAndTheSettings) {
  const std::string path = test::kTestCase.string();
  EXPECT_EQ(CaseFingerprint(path, "a"), CaseFingerprint(path, "a"));
  EXPECT_NE(CaseFingerprint(path, "a"), CaseFingerprint(path, "b"));
  const std::string other =
      (test::kSourceDir / "cases/axial-673K-2.54mm_s-calibrated.toml").string();
  EXPECT_NE(CaseFingerprint(path, "a"), CaseFingerprint(other, "a"));
  EXPECT_THROW(CaseFingerprint("/nonexistent/case.toml", "a"), std::runtime_error);
}

// Killed in the middle of the second stroke's forming, right after a whole checkpoint: a new
// core resumed from it and fed the rest gives the uninterrupted core's predictions bit for bit
// and ends with the same counts (received, accepted, rejected, dropped, stroke).
TEST(Checkpoint, ResumedMidStrokeGivesTheUninterruptedPredictions) {
  const fs::path dir = TestDirectory();
  const std::vector<M> log = TwoStrokes();
  const std::size_t kill = 900;  // the faulty stroke's forming (contact near sample 655)
  const auto whole = MakeCore();
  std::vector<P> reference;
  for (const M& m : log)
    Feed(*whole, nullptr, m, &reference);

  std::vector<P> resumed;
  {
    const auto first = MakeCore();
    Checkpointer c(*first, ConfigIn(dir));
    for (std::size_t i = 0; i < kill; ++i)
      Feed(*first, &c, log[i], &resumed);
    ASSERT_EQ(first->phase(), Phase::kForming);
    ASSERT_EQ(first->status().stroke, 2);
    c.Write(*first);
  }  // killed: nothing more is written
  const auto second = MakeCore();
  Checkpointer c(*second, ConfigIn(dir));
  const ResumeReport r = c.Resume(*second);
  EXPECT_EQ(r.mode, 1);
  EXPECT_EQ(r.tail, 0);
  EXPECT_EQ(second->status().received, static_cast<std::int64_t>(kill));
  for (std::size_t i = kill; i < log.size(); ++i)
    Feed(*second, &c, log[i], &resumed);
  ExpectSamePredictions(resumed, reference);
  ExpectSameCounts(*second, *whole);
}

// Killed 150 messages after the last whole checkpoint: those come from the journal tail.
TEST(Checkpoint, ResumedFromTheTailLosesNoMessage) {
  const fs::path dir = TestDirectory();
  const std::vector<M> log = TwoStrokes();
  const std::size_t checkpointed = 750, kill = 900;
  const auto whole = MakeCore();
  std::vector<P> reference;
  for (const M& m : log)
    Feed(*whole, nullptr, m, &reference);

  std::vector<P> resumed;
  {
    const auto first = MakeCore();
    Checkpointer c(*first, ConfigIn(dir));
    for (std::size_t i = 0; i < kill; ++i) {
      Feed(*first, &c, log[i], &resumed);
      if (i + 1 == checkpointed) c.Write(*first);
    }
  }
  const auto second = MakeCore();
  Checkpointer c(*second, ConfigIn(dir));
  const ResumeReport r = c.Resume(*second);
  EXPECT_EQ(r.tail, static_cast<std::int64_t>(kill - checkpointed));
  EXPECT_FALSE(r.tail_torn);
  for (std::size_t i = kill; i < log.size(); ++i)
    Feed(*second, &c, log[i], &resumed);
  ExpectSamePredictions(resumed, reference);
  ExpectSameCounts(*second, *whole);
}

// Killed in the middle of writing a tail record: the torn record is ignored, the rest used.
TEST(Checkpoint, TornTailRecordIsIgnored) {
  const fs::path dir = TestDirectory();
  const std::vector<M> log = TwoStrokes();
  {
    const auto first = MakeCore();
    Checkpointer c(*first, ConfigIn(dir));
    for (std::size_t i = 0; i < 800; ++i)
      Feed(*first, &c, log[i], nullptr);
  }
  std::vector<std::uint8_t> tail = ReadBytes(dir / "journal.tail");
  ASSERT_GT(tail.size(), 7u);
  tail.erase(tail.end() - 7, tail.end());  // (resize: GCC -O1 cannot see the size is > 7)
  WriteBytes(dir / "journal.tail", tail);
  const auto second = MakeCore();
  Checkpointer c(*second, ConfigIn(dir));
  const ResumeReport r = c.Resume(*second);
  EXPECT_TRUE(r.tail_torn);
  EXPECT_EQ(second->status().received, 799);
}

// Between strokes (the ram above the billet after the first stroke): resumed, the second stroke
// is the uninterrupted one's.
TEST(Checkpoint, ResumedBetweenStrokesGivesTheUninterruptedSecondStroke) {
  const fs::path dir = TestDirectory();
  const std::vector<M> log = TwoStrokes();
  const std::size_t kill = 620;  // after the first log, before the second's contact
  const auto whole = MakeCore();
  std::vector<P> reference;
  for (const M& m : log)
    Feed(*whole, nullptr, m, &reference);
  std::vector<P> resumed;
  {
    const auto first = MakeCore();
    Checkpointer c(*first, ConfigIn(dir));
    for (std::size_t i = 0; i < kill; ++i)
      Feed(*first, &c, log[i], &resumed);
    ASSERT_EQ(first->phase(), Phase::kApproach);
    c.Write(*first);
  }
  const auto second = MakeCore();
  Checkpointer c(*second, ConfigIn(dir));
  EXPECT_EQ(c.Resume(*second).mode, 0);
  for (std::size_t i = kill; i < log.size(); ++i)
    Feed(*second, &c, log[i], &resumed);
  ExpectSamePredictions(resumed, reference);
  ExpectSameCounts(*second, *whole);
}

// A stroke longer than the journal: the status says so, the checkpoint keeps no journal, and a
// core resumed from it abandons that stroke (no predictions until the next approach) but counts
// on.
TEST(Checkpoint, StrokeBeyondTheJournalIsAbandonedOnResume) {
  const fs::path dir = TestDirectory();
  const std::vector<M> log = TwoStrokes();
  {
    const auto first = MakeCore();
    Checkpointer c(*first, ConfigIn(dir, 1e9, 100));
    std::string text;
    for (std::size_t i = 0; i < 900; ++i) {
      const bool full = c.journal_full();
      Feed(*first, &c, log[i], nullptr);
      if (!full && c.journal_full()) {
        text.assign(reinterpret_cast<const char*>(first->status().last_error),
                    static_cast<std::size_t>(first->status().last_error_length));
      }
    }
    EXPECT_TRUE(c.journal_full());
    EXPECT_NE(text.find("restart journal full (100 messages) in stroke 2"), std::string::npos)
        << text;
    c.Write(*first);
  }
  const auto second = MakeCore();
  Checkpointer c(*second, ConfigIn(dir, 1e9, 100));
  EXPECT_EQ(c.Resume(*second).mode, 2);
  const std::string text(reinterpret_cast<const char*>(second->status().last_error),
                         static_cast<std::size_t>(second->status().last_error_length));
  EXPECT_NE(text.find("resumed without stroke 2's measurements"), std::string::npos) << text;
  Feed(*second, &c, log[900], nullptr);
  EXPECT_EQ(second->prediction().solver_status, P::SOLVER_FAILED);
  EXPECT_EQ(second->status().received, 901);
}

// Journaling every message, appending the tail and writing whole checkpoints (here after every
// message) allocate nothing once set up, over the faulty stroke with its rejections.
TEST(Checkpoint, JournalingAndWritingAllocateNothing) {
  const fs::path dir = TestDirectory();
  const std::vector<M> log = TwoStrokes();
  const auto core = MakeCore();
  Checkpointer c(*core, ConfigIn(dir, 0.0));
  for (std::size_t i = 0; i < 660; ++i)
    Feed(*core, &c, log[i], nullptr);
  const std::int64_t written = c.written();
  {
    forgetwin::test::HeapGuard guard("journaling and checkpoint writes");
    for (std::size_t i = 660; i < log.size(); ++i)
      Feed(*core, &c, log[i], nullptr);
    c.Before(*core);
    core->ProcessUndecodable(12, "FORGE_PRESS_MEASUREMENT");
    c.AfterUndecodable(*core, 12);
  }
  EXPECT_GT(c.written() - written, 500);
  EXPECT_EQ(c.write_errors(), 0);
}

// With the estimator (the twin's implicit case and its model copies at 4 across, quick): the
// friction carried from the first stroke into the second comes back from the checkpoint written
// at the first stroke's end, the second stroke's messages from the tail, so the estimates after a
// resume in the second stroke are the uninterrupted ones bit for bit.
TEST(Checkpoint, ResumedWithTheEstimatorGivesTheUninterruptedEstimates) {
  const fs::path dir = TestDirectory();
  sim::Case c =
      sim::ReadCase(test::kSourceDir / "cases/axial-673K-2.54mm_s-tabulated-implicit.toml");
  c.press.billet.particles_across_radius = 4;
  TwinConfig config;
  config.estimator = EstimatorConfigFor({.enabled = true, .particles_across_radius = 4},
                                        c.run.end_stroke, c.press.billet.DieGap());
  const std::vector<M> log = TwoStrokes();
  const std::size_t kill = 900;
  const auto feed = [&](TwinCore& core, Checkpointer* ck, std::size_t from, std::size_t to,
                        std::vector<lcmt_twin_estimate>& out) {
    for (std::size_t i = from; i < to; ++i) {
      if (ck != nullptr) ck->Before(core);
      core.Process(log[i]);
      if (ck != nullptr) ck->AfterMeasurement(core, log[i]);
      if (core.estimate_ready()) out.push_back(core.estimate());
    }
  };
  std::vector<lcmt_twin_estimate> reference, resumed;
  TwinCore whole(c.press, config);
  feed(whole, nullptr, 0, log.size(), reference);
  {
    TwinCore first(c.press, config);
    Checkpointer ck(first, ConfigIn(dir));
    feed(first, &ck, 0, kill, resumed);
  }
  TwinCore second(c.press, config);
  Checkpointer ck(second, ConfigIn(dir));
  // The last whole checkpoint was the first stroke's end (between strokes, the campaign in it);
  // the second stroke so far comes from the tail.
  const ResumeReport r = ck.Resume(second);
  EXPECT_EQ(r.mode, 0);
  EXPECT_GT(r.tail, 250);
  feed(second, &ck, kill, log.size(), resumed);
  ASSERT_EQ(resumed.size(), reference.size());
  int second_stroke = 0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const lcmt_twin_estimate &a = reference[i], &b = resumed[i];
    second_stroke += a.stroke == 2;
    EXPECT_EQ(a.campaign_strokes, b.campaign_strokes) << i;
    EXPECT_EQ(std::memcmp(&a.friction_coefficient, &b.friction_coefficient, 8), 0) << i;
    EXPECT_EQ(std::memcmp(&a.temperature_offset_K, &b.temperature_offset_K, 8), 0) << i;
    EXPECT_EQ(std::memcmp(&a.forecast_load_N, &b.forecast_load_N, 8), 0) << i;
  }
  EXPECT_GT(second_stroke, 200);
  EXPECT_EQ(reference.back().campaign_strokes, 1);  // the friction was carried into stroke 2
}

// The prediction messages a TwinNode publishes on memq for log[from, to), its core resumed from
// `dir` first when `resume`, journaled into `dir` when `dir` is not empty. The node is destroyed
// at the end with nothing more written (as if killed).
std::vector<std::vector<std::uint8_t>> PlayOnMemq(const std::vector<M>& log, std::size_t from,
                                                  std::size_t to, const fs::path& dir,
                                                  bool resume) {
  struct Recorder {
    std::vector<std::vector<std::uint8_t>> events;
    static void Handle(const lcm_recv_buf_t* rbuf, const char*, void* self) {
      const auto* data = static_cast<const std::uint8_t*>(rbuf->data);
      static_cast<Recorder*>(self)->events.emplace_back(data, data + rbuf->data_size);
    }
  } recorder;
  lcm_t* lcm = lcm_create("memq://");
  const auto core = MakeCore();
  std::unique_ptr<Checkpointer> c;
  if (!dir.empty()) {
    c = std::make_unique<Checkpointer>(*core, ConfigIn(dir));
    if (resume) c->Resume(*core);
  }
  {
    TwinNode node(lcm, *core, ChannelsWithPrefix(kDefaultChannelPrefix));
    node.SetCheckpointer(c.get());
    lcm_subscribe(lcm, "FORGE_TWIN_PREDICTION", &Recorder::Handle, &recorder);
    std::vector<std::uint8_t> buffer(static_cast<std::size_t>(M{}.getEncodedSize()));
    for (std::size_t i = from; i < to; ++i) {
      const int n = log[i].encode(buffer.data(), 0, static_cast<int>(buffer.size()));
      lcm_publish(lcm, "FORGE_PRESS_MEASUREMENT", buffer.data(), static_cast<unsigned int>(n));
      while (lcm_handle_timeout(lcm, 0) > 0) {
      }
    }
  }
  lcm_destroy(lcm);
  return recorder.events;
}

// The same through TwinNode on memq (forge-twin's node, without its socket): a node killed in the
// middle of the second stroke and a new one resumed from its directory publish, between them,
// the uninterrupted node's prediction messages byte for byte.
TEST(Checkpoint, NodeKilledAndResumedPublishesTheUninterruptedPredictions) {
  const fs::path dir = TestDirectory();
  const std::vector<M> log = TwoStrokes();
  const auto whole = PlayOnMemq(log, 0, log.size(), {}, false);
  auto both = PlayOnMemq(log, 0, 900, dir, false);
  const auto after = PlayOnMemq(log, 900, log.size(), dir, true);
  both.insert(both.end(), after.begin(), after.end());
  ASSERT_EQ(both.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i)
    ASSERT_TRUE(both[i] == whole[i]) << "prediction " << i;
}

}  // namespace
}  // namespace forgetwin::twin
