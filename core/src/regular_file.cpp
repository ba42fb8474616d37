#include "regular_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "dener/core/error.hpp"

namespace dener::core {
namespace {

// What a path that is not a regular file is, for the message that refuses it.
std::string file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "an unknown file type";
}

}  // namespace

RegularFile::RegularFile(const std::string& path) : path_(path) {
  struct stat before {};
  if (::stat(path.c_str(), &before) != 0) fail(Errc::io, path + ": cannot open: " + std::strerror(errno));
  if (!S_ISREG(before.st_mode)) fail(Errc::io, path + ": not a regular file (" + file_kind(before.st_mode) + ")");
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0) fail(Errc::io, path + ": cannot open: " + std::strerror(errno));
  try {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) fail(Errc::io, path + ": cannot stat: " + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) fail(Errc::io, path + ": not a regular file (" + file_kind(st.st_mode) + ")");
    if (st.st_dev != before.st_dev || st.st_ino != before.st_ino)
      fail(Errc::io, path + ": the file was replaced while being opened");
    size_ = static_cast<uint64_t>(st.st_size);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

RegularFile::~RegularFile() { ::close(fd_); }

void RegularFile::read(std::byte* dst, size_t len, uint64_t at) const {
  size_t done = 0;
  while (done < len) {
    const ssize_t r = ::pread(fd_, dst + done, len - done, static_cast<off_t>(at + done));
    if (r < 0) {
      if (errno == EINTR) continue;
      fail(Errc::io, path_ + ": cannot read: " + std::strerror(errno));
    }
    if (r == 0) {
      fail(Errc::io, path_ + ": file shrank while being read (" + std::to_string(at + done) + " of " +
                         std::to_string(size_) + " bytes)");
    }
    done += static_cast<size_t>(r);
  }
}

std::string read_regular_file(const std::string& path, uint64_t max_bytes) {
  const RegularFile f(path);
  if (f.size() > max_bytes)
    fail(Errc::out_of_memory, path + ": " + std::to_string(f.size()) + " bytes, more than the " +
                                  std::to_string(max_bytes) + " this reader accepts");
  std::string text(static_cast<size_t>(f.size()), '\0');
  f.read(reinterpret_cast<std::byte*>(text.data()), text.size(), 0);
  return text;
}

}  // namespace dener::core
