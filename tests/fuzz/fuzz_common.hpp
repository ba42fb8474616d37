// Helpers shared by the libFuzzer targets: a reader that turns the fuzz bytes into values, a
// per-process scratch directory for the files the targets write, and the finding check.
#pragma once

#include <dener/dener.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace dener_fuzz {

// A finding: print what broke and abort, so libFuzzer saves the input as a crash.
[[noreturn]] inline void finding(const char* what, const char* detail = "") {
  std::fprintf(stderr, "FUZZ FINDING: %s %s\n", what, detail);
  std::fflush(stderr);
  std::abort();
}

inline void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "(value %g)", v);
    finding(what, buf);
  }
}

// Consumes the fuzz bytes from the front; past the end every value is 0.
class Input {
 public:
  Input(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  size_t left() const { return n_; }
  const uint8_t* data() const { return p_; }

  template <class T>
  T raw() {
    T v{};
    const size_t k = n_ < sizeof v ? n_ : sizeof v;
    std::memcpy(&v, p_, k);
    p_ += k;
    n_ -= k;
    return v;
  }
  uint8_t byte() { return raw<uint8_t>(); }
  bool flag() { return (byte() & 1) != 0; }
  // Any double, bit pattern straight from the input (NaN, Inf, denormals, huge).
  double any_double() { return raw<double>(); }
  // Mostly tame doubles, sometimes anything: keeps the run going deep as well as wide.
  double mixed_double(double scale) {
    const uint8_t sel = byte();
    if (sel < 192) return scale * (static_cast<double>(raw<int16_t>()) / 16384.0);
    return any_double();
  }
  // Finite doubles only: mostly tame, sometimes +-2^k up to 2^1023, sometimes denormal.
  double finite_double(double scale) {
    const uint8_t sel = byte();
    if (sel < 224) return scale * (static_cast<double>(raw<int16_t>()) / 16384.0);
    const double sign = (sel & 1) ? -1.0 : 1.0;
    if (sel < 244) return sign * std::ldexp(1.0, int_in(0, 1023));
    return sign * std::ldexp(1.0, int_in(-1074, -1000));
  }
  // The edges of the double range, either sign: the largest, powers of two near it, the
  // smallest normal and denormal, zero, Inf and NaN.
  double extreme_double() {
    const uint8_t sel = byte();
    const double sign = (sel & 1) ? -1.0 : 1.0;
    switch ((sel >> 1) % 8) {
      case 0: return sign * 1.7976931348623157e308;
      case 1: return sign * std::ldexp(1.0, int_in(960, 1023));
      case 2: return sign * 1e154;  // squares to about DBL_MAX
      case 3: return sign * 2.2250738585072014e-308;
      case 4: return sign * 4.9406564584124654e-324;
      case 5: return sign * 0.0;
      case 6: return sign * HUGE_VAL;
      default: return std::nan("");
    }
  }
  int32_t int_in(int32_t lo, int32_t hi) {  // [lo, hi]
    const uint32_t span = static_cast<uint32_t>(hi - lo) + 1u;
    return lo + static_cast<int32_t>(raw<uint32_t>() % (span == 0 ? 1u : span));
  }
  std::string_view rest() {
    std::string_view s(reinterpret_cast<const char*>(p_), n_);
    p_ += n_;
    n_ = 0;
    return s;
  }

 private:
  const uint8_t* p_;
  size_t n_;
};

// This process's scratch directory (made once, under $TMPDIR or /tmp; libFuzzer's -fork /
// -jobs children get their own).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                              ("dener_fuzz_" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_file(const std::string& name, const void* data, size_t size) {
  const std::filesystem::path p = scratch_dir() / name;
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  f.close();
  if (!f) finding("could not write the scratch file", p.c_str());
  return p.string();
}

// A setup call that must succeed (not the fuzzed surface): abort with the library's message.
inline void must(dener_status s, const char* what) {
  if (s != DENER_OK) {
    std::fprintf(stderr, "fuzz setup failed: %s: %s\n", what, dener_last_error());
    std::abort();
  }
}

// The tests' tiny world and trainer (tests/capi/tiny_configs.h): 2 pursuers, 1 evader,
// 1 obstacle, 10-step episodes, hidden 16.
inline dener_world_config tiny_world() {
  dener_world_config c{};
  must(dener_world_config_default(&c, sizeof c), "dener_world_config_default");
  c.n_pursuers = 2;
  c.n_evaders = 1;
  c.n_obstacles = 1;
  c.episode_length = 10;
  c.seed = 5;
  return c;
}

inline dener_trainer_config tiny_trainer() {
  dener_trainer_config c{};
  must(dener_trainer_config_default(&c, sizeof c), "dener_trainer_config_default");
  c.hidden = 16;
  c.batch_size = 32;
  c.learning_starts = 40;
  c.replay_capacity = 1000;
  c.update_every = 10;
  c.n_threads = 1;
  c.seed = 9;
  return c;
}

// A tiny policy file (untrained actors of tiny_world), written once per process.
inline const std::string& tiny_policy_path() {
  static const std::string path = [] {
    const dener_world_config w = tiny_world();
    const dener_trainer_config t = tiny_trainer();
    dener_trainer* tr = nullptr;
    must(dener_trainer_create(&w, &t, &tr), "dener_trainer_create");
    const std::string p = (scratch_dir() / "tiny_policy.safetensors").string();
    must(dener_trainer_export_policy(tr, p.c_str()), "dener_trainer_export_policy");
    dener_trainer_destroy(tr);
    return p;
  }();
  return path;
}

}  // namespace dener_fuzz
