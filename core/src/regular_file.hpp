// Reading files a user names (policies, checkpoints, run.json, metrics.csv) without hanging on
// what is not a file: opening a FIFO for reading blocks until a writer comes (`dener eval FIFO`
// hung, issue 12), and opening some devices has effects. A path is stat'ed before it is opened,
// opened with O_NONBLOCK, and its fstat must match the stat (device and inode), so a path
// swapped for a FIFO between the two calls cannot block either.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace dener::core {

// A regular file open for reading; closed by the destructor.
class RegularFile {
 public:
  // Throws Error(Errc::io): "<path>: cannot open: <strerror>", "<path>: not a regular file
  // (a FIFO)" (a directory, a character or block device, a socket), "<path>: the file was
  // replaced while being opened".
  explicit RegularFile(const std::string& path);
  ~RegularFile();
  RegularFile(const RegularFile&) = delete;
  RegularFile& operator=(const RegularFile&) = delete;

  // The size when it was opened.
  uint64_t size() const { return size_; }
  // Reads len bytes at offset `at`, retrying short reads. Errc::io when it cannot, or when the
  // file ends first ("file shrank while being read").
  void read(std::byte* dst, size_t len, uint64_t at) const;

 private:
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

// The whole file as text. Errc::io as RegularFile; Errc::out_of_memory when it is larger than
// max_bytes ("<path>: N bytes, more than the M this reader accepts").
std::string read_regular_file(const std::string& path, uint64_t max_bytes);

}  // namespace dener::core
