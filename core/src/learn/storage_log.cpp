#include "dener/core/learn/storage_log.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "../kill_point.hpp"
#include "../regular_file.hpp"
#include "dener/core/error.hpp"

namespace dener::core::learn {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr char kMagic[8] = {'D', 'E', 'N', 'E', 'R', 'L', 'O', 'G'};
constexpr uint32_t kSegmentVersion = 1;
constexpr size_t kHeaderBytes = 16;

std::array<std::byte, kHeaderBytes> header() {
  std::array<std::byte, kHeaderBytes> h{};
  const uint32_t words[2] = {kSegmentVersion, static_cast<uint32_t>(sizeof(float))};
  std::memcpy(h.data(), kMagic, 8);
  std::memcpy(h.data() + 8, words, 8);
  return h;
}

uint32_t crc_of(uint32_t crc, const std::byte* data, size_t n) {
  // zlib's crc32 takes a uInt length: feed it in pieces below 4 GiB.
  while (n > 0) {
    const size_t piece = std::min<size_t>(n, size_t{1} << 30);
    crc = static_cast<uint32_t>(::crc32(crc, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(piece)));
    data += piece;
    n -= piece;
  }
  return crc;
}

std::string segment_name(int64_t first) {
  char name[32];
  std::snprintf(name, sizeof name, "%015lld.seg", static_cast<long long>(first));
  return name;
}

[[noreturn]] void io_error(const std::string& path, const char* what) {
  fail(Errc::io, path + ": " + what + ": " + std::strerror(errno));
}

// One segment file open for appending after its committed prefix.
class SegmentWriter {
 public:
  // A new segment (any file of that name, left by a killed writer, is replaced) or the
  // committed prefix of an existing one, whose tail beyond it is cut off.
  SegmentWriter(const std::string& path, LogSegment& seg, bool fresh) : path_(path), seg_(seg) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (fresh ? O_TRUNC : 0), 0644);
    if (fd_ < 0) io_error(path, "cannot open the replay log segment");
    if (fresh) {
      const auto h = header();
      seg_.bytes = 0;
      seg_.crc = static_cast<uint32_t>(::crc32(0, nullptr, 0));
      seg_.rows = 0;
      add(h.data(), h.size());
    } else {
      if (::ftruncate(fd_, static_cast<off_t>(seg_.bytes)) != 0) io_error(path, "cannot cut the segment back");
      if (::lseek(fd_, static_cast<off_t>(seg_.bytes), SEEK_SET) < 0) io_error(path, "cannot seek");
    }
  }
  ~SegmentWriter() {
    if (fd_ >= 0) ::close(fd_);
  }
  SegmentWriter(const SegmentWriter&) = delete;
  SegmentWriter& operator=(const SegmentWriter&) = delete;

  void record(std::span<const float> r) {
    add(reinterpret_cast<const std::byte*>(r.data()), r.size_bytes());
    ++seg_.rows;
  }
  // Writes what is buffered, syncs the data to disk and closes the file.
  void finish() {
    flush();
    if (::fdatasync(fd_) != 0) io_error(path_, "cannot sync the replay log segment");
    if (::close(fd_) != 0) {
      fd_ = -1;
      io_error(path_, "cannot close the replay log segment");
    }
    fd_ = -1;
  }
  int64_t rows() const { return seg_.rows; }

 private:
  void add(const std::byte* p, size_t n) {
    seg_.crc = crc_of(seg_.crc, p, n);
    seg_.bytes += n;
    buf_.insert(buf_.end(), p, p + n);
    if (buf_.size() >= kBufferBytes) flush();
  }
  void flush() {
    const std::byte* p = buf_.data();
    size_t left = buf_.size();
    while (left > 0) {
      const ssize_t w = ::write(fd_, p, left);
      if (w < 0) {
        if (errno == EINTR) continue;
        io_error(path_, "cannot write the replay log segment");
      }
      p += w;
      left -= static_cast<size_t>(w);
    }
    buf_.clear();
  }

  static constexpr size_t kBufferBytes = size_t{1} << 20;
  std::string path_;
  LogSegment& seg_;
  int fd_ = -1;
  std::vector<std::byte> buf_;
};

void sync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) io_error(dir, "cannot open the replay log directory");
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  errno = err;
  if (rc != 0 && errno != EINVAL) io_error(dir, "cannot sync the replay log directory");
}

}  // namespace

StorageLog::StorageLog(const std::string& checkpoint_path, int64_t segment_rows)
    : segment_rows_(std::max<int64_t>(segment_rows, 1)) {
  fs::path p(checkpoint_path);
  if (p.extension() == ".safetensors") p.replace_extension();
  dir_ = p.string() + ".replay";
}

std::string StorageLog::json_of(const std::vector<LogSegment>& segments) {
  json out = json::array();
  for (const LogSegment& s : segments)
    out.push_back({{"file", s.file}, {"first", s.first}, {"rows", s.rows}, {"bytes", s.bytes}, {"crc32", s.crc}});
  return out.dump();
}

void StorageLog::set_committed(const std::string& text, const std::string& source) {
  std::vector<LogSegment> segs;
  const auto bad = [&](const std::string& what) {
    fail(Errc::format, source + ": __metadata__ 'replay_log' " + what);
  };
  try {
    const json j = json::parse(text);
    if (!j.is_array()) bad("is not a list of segments");
    for (const json& e : j) {
      LogSegment s;
      s.file = e.at("file").get<std::string>();
      s.first = e.at("first").get<int64_t>();
      s.rows = e.at("rows").get<int64_t>();
      s.bytes = e.at("bytes").get<uint64_t>();
      s.crc = e.at("crc32").get<uint32_t>();
      segs.push_back(s);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    bad(std::string("does not parse: ") + e.what());
  }
  for (size_t k = 0; k < segs.size(); ++k) {
    const LogSegment& s = segs[k];
    // Only names this log makes: a file inside its directory, never a path elsewhere.
    if (s.first < 0 || s.file != segment_name(s.first))
      bad("names segment '" + s.file + "', not '<first row>.seg' of a row >= 0");
    if (s.rows < 0 || s.bytes < kHeaderBytes || (s.bytes - kHeaderBytes) % sizeof(float) != 0)
      bad("gives segment '" + s.file + "' " + std::to_string(s.rows) + " rows in " + std::to_string(s.bytes) + " bytes");
    if (k > 0 && s.first != segs[k - 1].first + segs[k - 1].rows)
      bad("has a gap or an overlap: segment '" + s.file + "' does not start where '" + segs[k - 1].file + "' ends");
  }
  committed_ = std::move(segs);
  has_staged_ = false;
}

std::string StorageLog::append(const Learner& learner) {
  const Learner::StorageRows kept = learner.storage_rows();
  staged_.clear();
  // Segments with a row still kept stay; the others go at commit.
  for (const LogSegment& s : committed_)
    if (s.first + s.rows > kept.first) staged_.push_back(s);
  int64_t from = staged_.empty() ? kept.first : staged_.back().first + staged_.back().rows;
  if (!staged_.empty() && (staged_.front().first > kept.first || from > kept.end)) {
    // Not this learner's log (rows it does not have, or a gap before them): start over, but
    // never by overwriting a file the committed checkpoint still needs.
    for (const LogSegment& s : committed_)
      if (s.file == segment_name(kept.first))
        fail(Errc::state, dir_ + ": the replay log holds rows this trainer does not (its newest ends at row " +
                              std::to_string(end()) + ", the trainer keeps [" + std::to_string(kept.first) + ", " +
                              std::to_string(kept.end) + ")); write the checkpoint elsewhere");
    staged_.clear();
    from = kept.first;
  }
  has_staged_ = true;
  if (from == kept.end) return json_of(staged_);

  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) fail(Errc::io, dir_ + ": cannot make the replay log directory: " + ec.message());
  bool made_file = false;
  std::unique_ptr<SegmentWriter> writer;
  const auto open_segment = [&] {
    if (!staged_.empty() && staged_.back().rows < segment_rows_) {
      writer = std::make_unique<SegmentWriter>(path_of(staged_.back()), staged_.back(), false);
    } else {
      const int64_t first = staged_.empty() ? from : staged_.back().first + staged_.back().rows;
      staged_.push_back(LogSegment{segment_name(first), first, 0, 0, 0});
      writer = std::make_unique<SegmentWriter>(path_of(staged_.back()), staged_.back(), true);
      made_file = true;
    }
  };
  open_segment();
  const int64_t total = kept.end - from;
  int64_t written = 0;
  learner.write_storage_records(from, [&](std::span<const float> r) {
    if (writer->rows() >= segment_rows_) {
      writer->finish();
      open_segment();
    }
    writer->record(r);
    if (++written == total / 2 + 1) kill_point("log-append");
  });
  writer->finish();
  if (written != total)
    fail(Errc::state, "the learner wrote " + std::to_string(written) + " replay records for rows [" +
                          std::to_string(from) + ", " + std::to_string(kept.end) + ")");
  if (made_file) sync_dir(dir_);
  kill_point("log-synced");
  return json_of(staged_);
}

void StorageLog::commit() {
  if (!has_staged_) return;
  committed_ = std::move(staged_);
  staged_.clear();
  has_staged_ = false;
  collect();
}

void StorageLog::collect() const {
  std::set<std::string> listed;
  for (const LogSegment& s : committed_) listed.insert(s.file);
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.extension() == ".seg" && !listed.count(p.filename().string())) {
      std::error_code rm;
      fs::remove(p, rm);
    }
  }
}

void StorageLog::read_into(Learner& learner) const {
  std::vector<float> words;  // the segment, header included (16 bytes = 4 words)
  for (const LogSegment& s : committed_) {
    const std::string path = path_of(s);
    const RegularFile f(path);
    if (f.size() < s.bytes)
      fail(Errc::io, path + ": " + std::to_string(f.size()) + " bytes, the checkpoint committed " + std::to_string(s.bytes));
    words.resize(s.bytes / sizeof(float));
    auto* bytes = reinterpret_cast<std::byte*>(words.data());
    f.read(bytes, s.bytes, 0);
    if (crc_of(static_cast<uint32_t>(::crc32(0, nullptr, 0)), bytes, s.bytes) != s.crc)
      fail(Errc::format, path + ": the CRC-32 of its first " + std::to_string(s.bytes) +
                             " bytes differs from the checkpoint's (the segment was changed or damaged)");
    if (std::memcmp(bytes, header().data(), kHeaderBytes) != 0)
      fail(Errc::format, path + ": not a dener replay log segment of format version 1 (header)");
    const std::span<const float> records(words.data() + kHeaderBytes / sizeof(float), words.size() - kHeaderBytes / sizeof(float));
    const int64_t rows = learner.read_storage_records(records, s.first, path);
    if (rows != s.rows)
      fail(Errc::format, path + ": holds " + std::to_string(rows) + " records, the checkpoint committed " +
                             std::to_string(s.rows));
  }
}

}  // namespace dener::core::learn
