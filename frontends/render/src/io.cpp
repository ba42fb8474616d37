// Output: caller buffers, PNG files written whole, videos through cv::VideoWriter.
#include <atomic>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "internal.hpp"

namespace dener::render {
namespace {

std::atomic<unsigned> g_temp_counter{0};

std::string errno_text(int e) {
  char buf[256];
  // The GNU strerror_r returns a pointer that may or may not be buf.
#if defined(__GLIBC__) && defined(_GNU_SOURCE)
  return strerror_r(e, buf, sizeof buf);
#else
  if (strerror_r(e, buf, sizeof buf) != 0) return "error " + std::to_string(e);
  return buf;
#endif
}

void write_all(const std::string& path, const std::vector<uchar>& bytes) {
  // A temporary file in the same directory, then rename: the file appears whole or not at all.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_temp_counter++);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    const int e = errno;
    fail(DENER_ERR_IO, "cannot write '" + path + "': " + errno_text(e));
  }
  const size_t n = bytes.empty() ? 0 : std::fwrite(bytes.data(), 1, bytes.size(), f);
  int e = n == bytes.size() ? 0 : errno;
  if (std::fclose(f) != 0 && e == 0) e = errno ? errno : EIO;
  if (e == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) e = errno ? errno : EIO;
  if (e != 0) {
    std::remove(tmp.c_str());
    fail(DENER_ERR_IO, "cannot write '" + path + "': " + errno_text(e));
  }
}

std::string lower(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A frame as the writers want it: BGR, even width and height (padded with the background).
cv::Mat video_frame(const cv::Mat& rgb, const cv::Scalar& bg_rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  const int pad_r = rgb.cols % 2, pad_b = rgb.rows % 2;
  if (pad_r || pad_b)
    cv::copyMakeBorder(bgr, bgr, 0, pad_b, 0, pad_r, cv::BORDER_CONSTANT, cv::Scalar(bg_rgb[2], bg_rgb[1], bg_rgb[0]));
  return bgr;
}

bool open_writer(cv::VideoWriter& w, const std::string& path, int32_t format, double fps, cv::Size size) {
  if (format == DENER_VIDEO_MP4)
    return w.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, size, true) && w.isOpened();
  return w.open(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size, true) &&
         w.isOpened();
}

// Can `path` be created or written? (An IO error with the system's reason if not.)
bool touch(const std::string& path) {
  std::error_code ec;
  const bool existed = std::filesystem::exists(path, ec);
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (!f) {
    const int e = errno;
    fail(DENER_ERR_IO, "cannot write '" + path + "': " + errno_text(e));
  }
  std::fclose(f);
  return existed;
}

void remove_if_empty(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0 && !ec)
    std::filesystem::remove(path, ec);
}

}  // namespace

void copy_rgb(const cv::Mat& rgb, uint8_t* out, size_t n_bytes, const char* name) {
  require_not_null(out, name);
  const size_t need = static_cast<size_t>(rgb.cols) * static_cast<size_t>(rgb.rows) * 3;
  if (n_bytes < need)
    fail(DENER_ERR_BUFFER_TOO_SMALL, std::string(name) + " holds " + std::to_string(n_bytes) + " bytes, needs " +
                                         std::to_string(need) + " (width * height * 3)");
  const size_t row = static_cast<size_t>(rgb.cols) * 3;
  for (int v = 0; v < rgb.rows; ++v) std::memcpy(out + row * static_cast<size_t>(v), rgb.ptr<uint8_t>(v), row);
}

void write_png(const cv::Mat& rgb, const char* path) {
  require_not_null(path, "path");
  if (!*path) fail(DENER_ERR_INVALID_ARGUMENT, "path is empty");
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> bytes;
  // Fixed encoder parameters, so the bytes depend only on the pixels.
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 6, cv::IMWRITE_PNG_STRATEGY,
                                   cv::IMWRITE_PNG_STRATEGY_DEFAULT};
  if (!cv::imencode(".png", bgr, bytes, params)) fail(DENER_ERR_INTERNAL, "OpenCV could not encode the PNG");
  write_all(path, bytes);
}

bool mp4_supported() {
  static std::once_flag once;
  static bool supported = false;
  std::call_once(once, [] {
    try {
      std::error_code ec;
      const std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
      if (ec) return;
      const std::string probe =
          (dir / ("dener_render_probe_" + std::to_string(::getpid()) + ".mp4")).string();
      {
        cv::VideoWriter w;
        if (open_writer(w, probe, DENER_VIDEO_MP4, 10.0, cv::Size(64, 64))) {
          const cv::Mat frame(64, 64, CV_8UC3, cv::Scalar(255, 255, 255));
          w.write(frame);
          w.release();
          supported = std::filesystem::file_size(probe, ec) > 0 && !ec;
        }
      }
      std::filesystem::remove(probe, ec);
    } catch (...) {
      supported = false;
    }
  });
  return supported;
}

int32_t write_video(const Options& opts, const SceneConfig& cfg, const std::vector<Frame>& frames, const char* path,
                    double fps) {
  require_not_null(path, "path");
  if (!std::isfinite(fps) || fps <= 0 || fps > 1000)
    fail(DENER_ERR_INVALID_ARGUMENT, "fps = " + std::to_string(fps) + " must be finite, > 0 and <= 1000");
  std::string target = path;
  const std::string ext = lower(target);
  int32_t format = 0;
  if (ends_with(ext, ".avi"))
    format = DENER_VIDEO_AVI_MJPG;
  else if (ends_with(ext, ".mp4"))
    format = DENER_VIDEO_MP4;
  else
    fail(DENER_ERR_INVALID_ARGUMENT, "path '" + target + "' must end in .mp4 or .avi");
  if (frames.empty()) fail(DENER_ERR_STATE, "the recorder holds no frames; capture some first");

  const cv::Scalar bg(opts.c.background_rgb[0], opts.c.background_rgb[1], opts.c.background_rgb[2]);
  const cv::Mat first = video_frame(draw_snapshot(opts, cfg, frames.front()), bg);
  const cv::Size size = first.size();

  cv::VideoWriter writer;
  bool existed = touch(target);
  if (format == DENER_VIDEO_MP4 && !open_writer(writer, target, DENER_VIDEO_MP4, fps, size)) {
    // No FFmpeg (or no MPEG-4 encoder): Motion-JPEG AVI next to it instead.
    if (!existed) remove_if_empty(target);
    target.replace(target.size() - 4, 4, ".avi");
    format = DENER_VIDEO_AVI_MJPG;
    existed = touch(target);
  }
  if (format == DENER_VIDEO_AVI_MJPG && !writer.isOpened() &&
      !open_writer(writer, target, DENER_VIDEO_AVI_MJPG, fps, size)) {
    if (!existed) remove_if_empty(target);
    fail(DENER_ERR_IO, "OpenCV could not open a Motion-JPEG AVI writer for '" + target + "'");
  }
  try {
    writer.write(first);
    for (size_t k = 1; k < frames.size(); ++k) writer.write(video_frame(draw_snapshot(opts, cfg, frames[k]), bg));
    writer.release();
  } catch (...) {
    writer.release();
    std::error_code ec;
    std::filesystem::remove(target, ec);
    throw;
  }
  std::error_code ec;
  if (std::filesystem::file_size(target, ec) == 0 || ec) {
    std::filesystem::remove(target, ec);
    fail(DENER_ERR_IO, "the video writer produced no data at '" + target + "'");
  }
  return format;
}

}  // namespace dener::render
