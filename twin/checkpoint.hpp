// Restart without losing the stroke (issue 17): forge-twin --checkpoint DIR / --resume DIR.
//
// The core is deterministic (the same measurements give the same bits), so a checkpoint does not
// hold the press model, CVODE or the estimator's model copies: it holds what re-feeding the
// stroke's measurements cannot rebuild, and those measurements.
//
// What is kept, and when (the twin's own state, TwinCore::LightState: the validator with its
// counts, the ram filter's window, the stroke tracker, the status, the periodic clocks):
//   between strokes (waiting, approach: the model stands at its reference state, reset at the
//     billet temperature of its last Reset and not stepped since): the state now, and the
//     estimator's campaign (its posterior grid, from which the next stroke's friction prior is
//     made). A resume restores them and resets the model at that temperature;
//   in a stroke (contact, forming, retraction): the state just before the message that made the
//     contact (the stroke's anchor) and the journal, every message received since then
//     (accepted or not, in LCM's encoding). A resume restores the anchor and feeds the journal
//     through TwinCore::Process() with publishing suppressed: the model reaches the same state
//     bit for bit;
//   in a stroke whose journal outgrew its capacity (journal_capacity messages, sized at
//     start-up), or one joined in the middle: the state now; a resume abandons that stroke (no
//     prediction until the next approach, the status says why). The status says when the
//     journal fills.
//
// Files in DIR:
//   checkpoint    written whole at every stroke end and every interval_s of press time: into
//                 checkpoint.tmp, fsync, rename, fsync of DIR. So a checkpoint is always whole.
//   journal.tail  every message since that checkpoint, appended with write() (no fsync) as it
//                 is handled: it survives the process being killed (SIGKILL) but not the machine
//                 losing power. A resume feeds it after the checkpoint, so a killed twin loses
//                 no message it had handled; after a power loss it loses at most interval_s.
// Each tail record carries its own checksum; a torn last record (killed in the middle of a
// write) ends the tail. A tail of another generation than the checkpoint is ignored.
//
// Checkpoint format (version 1, native byte order: a checkpoint is read back by the same build
// of forge-twin on the same machine; the layout fingerprint refuses any other):
//   magic "FTWINCKP" | u32 version | u32 mode | u64 case fingerprint | u64 layout fingerprint |
//   u64 generation | u64 n, LightState bytes | u64 n, i32 campaign strokes, u8 started,
//   n doubles | u64 entries, u64 bytes, journal records | u64 FNV-1a 64 of all before it.
// A journal record: u8 kind (1 measurement, 2 undecodable), u32 length, and for a measurement
// `length` bytes of its LCM encoding (an undecodable message keeps only its length).
//
// Writing happens in the message loop and allocates nothing: the buffers are sized in the
// constructor. Resume() and the constructor allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "forgetwin/lcmt_press_measurement.hpp"
#include "twin/twin_core.hpp"

namespace forgetwin::twin {

inline constexpr std::uint64_t kFnvOffset = 14695981039346656037ULL;
// FNV-1a, 64 bits, of `n` bytes, continuing from `hash`.
std::uint64_t Fnv1a64(const void* data, std::size_t n, std::uint64_t hash = kFnvOffset);

// The case fingerprint of a checkpoint: the case file's bytes and a text of the settings that
// change the twin's results (the caller writes it: field interval, step budget, estimator).
// Throws std::runtime_error naming the file when it cannot be read.
std::uint64_t CaseFingerprint(const std::string& case_path, const std::string& settings);

// A checkpoint that cannot be used: what() names the file and what is wrong with it.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CheckpointConfig {
  std::string directory;    // where checkpoint and journal.tail live (created)
  double interval_s = 2.0;  // press time between whole checkpoints, s (0: every message)
  std::int64_t journal_capacity = 65536;  // messages a stroke's journal holds, 1
  std::uint64_t case_fingerprint = 0;     // CaseFingerprint() of the case and settings
  std::string channel;                    // the measurement channel (undecodable messages' replay)
};

// What the checkpoint held and what a resume did.
struct ResumeReport {
  int mode = 0;                 // 0 between strokes, 1 in a stroke with its journal, 2 without
  std::int64_t generation = 0;  // the checkpoint's, 1
  std::int64_t journal = 0;     // journal messages re-fed, 1
  std::int64_t tail = 0;        // tail messages re-fed, 1
  bool tail_torn = false;       // the tail's last record was cut short (ignored)
  bool tail_foreign = false;    // the tail belonged to another checkpoint (ignored)
};

class Checkpointer {
 public:
  // Sizes every buffer for `core` (its estimator's campaign) and `config` (journal capacity);
  // creates config.directory if missing. Throws CheckpointError when it cannot.
  Checkpointer(const TwinCore& core, CheckpointConfig config);
  ~Checkpointer();
  Checkpointer(const Checkpointer&) = delete;
  Checkpointer& operator=(const Checkpointer&) = delete;

  // Restores `core` (just built, nothing processed) from the directory's checkpoint and tail,
  // re-feeding their messages (nothing is published), then writes a fresh checkpoint. Throws
  // CheckpointError naming the file and the fault: missing, truncated, corrupt (checksum),
  // foreign (magic, version, layout, another case or settings).
  ResumeReport Resume(TwinCore& core);

  // Around each message (TwinNode calls them; allocation-free): Before() ahead of Process(),
  // then After...() with the message, which journals it and writes a checkpoint when one is due.
  void Before(const TwinCore& core);
  void AfterMeasurement(TwinCore& core, const lcmt_press_measurement& m);
  void AfterUndecodable(TwinCore& core, std::int64_t bytes);
  // Writes a whole checkpoint now (as at a stroke end). Allocation-free.
  void Write(const TwinCore& core);

  std::int64_t written() const { return written_; }                // checkpoints written, 1
  std::int64_t write_errors() const { return write_errors_; }      // failed writes, 1
  std::int64_t journal_entries() const { return journal_count_; }  // this stroke's, 1
  bool journal_full() const { return journal_full_; }
  const std::string& checkpoint_path() const { return path_; }

  // The checkpoint's bytes as Write() would write them now (tests); allocates.
  std::vector<std::uint8_t> Image(const TwinCore& core);

 private:
  void After(TwinCore& core, std::uint8_t kind, std::uint32_t length, const std::uint8_t* data);
  void Append(std::uint8_t kind, std::uint32_t length, const std::uint8_t* data);
  void AppendTail(std::uint8_t kind, std::uint32_t length, const std::uint8_t* data);
  std::size_t Serialise(const TwinCore& core);
  void Replay(TwinCore& core, std::uint8_t kind, std::uint32_t length, const std::uint8_t* data);
  void ResetTail();

  CheckpointConfig config_;
  std::string path_, temporary_path_, tail_path_;
  std::uint64_t layout_fingerprint_ = 0;
  std::uint64_t generation_ = 0;
  int directory_fd_ = -1, tail_fd_ = -1;
  std::size_t message_size_ = 0;  // lcmt_press_measurement's encoded size, bytes

  // Before(): the state ahead of this message; on a contact it becomes the anchor.
  TwinCore::LightState pending_, anchor_;
  std::vector<double> pending_campaign_, anchor_campaign_, current_campaign_;
  int pending_strokes_ = 0, anchor_strokes_ = 0;
  bool pending_started_ = false, anchor_started_ = false;
  std::int32_t stroke_before_ = 0;

  std::vector<std::uint8_t> journal_;  // records, journal_capacity of the largest
  std::size_t journal_bytes_ = 0;
  std::int64_t journal_count_ = 0;
  bool anchored_ = false;      // a contact was seen this stroke: anchor_ and journal_ are valid
  bool journal_full_ = false;  // the journal outgrew its capacity this stroke
  bool was_in_stroke_ = false;
  bool replaying_ = false;  // Resume(): no writes
  bool write_clock_ = false;
  std::int64_t next_write_utime_ = 0, last_write_utime_ = 0;  // us

  std::vector<std::uint8_t> buffer_;  // a whole checkpoint, sized for a full journal
  std::vector<std::uint8_t> record_;  // one tail record
  lcmt_press_measurement replayed_{};
  std::int64_t written_ = 0, write_errors_ = 0;
};

}  // namespace forgetwin::twin
