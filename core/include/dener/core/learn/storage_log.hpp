// A checkpoint's storage log: the learner's stored rows (a replay ring of up to millions of
// transitions) as records in append-only segment files next to the checkpoint, so that a
// checkpoint writes only the rows stored since the previous one, not the whole buffer again.
//
//   checkpoint.safetensors        the networks, counters, worlds and the log's segment list
//   checkpoint.replay/<first>.seg the records of rows first, first + 1, ... (Learner's format)
//
// A segment file is a 16-byte header ("DENERLOG", format version, record word size) and float32
// records. The checkpoint file names each live segment with its first row, its row count, its
// committed length in bytes and the CRC-32 of those bytes: only that prefix is read, so bytes a
// killed writer appended after it are ignored (and cut off by the next append).
//
// Writing a checkpoint (save_checkpoint with a log):
//   1. append:  the records of the rows stored since the log's end go after the committed
//               prefix of the newest segment (or into a new one once it holds segment_rows);
//               the files are flushed to disk (fdatasync).
//   2. commit:  the checkpoint file, listing the new lengths, replaces the old one atomically.
//   3. collect: segment files the checkpoint no longer lists (every row evicted from the ring,
//               or left by a killed writer) are removed.
// A crash before 2 leaves the old checkpoint, whose segments' committed prefixes are untouched;
// after 2, the new one. Either is complete.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dener/core/learn/learner.hpp"

namespace dener::core::learn {

struct LogSegment {
  std::string file;    // name inside the log directory: "<first row, 15 digits>.seg"
  int64_t first = 0;   // the first row's number
  int64_t rows = 0;    // rows committed
  uint64_t bytes = 0;  // committed length (header included)
  uint32_t crc = 0;    // CRC-32 (zlib) of those bytes
};

class StorageLog {
 public:
  // The log of a checkpoint at `checkpoint_path`, in the directory "<path minus .safetensors>.replay".
  // segment_rows: rows after which the next append starts a new segment (a ring of capacity C
  // keeps about C / segment_rows + 1 segments).
  StorageLog(const std::string& checkpoint_path, int64_t segment_rows);

  // The log a checkpoint file was committed with (its "replay_log" metadata). Errc::format,
  // naming `source`, for a list that does not parse or is not contiguous.
  void set_committed(const std::string& json, const std::string& source);
  std::string committed_json() const { return json_of(committed_); }
  const std::vector<LogSegment>& segments() const { return committed_; }
  int64_t end() const { return committed_.empty() ? -1 : committed_.back().first + committed_.back().rows; }

  // Step 1: appends the learner's rows after the committed end (all kept rows if the log is
  // empty or does not reach them) and syncs them. Returns the segment list to commit as JSON;
  // segments whose rows the learner no longer keeps are left out. Errc::io on a write error.
  std::string append(const Learner& learner);
  // Step 3, once the checkpoint listing that JSON is in place: it becomes the committed list,
  // and the files not listed are removed (housekeeping: failures are ignored).
  void commit();
  // Removes the segment files the committed list does not name: those a writer killed between
  // steps 2 and 3, or before its first commit, left behind (a resumed run's first write calls it).
  void collect() const;

  // Restores the committed rows into a freshly made learner, segment by segment, checking each
  // one's length and CRC. Errc::io for a missing or short file, Errc::format for a CRC, header
  // or record mismatch (naming the file).
  void read_into(Learner& learner) const;

  const std::string& dir() const { return dir_; }

 private:
  static std::string json_of(const std::vector<LogSegment>& segments);
  std::string path_of(const LogSegment& s) const { return dir_ + "/" + s.file; }

  std::string dir_;
  int64_t segment_rows_;
  std::vector<LogSegment> committed_, staged_;
  bool has_staged_ = false;
};

}  // namespace dener::core::learn
