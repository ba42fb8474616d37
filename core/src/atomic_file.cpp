#include "dener/core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string_view>

#include "dener/core/error.hpp"

namespace dener::core {
namespace {

[[noreturn]] void io_fail(const std::string& path, const std::string& what, int err) {
  std::string msg = path + ": " + what;
  if (err != 0) msg += ": " + std::string(std::strerror(err));
  fail(Errc::io, msg);
}

// Owns the temporary file until it is renamed: closes the stream and removes the file on every
// exit path that did not commit.
class TempFile {
 public:
  TempFile(std::string path, std::FILE* f) : path_(std::move(path)), f_(f) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (f_ != nullptr) std::fclose(f_);
    if (!committed_) ::unlink(path_.c_str());
  }
  std::FILE* file() const { return f_; }
  // Closes the stream; returns fclose's result (the stream is gone either way).
  int close() {
    std::FILE* f = f_;
    f_ = nullptr;
    return std::fclose(f);
  }
  void committed() { committed_ = true; }

 private:
  std::string path_;
  std::FILE* f_;
  bool committed_ = false;
};

std::string directory_of(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  return dir.empty() ? std::string(".") : dir;
}

// The pid of a name `<name>.tmp.<pid>.<n>` as write_file_atomic makes them, or 0 for any other.
pid_t temp_file_pid(const std::string& name) {
  const auto digits = [](std::string_view s) {
    return !s.empty() && s.size() <= 18 && s.find_first_not_of("0123456789") == std::string_view::npos;
  };
  const size_t dot_n = name.rfind('.');
  if (dot_n == std::string::npos || dot_n == 0 || !digits(std::string_view(name).substr(dot_n + 1))) return 0;
  const size_t dot_pid = name.rfind('.', dot_n - 1);
  if (dot_pid == std::string::npos) return 0;
  const std::string_view pid = std::string_view(name).substr(dot_pid + 1, dot_n - dot_pid - 1);
  if (!digits(pid) || dot_pid < 4 || std::string_view(name).substr(dot_pid - 4, 4) != ".tmp") return 0;
  const long long v = std::stoll(std::string(pid));
  return v > 0 && v <= std::numeric_limits<pid_t>::max() ? static_cast<pid_t>(v) : 0;
}

bool process_alive(pid_t pid) { return pid == ::getpid() || ::kill(pid, 0) == 0 || errno == EPERM; }

}  // namespace

size_t remove_stale_temp_files(const std::string& dir) {
  size_t removed = 0;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const pid_t pid = temp_file_pid(it->path().filename().string());
    std::error_code type_ec;
    if (pid == 0 || !it->is_regular_file(type_ec) || process_alive(pid)) continue;
    if (::unlink(it->path().c_str()) == 0) ++removed;
  }
  return removed;
}

void write_file_atomic(const std::string& path, const std::function<void(std::FILE*)>& write) {
  if (path.empty()) invalid("write_file_atomic: empty path");
  static std::atomic<uint64_t> sequence{0};
  const std::string tmp = path + ".tmp." + std::to_string(static_cast<long long>(::getpid())) +
                          "." + std::to_string(sequence.fetch_add(1));

  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) io_fail(path, "cannot create temporary file '" + tmp + "'", errno);
  std::FILE* f = ::fdopen(fd, "wb");
  if (f == nullptr) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    io_fail(path, "cannot open temporary file '" + tmp + "'", err);
  }
  TempFile guard(tmp, f);

  errno = 0;
  write(f);  // an exception leaves through the guard, which removes the temporary file
  const int write_errno = errno;
  if (std::ferror(f)) io_fail(path, "cannot write temporary file '" + tmp + "'", write_errno);
  if (std::fflush(f) != 0) io_fail(path, "cannot write temporary file '" + tmp + "'", errno);
  if (::fsync(::fileno(f)) != 0) io_fail(path, "cannot fsync temporary file '" + tmp + "'", errno);
  if (guard.close() != 0) io_fail(path, "cannot close temporary file '" + tmp + "'", errno);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    io_fail(path, "cannot rename temporary file '" + tmp + "' over it", errno);
  }
  guard.committed();

  // Make the rename itself durable.
  const std::string dir = directory_of(path);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) io_fail(path, "written, but cannot open directory '" + dir + "' to fsync it", errno);
  const int rc = ::fsync(dfd);
  const int err = errno;
  ::close(dfd);
  if (rc != 0 && err != EINVAL && err != ENOTSUP) {
    io_fail(path, "written, but cannot fsync directory '" + dir + "'", err);
  }
}

void write_file_atomic(const std::string& path, std::span<const std::byte> bytes) {
  write_file_atomic(path, [&](std::FILE* f) {
    // A short write sets the stream's error flag, which fails the commit.
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) return;
  });
}

void write_file_atomic(const std::string& path, std::string_view text) {
  write_file_atomic(path, std::as_bytes(std::span<const char>(text.data(), text.size())));
}

}  // namespace dener::core
