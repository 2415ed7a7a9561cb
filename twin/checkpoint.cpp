#include "twin/checkpoint.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <type_traits>
#include <utility>

#include "forgetwin/lcmt_twin_status.hpp"

namespace forgetwin::twin {

namespace {

static_assert(std::is_trivially_copyable_v<TwinCore::LightState>,
              "a checkpoint holds TwinCore::LightState's bytes");

constexpr char kMagic[8] = {'F', 'T', 'W', 'I', 'N', 'C', 'K', 'P'};
constexpr char kTailMagic[8] = {'F', 'T', 'W', 'I', 'N', 'T', 'A', 'L'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint8_t kMeasurement = 1, kUndecodable = 2;
constexpr std::uint32_t kModeBetween = 0, kModeJournal = 1, kModeAbandon = 2;
constexpr std::size_t kRecordHeader = 1 + 4;  // kind, length
constexpr std::size_t kTailHeader = 8 + 8;    // magic, generation

bool InStroke(Phase p) {
  return p == Phase::kContact || p == Phase::kForming || p == Phase::kRetraction;
}

// Appends raw bytes at `at` (the buffer is sized for the largest checkpoint).
class Out {
 public:
  explicit Out(std::uint8_t* data) : data_(data) {}
  void Bytes(const void* p, std::size_t n) {
    if (n == 0) return;  // an empty vector's data() may be null, which memcpy may not take
    std::memcpy(data_ + size_, p, n);
    size_ += n;
  }
  template <typename T>
  void Value(const T& v) {
    Bytes(&v, sizeof v);
  }
  std::size_t size() const { return size_; }
  std::uint8_t* data() const { return data_; }

 private:
  std::uint8_t* data_;
  std::size_t size_ = 0;
};

// Reads a checkpoint's bytes, throwing CheckpointError("checkpoint FILE: ...") on a short read.
class In {
 public:
  In(const std::vector<std::uint8_t>& bytes, const std::string& file)
      : bytes_(bytes), file_(file) {}
  void Bytes(void* p, std::size_t n, const char* what) {
    if (n > bytes_.size() - at_) {
      Fail("truncated: " + std::to_string(bytes_.size()) + " bytes end inside the " + what);
    }
    if (n == 0) return;
    std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  template <typename T>
  T Value(const char* what) {
    T v{};
    Bytes(&v, sizeof v, what);
    return v;
  }
  const std::uint8_t* Here() const { return bytes_.data() + at_; }
  std::size_t at() const { return at_; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw CheckpointError("checkpoint " + file_ + ": " + what);
  }

 private:
  const std::vector<std::uint8_t>& bytes_;
  const std::string& file_;
  std::size_t at_ = 0;
};

std::vector<std::uint8_t> ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool WriteAll(int fd, const std::uint8_t* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

std::uint64_t Fnv1a64(const void* data, std::size_t n, std::uint64_t hash) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    hash ^= p[i];
    hash *= 1099511628211ULL;
  }
  return hash;
}

std::uint64_t CaseFingerprint(const std::string& case_path, const std::string& settings) {
  std::ifstream in(case_path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the case file " + case_path);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return Fnv1a64(settings.data(), settings.size(), Fnv1a64(bytes.data(), bytes.size()));
}

Checkpointer::Checkpointer(const TwinCore& core, CheckpointConfig config)
    : config_(std::move(config)), pending_(core.light_state()), anchor_(pending_) {
  if (!(config_.interval_s >= 0.0) || config_.journal_capacity < 1) {
    throw CheckpointError("checkpoint: interval " + std::to_string(config_.interval_s) +
                          " s, journal " + std::to_string(config_.journal_capacity) +
                          " messages; expected >= 0 s and >= 1 message");
  }
  std::error_code ec;
  std::filesystem::create_directories(config_.directory, ec);
  directory_fd_ = ::open(config_.directory.c_str(), O_RDONLY | O_DIRECTORY);
  if (directory_fd_ < 0) {
    throw CheckpointError("checkpoint directory " + config_.directory +
                          ": cannot create or open it: " + std::strerror(errno));
  }
  path_ = config_.directory + "/checkpoint";
  temporary_path_ = config_.directory + "/checkpoint.tmp";
  tail_path_ = config_.directory + "/journal.tail";
  message_size_ = static_cast<std::size_t>(lcmt_press_measurement{}.getEncodedSize());
  const std::size_t campaign = core.estimator() ? core.estimator()->campaign_size() : 0;
  pending_campaign_.assign(campaign, 0.0);
  anchor_campaign_.assign(campaign, 0.0);
  current_campaign_.assign(campaign, 0.0);
  const std::size_t record = kRecordHeader + message_size_;
  journal_.assign(static_cast<std::size_t>(config_.journal_capacity) * record, 0);
  buffer_.assign(8 + 4 + 4 + 8 + 8 + 8 + 8 + sizeof(TwinCore::LightState) + 8 + 4 + 1 +
                     campaign * sizeof(double) + 8 + 8 + journal_.size() + 8,
                 0);
  record_.assign(record + 8, 0);
  // The layout: what must match for the bytes to mean the same.
  const std::uint64_t parts[] = {kVersion,
                                 sizeof(TwinCore::LightState),
                                 alignof(TwinCore::LightState),
                                 campaign,
                                 message_size_,
                                 static_cast<std::uint64_t>(lcmt_press_measurement::getHash()),
                                 static_cast<std::uint64_t>(lcmt_twin_status::getHash())};
  layout_fingerprint_ = Fnv1a64(parts, sizeof parts);
}

Checkpointer::~Checkpointer() {
  if (tail_fd_ >= 0) ::close(tail_fd_);
  if (directory_fd_ >= 0) ::close(directory_fd_);
}

// A contact (StrokeTracker) comes only from the approach or the retraction: only then can this
// message's state-before become an anchor, so only then is it copied (about 55 kB).
void Checkpointer::Before(const TwinCore& core) {
  stroke_before_ = core.status().stroke;
  if (core.phase() != Phase::kApproach && core.phase() != Phase::kRetraction) return;
  pending_ = core.light_state();
  if (const Estimator* e = core.estimator()) {
    e->SaveCampaign(pending_campaign_.data(), pending_strokes_, pending_started_);
  }
}

void Checkpointer::AfterMeasurement(TwinCore& core, const lcmt_press_measurement& m) {
  std::uint8_t* slot = record_.data() + kRecordHeader;
  const int n = m.encode(slot, 0, static_cast<int>(message_size_));
  After(core, kMeasurement, static_cast<std::uint32_t>(n < 0 ? 0 : n), slot);
}

void Checkpointer::AfterUndecodable(TwinCore& core, std::int64_t bytes) {
  const auto length = static_cast<std::uint32_t>(std::clamp<std::int64_t>(bytes, 0, 1 << 30));
  After(core, kUndecodable, length, nullptr);
}

void Checkpointer::After(TwinCore& core, std::uint8_t kind, std::uint32_t length,
                         const std::uint8_t* data) {
  const bool in_stroke = InStroke(core.phase());
  if (core.status().stroke != stroke_before_) {
    // A contact: the state ahead of it is the stroke's anchor, the journal starts here.
    // (status().stroke counts contacts only: StrokeTracker::Update.)
    std::swap(anchor_, pending_);
    std::swap(anchor_campaign_, pending_campaign_);
    anchor_strokes_ = pending_strokes_;
    anchor_started_ = pending_started_;
    journal_bytes_ = 0;
    journal_count_ = 0;
    anchored_ = true;
    journal_full_ = false;
  }
  if (!in_stroke) {
    journal_bytes_ = 0;
    journal_count_ = 0;
    anchored_ = false;
    journal_full_ = false;
  } else if (anchored_ && !journal_full_) {
    if (journal_count_ >= config_.journal_capacity) {
      journal_full_ = true;
      journal_bytes_ = 0;
      journal_count_ = 0;
      core.ReportJournalFull(config_.journal_capacity);
    } else {
      Append(kind, length, data);
    }
  }
  if (!replaying_) {
    AppendTail(kind, length, data);
    const std::int64_t now = core.status().utime;
    const bool stroke_end = was_in_stroke_ && !in_stroke;
    // A clock that ran back (a restarted source) restarts the interval.
    const bool interval_due = !write_clock_ || now >= next_write_utime_ || now < last_write_utime_;
    if (stroke_end || interval_due) Write(core);
  }
  was_in_stroke_ = in_stroke;
}

void Checkpointer::Append(std::uint8_t kind, std::uint32_t length, const std::uint8_t* data) {
  std::uint8_t* at = journal_.data() + journal_bytes_;
  at[0] = kind;
  std::memcpy(at + 1, &length, 4);
  const std::size_t payload = kind == kMeasurement ? length : 0;
  if (payload > 0) std::memcpy(at + kRecordHeader, data, payload);
  journal_bytes_ += kRecordHeader + payload;
  ++journal_count_;
}

// One tail record: the journal record and the FNV-1a of it. Appended with one write().
void Checkpointer::AppendTail(std::uint8_t kind, std::uint32_t length, const std::uint8_t* data) {
  if (tail_fd_ < 0) return;
  std::uint8_t* r = record_.data();
  r[0] = kind;
  std::memcpy(r + 1, &length, 4);
  const std::size_t payload = kind == kMeasurement ? length : 0;
  if (payload > 0 && data != r + kRecordHeader) std::memmove(r + kRecordHeader, data, payload);
  const std::uint64_t sum = Fnv1a64(r, kRecordHeader + payload);
  std::memcpy(r + kRecordHeader + payload, &sum, 8);
  if (!WriteAll(tail_fd_, r, kRecordHeader + payload + 8)) ++write_errors_;
}

std::size_t Checkpointer::Serialise(const TwinCore& core) {
  const bool in_stroke = InStroke(core.phase());
  const std::uint32_t mode = !in_stroke                      ? kModeBetween
                             : (anchored_ && !journal_full_) ? kModeJournal
                                                             : kModeAbandon;
  Out out(buffer_.data());
  out.Bytes(kMagic, sizeof kMagic);
  out.Value(kVersion);
  out.Value(mode);
  out.Value(config_.case_fingerprint);
  out.Value(layout_fingerprint_);
  out.Value(generation_);
  const std::uint64_t state_size = sizeof(TwinCore::LightState);
  out.Value(state_size);
  const std::uint64_t campaign = current_campaign_.size();
  if (mode == kModeJournal) {
    out.Bytes(&anchor_, sizeof anchor_);
    out.Value(campaign);
    out.Value(static_cast<std::int32_t>(anchor_strokes_));
    out.Value(static_cast<std::uint8_t>(anchor_started_));
    out.Bytes(anchor_campaign_.data(), campaign * sizeof(double));
    out.Value(static_cast<std::uint64_t>(journal_count_));
    out.Value(static_cast<std::uint64_t>(journal_bytes_));
    out.Bytes(journal_.data(), journal_bytes_);
  } else {
    const TwinCore::LightState now = core.light_state();
    out.Bytes(&now, sizeof now);
    int strokes = 0;
    bool started = false;
    if (const Estimator* e = core.estimator()) {
      e->SaveCampaign(current_campaign_.data(), strokes, started);
    }
    out.Value(campaign);
    out.Value(static_cast<std::int32_t>(strokes));
    out.Value(static_cast<std::uint8_t>(started));
    out.Bytes(current_campaign_.data(), campaign * sizeof(double));
    out.Value(std::uint64_t{0});
    out.Value(std::uint64_t{0});
  }
  const std::uint64_t sum = Fnv1a64(out.data(), out.size());
  out.Value(sum);
  return out.size();
}

std::vector<std::uint8_t> Checkpointer::Image(const TwinCore& core) {
  const std::size_t n = Serialise(core);
  return {buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(n)};
}

// checkpoint.tmp, fsync, rename over checkpoint, fsync of the directory; then a new tail.
void Checkpointer::Write(const TwinCore& core) {
  ++generation_;
  const std::size_t n = Serialise(core);
  const int fd = ::open(temporary_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  bool ok = fd >= 0 && WriteAll(fd, buffer_.data(), n) && ::fsync(fd) == 0;
  if (fd >= 0) ok = ::close(fd) == 0 && ok;
  ok = ok && ::rename(temporary_path_.c_str(), path_.c_str()) == 0 && ::fsync(directory_fd_) == 0;
  if (!ok) {
    ++write_errors_;
    --generation_;
    return;
  }
  ++written_;
  write_clock_ = true;
  last_write_utime_ = core.status().utime;
  next_write_utime_ = last_write_utime_ + static_cast<std::int64_t>(config_.interval_s * 1e6);
  ResetTail();
}

// The tail restarts empty, stamped with the checkpoint's generation.
void Checkpointer::ResetTail() {
  if (tail_fd_ < 0) {
    tail_fd_ = ::open(tail_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (tail_fd_ < 0) {
      ++write_errors_;
      return;
    }
  }
  std::uint8_t header[kTailHeader];
  std::memcpy(header, kTailMagic, 8);
  std::memcpy(header + 8, &generation_, 8);
  if (::ftruncate(tail_fd_, 0) != 0 || !WriteAll(tail_fd_, header, sizeof header)) {
    ++write_errors_;
  }
}

void Checkpointer::Replay(TwinCore& core, std::uint8_t kind, std::uint32_t length,
                          const std::uint8_t* data) {
  Before(core);
  if (kind == kMeasurement) {
    replayed_.decode(data, 0, static_cast<int>(length));
    core.Process(replayed_);
    AfterMeasurement(core, replayed_);
  } else {
    core.ProcessUndecodable(length, config_.channel.c_str());
    AfterUndecodable(core, length);
  }
}

ResumeReport Checkpointer::Resume(TwinCore& core) {
  const std::vector<std::uint8_t> bytes = ReadWhole(path_);
  In in(bytes, path_);
  if (bytes.empty()) {
    in.Fail(std::filesystem::exists(path_) ? "empty (0 bytes)"
                                           : "missing: nothing to resume from (start without "
                                             "--resume, or with --checkpoint to make one)");
  }
  char magic[8];
  in.Bytes(magic, sizeof magic, "magic");
  if (std::memcmp(magic, kMagic, sizeof magic) != 0) {
    in.Fail("not a forge-twin checkpoint (its first 8 bytes are not \"FTWINCKP\")");
  }
  if (bytes.size() < 8 + 8) in.Fail("truncated: " + std::to_string(bytes.size()) + " bytes");
  // The checksum first: a damaged file says so before any field of it is believed.
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (Fnv1a64(bytes.data(), bytes.size() - 8) != stored) {
    in.Fail("corrupt or truncated: its FNV-1a checksum does not match its " +
            std::to_string(bytes.size()) + " bytes");
  }
  const std::uint64_t version = in.Value<std::uint32_t>("version");
  if (version != kVersion) {
    in.Fail("format version " + std::to_string(version) + "; this forge-twin reads version " +
            std::to_string(kVersion));
  }
  ResumeReport report;
  const std::uint32_t mode = in.Value<std::uint32_t>("mode");
  if (mode > kModeAbandon) in.Fail("unknown mode " + std::to_string(mode));
  report.mode = static_cast<int>(mode);
  if (in.Value<std::uint64_t>("case fingerprint") != config_.case_fingerprint) {
    in.Fail(
        "made for another case file or other settings (its case fingerprint differs: the case "
        "file's bytes, --field-interval, --max-steps-per-sample and the estimator options must "
        "be the same)");
  }
  if (in.Value<std::uint64_t>("layout fingerprint") != layout_fingerprint_) {
    in.Fail("made by another build of forge-twin (its layout fingerprint differs)");
  }
  generation_ = in.Value<std::uint64_t>("generation");
  report.generation = static_cast<std::int64_t>(generation_);
  if (in.Value<std::uint64_t>("state size") != sizeof(TwinCore::LightState)) {
    in.Fail("the twin state's size differs");
  }
  TwinCore::LightState state = core.light_state();
  in.Bytes(&state, sizeof state, "twin state");
  if (in.Value<std::uint64_t>("campaign size") != current_campaign_.size()) {
    in.Fail("the estimator's campaign size differs (--estimate on one side only?)");
  }
  const auto strokes = in.Value<std::int32_t>("campaign strokes");
  const bool started = in.Value<std::uint8_t>("campaign flag") != 0;
  in.Bytes(current_campaign_.data(), current_campaign_.size() * sizeof(double), "campaign");
  const auto entries = in.Value<std::uint64_t>("journal length");
  const auto journal_bytes = in.Value<std::uint64_t>("journal size");
  if (journal_bytes != bytes.size() - 8 - in.at()) {
    in.Fail("the journal's size (" + std::to_string(journal_bytes) +
            " bytes) does not fit the file's");
  }
  if (entries > static_cast<std::uint64_t>(config_.journal_capacity)) {
    in.Fail(std::to_string(entries) + " journal messages, above --checkpoint-journal " +
            std::to_string(config_.journal_capacity));
  }
  // Every record checked before any is fed.
  std::vector<std::pair<std::size_t, std::uint32_t>> records;
  const std::size_t journal_at = in.at();
  std::size_t at = 0;
  for (std::uint64_t i = 0; i < entries; ++i) {
    if (journal_bytes - at < kRecordHeader) in.Fail("journal record " + std::to_string(i) + " cut");
    const std::uint8_t kind = bytes[journal_at + at];
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + journal_at + at + 1, 4);
    const std::size_t payload = kind == kMeasurement ? length : 0;
    if ((kind != kMeasurement && kind != kUndecodable) ||
        (kind == kMeasurement && length != message_size_) ||
        journal_bytes - at - kRecordHeader < payload) {
      in.Fail("journal record " + std::to_string(i) + " is malformed");
    }
    records.emplace_back(journal_at + at, length);
    at += kRecordHeader + payload;
  }
  if (at != journal_bytes) in.Fail("the journal has bytes after its last record");

  core.RestoreLightState(state, mode == kModeBetween   ? TwinCore::RestoreModel::kReset
                                : mode == kModeJournal ? TwinCore::RestoreModel::kAsBuilt
                                                       : TwinCore::RestoreModel::kAbandon);
  if (Estimator* e = core.mutable_estimator()) {
    e->RestoreCampaign(current_campaign_.data(), strokes, started);
  }
  replaying_ = true;
  journal_full_ = mode == kModeAbandon;
  was_in_stroke_ = InStroke(core.phase());
  for (const auto& [offset, length] : records) {
    Replay(core, bytes[offset], length, bytes.data() + offset + kRecordHeader);
    ++report.journal;
  }
  // The tail: messages handled after the checkpoint was written.
  const std::vector<std::uint8_t> tail = ReadWhole(tail_path_);
  std::uint64_t tail_generation = 0;
  if (tail.size() >= kTailHeader && std::memcmp(tail.data(), kTailMagic, 8) == 0) {
    std::memcpy(&tail_generation, tail.data() + 8, 8);
  }
  if (!tail.empty() && tail_generation != generation_) report.tail_foreign = true;
  if (tail_generation == generation_ && !tail.empty()) {
    std::size_t t = kTailHeader;
    while (t < tail.size()) {
      if (tail.size() - t < kRecordHeader + 8) {
        report.tail_torn = true;
        break;
      }
      const std::uint8_t kind = tail[t];
      std::uint32_t length = 0;
      std::memcpy(&length, tail.data() + t + 1, 4);
      const std::size_t payload = kind == kMeasurement ? length : 0;
      std::uint64_t sum = 0;
      if ((kind != kMeasurement && kind != kUndecodable) ||
          (kind == kMeasurement && length != message_size_) ||
          tail.size() - t - kRecordHeader - 8 < payload) {
        report.tail_torn = true;
        break;
      }
      std::memcpy(&sum, tail.data() + t + kRecordHeader + payload, 8);
      if (Fnv1a64(tail.data() + t, kRecordHeader + payload) != sum) {
        report.tail_torn = true;
        break;
      }
      Replay(core, kind, length, tail.data() + t + kRecordHeader);
      ++report.tail;
      t += kRecordHeader + payload + 8;
    }
  }
  replaying_ = false;
  Write(core);
  return report;
}

}  // namespace forgetwin::twin
