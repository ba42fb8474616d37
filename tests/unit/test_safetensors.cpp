// safetensors files and atomic writes: round trips, the exact bytes of known files (ours and the
// reference implementation's test vectors), one test per rejected kind of file, random
// corruption, and the interop fixtures checked by safetensors_numpy_check.py.
#include <gtest/gtest.h>

#include "temp_dir.hpp"
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dener/core/atomic_file.hpp"
#include "dener/core/error.hpp"
#include "dener/core/learn/safetensors.hpp"

namespace {

namespace fs = std::filesystem;
using dener::core::Errc;
using dener::core::Error;
using dener::core::write_file_atomic;
using namespace dener::core::learn;

// ------------------------------------------------------------------------------------------
// Helpers

using dener::test::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void spit(const std::string& path, const std::string& bytes) {
  // A new file rather than a truncated one: ext4 flushes files replaced by truncation on close.
  std::error_code ec;
  fs::remove(path, ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::vector<std::byte> to_bytes(const std::string& s) {
  std::vector<std::byte> out(s.size());
  if (!s.empty()) std::memcpy(out.data(), s.data(), s.size());
  return out;
}

std::string le64(uint64_t n) {
  std::string s(8, '\0');
  for (int i = 0; i < 8; ++i) s[static_cast<size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xff);
  return s;
}

// A file with this header text (unpadded, as some writers do) and data_len bytes of data.
std::string make_file(const std::string& header, size_t data_len, char fill = '\0') {
  return le64(header.size()) + header + std::string(data_len, fill);
}

SafetensorsFile parse(const std::string& file) {
  return parse_safetensors(to_bytes(file), "test.safetensors");
}

// Runs f; expects an Error with this code whose message contains every needle.
template <class F>
void expect_error(int line, F&& f, Errc code, const std::vector<std::string>& needles) {
  SCOPED_TRACE("expect_error at line " + std::to_string(line));
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.code()), static_cast<int>(code)) << e.what();
    const std::string msg = e.what();
    for (const std::string& n : needles) {
      EXPECT_NE(msg.find(n), std::string::npos) << "message \"" << msg << "\" lacks \"" << n << "\"";
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "exception other than dener::core::Error: " << e.what();
  }
}
#define EXPECT_ST_ERROR(stmt, code, ...) expect_error(__LINE__, [&] { stmt; }, code, {__VA_ARGS__})
#define EXPECT_FORMAT_ERROR(file, ...) \
  EXPECT_ST_ERROR((void)parse(file), Errc::format, "test.safetensors: ", __VA_ARGS__)

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// ------------------------------------------------------------------------------------------
// The interop fixture: the same tensors and metadata are hard-coded in
// safetensors_numpy_check.py, which reads the file we write and writes one for us to read.

struct Fixture {
  std::vector<float> w = {0.5f, -1.25f, 3.0f, 0x1p-20f, -0.0f, std::numeric_limits<float>::infinity()};
  std::vector<int64_t> step = {-1234567890123};
  std::vector<uint64_t> counts = {0, 1, std::numeric_limits<uint64_t>::max()};
  std::vector<int32_t> idx = {-1, 0, std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min()};
  std::vector<uint8_t> mask = {0, 1, 127, 128, 255};
  std::vector<double> gamma = {0.95};
  std::vector<float> empty;
  std::map<std::string, std::string> metadata = {
      {"format", "dener-interop-1"},
      {"quote", "a\"b\\c\nd\t/"},
      {"unicode", "\xce\x94\xe2\x86\x92\xe2\x9c\x93 \xcf\x80"},  // "Δ→✓ π" in UTF-8
  };

  std::vector<TensorView> views() const {
    return {
        tensor_view<float>("actor.w", {2, 3}, w),
        tensor_view<int64_t>("step", {}, step),
        tensor_view<uint64_t>("counts", {3}, counts),
        tensor_view<int32_t>("idx", {2, 2}, idx),
        tensor_view<uint8_t>("mask", {5}, mask),
        tensor_view<double>("gamma", {1}, gamma),
        tensor_view<float>("empty", {0, 4}, empty),
    };
  }

  void expect_matches(const SafetensorsFile& f) const {
    EXPECT_EQ(f.metadata(), metadata);
    EXPECT_EQ(f.names(), (std::vector<std::string>{"actor.w", "counts", "empty", "gamma", "idx", "mask", "step"}));
    EXPECT_TRUE(bitwise_equal(f.f32("actor.w", {2, 3}), w));
    EXPECT_EQ(f.i64("step", {}), step);
    EXPECT_EQ(f.u64("counts", {3}), counts);
    EXPECT_EQ(f.i32("idx", {2, 2}), idx);
    EXPECT_EQ(f.u8("mask", {5}), mask);
    EXPECT_TRUE(bitwise_equal(f.f64("gamma", {1}), gamma));
    EXPECT_TRUE(f.f32("empty", {0, 4}).empty());
    EXPECT_EQ(f.info("step").numel, 1u);
    EXPECT_EQ(f.info("empty").numel, 0u);
  }
};

// ------------------------------------------------------------------------------------------
// Round trips and layout

TEST(Safetensors, RoundTripsEveryDtypeScalarAndEmptyTensors) {
  TempDir dir;
  const Fixture fx;
  const std::string path = dir.file("all.safetensors");
  save_safetensors(path, fx.views(), fx.metadata);
  const SafetensorsFile f = load_safetensors(path);
  EXPECT_EQ(f.source(), path);
  EXPECT_EQ(f.size(), 7u);
  fx.expect_matches(f);
  EXPECT_EQ(f.info("actor.w").dtype, Dtype::F32);
  EXPECT_EQ(f.info("actor.w").shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(f.info("step").shape, std::vector<int64_t>{});
  EXPECT_EQ(f.metadata_value("format"), "dener-interop-1");
  EXPECT_TRUE(f.has("mask"));
  EXPECT_FALSE(f.has("nope"));

  // read_into with a span, e.g. straight into an Eigen matrix's storage.
  std::vector<float> dst(6);
  f.read_into<float>("actor.w", {2, 3}, std::span<float>(dst));
  EXPECT_TRUE(bitwise_equal(dst, fx.w));
  EXPECT_EQ(f.bytes("mask").size(), 5u);
}

TEST(Safetensors, NanPayloadsAndLargeTensorsSurvive) {
  TempDir dir;
  std::vector<float> big(100000);
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<float>(i) * 0.25f - 7.0f;
  big[17] = std::numeric_limits<float>::quiet_NaN();
  uint32_t payload = 0x7fc01234u;
  std::memcpy(&big[18], &payload, 4);
  const std::string path = dir.file("big.safetensors");
  save_safetensors(path, {tensor_view<float>("w", {250, 400}, big)});
  const SafetensorsFile f = load_safetensors(path);
  EXPECT_TRUE(f.metadata().empty());
  EXPECT_TRUE(bitwise_equal(f.f32("w", {250, 400}), big));
}

TEST(Safetensors, LayoutIsAlignedAndOrderedLikeTheReference) {
  TempDir dir;
  const Fixture fx;
  const std::string path = dir.file("layout.safetensors");
  save_safetensors(path, fx.views(), fx.metadata);
  const std::string raw = slurp(path);
  uint64_t n = 0;
  std::memcpy(&n, raw.data(), 8);
  EXPECT_EQ(n % 8, 0u) << "the byte buffer must start 8-byte aligned";
  // Descending dtype (U64, I64, F64, F32, I32, U8), then name.
  const SafetensorsFile f = load_safetensors(path);
  const std::vector<std::pair<std::string, std::pair<uint64_t, uint64_t>>> expected = {
      {"counts", {0, 24}}, {"step", {24, 32}}, {"gamma", {32, 40}}, {"actor.w", {40, 64}},
      {"empty", {64, 64}}, {"idx", {64, 80}}, {"mask", {80, 85}}};
  for (const auto& [name, off] : expected) {
    EXPECT_EQ(f.info(name).begin, off.first) << name;
    EXPECT_EQ(f.info(name).end, off.second) << name;
    EXPECT_EQ((8 + n + f.info(name).begin) % dtype_size(f.info(name).dtype), 0u) << name;
  }
  EXPECT_EQ(raw.size(), 8 + n + 85);
  // The header is compact JSON, "__metadata__" first, padded with spaces only.
  const std::string header = raw.substr(8, n);
  EXPECT_EQ(header.rfind("{\"__metadata__\":{", 0), 0u) << header;
  const size_t close = header.find_last_of('}');
  EXPECT_EQ(header.find_first_not_of(' ', close + 1), std::string::npos);
}

TEST(Safetensors, ExactBytesOfATinyFile) {
  TempDir dir;
  const std::string path = dir.file("tiny.safetensors");
  const std::vector<float> a = {1.0f, 2.0f};
  save_safetensors(path, {tensor_view<float>("a", {2}, a)}, {{"k", "v"}});
  const std::string raw = slurp(path);

  // 79 bytes of JSON + 1 space = 80 = 0x50; then 1.0f, 2.0f little-endian.
  const std::string json = R"({"__metadata__":{"k":"v"},"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})";
  ASSERT_EQ(json.size(), 79u);
  const std::string expected = std::string("\x50\0\0\0\0\0\0\0", 8) + json + " " +
                               std::string("\x00\x00\x80\x3f\x00\x00\x00\x40", 8);
  ASSERT_EQ(expected.size(), 96u);
  EXPECT_EQ(raw, expected);

  // And semantically: the header parses to exactly this object, the data starts aligned.
  ASSERT_GE(raw.size(), 8u);
  EXPECT_EQ(raw.substr(0, 8), std::string("\x50\0\0\0\0\0\0\0", 8));
  const auto header = nlohmann::json::parse(raw.substr(8, 80));
  const auto want = nlohmann::json::parse(
      R"({"a": {"data_offsets": [0, 8], "dtype": "F32", "shape": [2]}, "__metadata__": {"k": "v"}})");
  EXPECT_EQ(header, want);
  EXPECT_EQ((8 + 80) % 8, 0);
  EXPECT_EQ(raw.substr(88), std::string("\x00\x00\x80\x3f\x00\x00\x00\x40", 8));
}

// Test vectors of the reference implementation (huggingface/safetensors, safetensors/src/
// tensor.rs: test_serialization, test_serialization_forced_alignement, test_empty).
TEST(Safetensors, MatchesTheReferenceImplementationsBytes) {
  TempDir dir;
  const std::vector<float> data = {0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f};
  const std::string data_bytes("\0\0\0\0\0\0\x80\x3f\0\0\0\x40\0\0\x40\x40\0\0\x80\x40\0\0\xa0\x40", 24);

  save_safetensors(dir.file("r1"), {tensor_view<float>("attn.0", {1, 2, 3}, data)});
  EXPECT_EQ(slurp(dir.file("r1")),
            le64(64) + R"({"attn.0":{"dtype":"F32","shape":[1,2,3],"data_offsets":[0,24]}})" + data_bytes);

  save_safetensors(dir.file("r2"), {tensor_view<float>("attn0", {1, 1, 2, 3}, data)});
  EXPECT_EQ(slurp(dir.file("r2")), le64(72) +
                                       R"({"attn0":{"dtype":"F32","shape":[1,1,2,3],"data_offsets":[0,24]}})" +
                                       std::string(7, ' ') + data_bytes);

  save_safetensors(dir.file("r3"), {});
  EXPECT_EQ(slurp(dir.file("r3")), le64(8) + "{}      ");
  save_safetensors(dir.file("r4"), {}, {{"framework", "pt"}});
  EXPECT_EQ(slurp(dir.file("r4")), le64(40) + R"({"__metadata__":{"framework":"pt"}})" + "     ");

  EXPECT_EQ(load_safetensors(dir.file("r3")).size(), 0u);
  EXPECT_EQ(load_safetensors(dir.file("r4")).metadata_value("framework"), "pt");
  EXPECT_TRUE(bitwise_equal(load_safetensors(dir.file("r2")).f32("attn0", {1, 1, 2, 3}), data));

  // The reference's documentation example: unpadded 60-byte header, 16 zero bytes of I32.
  const SafetensorsFile doc =
      parse(make_file(R"({"test":{"dtype":"I32","shape":[2,2],"data_offsets":[0,16]}})", 16));
  EXPECT_EQ(doc.i32("test", {2, 2}), (std::vector<int32_t>{0, 0, 0, 0}));
}

TEST(Safetensors, ReadsFilesOtherWritersProduce) {
  // Any tensor order in the header, metadata last, unknown fields, unaligned data, whitespace.
  const std::string header = R"(  { "b" : {"shape":[1], "dtype":"F64", "data_offsets":[1, 9], "extra": {"x": [1, {"y": null}]}},
      "a": {"data_offsets":[0,1], "dtype":"U8", "shape":[], "note": "ignored"},
      "__metadata__": {"who": "someone else"} }  )";
  std::string file = make_file(header, 0);
  file += '\x07';
  const double v = -2.5;
  file.append(reinterpret_cast<const char*>(&v), 8);
  const SafetensorsFile f = parse(file);
  EXPECT_EQ(f.u8("a", {}), std::vector<uint8_t>{7});
  EXPECT_EQ(f.f64("b", {1}), std::vector<double>{-2.5});
  EXPECT_EQ(f.metadata_value("who"), "someone else");
  // Several empty tensors at one offset, and an empty file body.
  const SafetensorsFile e = parse(make_file(
      R"({"x":{"dtype":"F32","shape":[0],"data_offsets":[0,0]},"y":{"dtype":"I64","shape":[3,0],"data_offsets":[0,0]}})", 0));
  EXPECT_TRUE(e.i64("y", {3, 0}).empty());
  EXPECT_EQ(parse(make_file("{}", 0)).size(), 0u);
  EXPECT_EQ(parse(make_file(R"({"__metadata__":{}})", 0)).metadata().size(), 0u);
  EXPECT_EQ(parse(make_file(R"({"__metadata__":null})", 0)).metadata().size(), 0u);
}

// ------------------------------------------------------------------------------------------
// Rejected files: one test per problem

TEST(SafetensorsReject, MissingFileAndDirectoryAreIoErrors) {
  TempDir dir;
  EXPECT_ST_ERROR((void)load_safetensors(dir.file("absent.safetensors")), Errc::io,
                  "absent.safetensors", "No such file");
  EXPECT_ST_ERROR((void)load_safetensors(dir.path().string()), Errc::io, "not a regular file");
}

// A FIFO, a directory or a device is refused before it is opened: opening a FIFO for reading
// blocks until a writer comes (`dener eval FIFO` hung). Should that regress, the watchdog opens
// the writing end, which releases the reader, so the test fails instead of hanging; ctest's
// TIMEOUT (unit.non_regular_files in CMakeLists.txt) backs it up.
TEST(SafetensorsReject, NonRegularFilesAreRefusedBeforeOpening) {
  TempDir dir;
  const std::string fifo = dir.file("fifo.safetensors");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  auto refused = std::async(std::launch::async, [&]() -> std::pair<Errc, std::string> {
    try {
      (void)load_safetensors(fifo);
      return {Errc::internal, "accepted"};
    } catch (const Error& e) {
      return {e.code(), e.what()};
    }
  });
  if (refused.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    ADD_FAILURE() << "load_safetensors blocked opening a FIFO";
    const int w = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (w >= 0) ::close(w);
  }
  const auto [code, message] = refused.get();
  EXPECT_EQ(code, Errc::io) << message;
  EXPECT_NE(message.find(fifo + ": not a regular file (a FIFO)"), std::string::npos) << message;
  EXPECT_ST_ERROR((void)load_safetensors(dir.path().string()), Errc::io, "not a regular file (a directory)");
  if (fs::exists("/dev/null"))
    EXPECT_ST_ERROR((void)load_safetensors("/dev/null"), Errc::io, "/dev/null: not a regular file (a character device)");
}

TEST(SafetensorsReject, TruncatedAtEveryLength) {
  TempDir dir;
  const Fixture fx;
  const std::string path = dir.file("full.safetensors");
  save_safetensors(path, fx.views(), fx.metadata);
  const std::string raw = slurp(path);
  uint64_t n = 0;
  std::memcpy(&n, raw.data(), 8);
  for (size_t len = 0; len < raw.size(); ++len) {
    SCOPED_TRACE("truncated to " + std::to_string(len) + " of " + std::to_string(raw.size()));
    const std::string cut = dir.file("cut.safetensors");
    spit(cut, raw.substr(0, len));
    std::string needle;
    if (len < 8) needle = "shorter than the 8-byte header length";
    else if (len < 8 + n) needle = "exceeds file size " + std::to_string(len);
    else if (len < raw.size()) needle = "extend past the end of the " + std::to_string(len - 8 - n) + "-byte data buffer";
    EXPECT_ST_ERROR((void)load_safetensors(cut), Errc::format, cut + ": ", needle);
  }
  EXPECT_NO_THROW((void)load_safetensors(path));
}

TEST(SafetensorsReject, HeaderLengthExceedsFileSize) {
  std::string file = make_file("{}", 4086);  // 4096 bytes
  ASSERT_EQ(file.size(), 4096u);
  file.replace(0, 8, le64(1000000000000ull));
  EXPECT_FORMAT_ERROR(file, "header length 1000000000000 exceeds file size 4096");
  file.replace(0, 8, le64(4089));
  EXPECT_FORMAT_ERROR(file, "header length 4089 exceeds file size 4096");
  file.replace(0, 8, le64(std::numeric_limits<uint64_t>::max()));
  EXPECT_FORMAT_ERROR(file, "header length 18446744073709551615 exceeds");
  // A header swallowing the data (length 4088) is not valid JSON any more.
  file.replace(0, 8, le64(4088));
  EXPECT_FORMAT_ERROR(file, "header is not valid JSON");
}

TEST(SafetensorsReject, HeaderOverTheHundredMegabyteLimit) {
  // A sparse file: rejected from its first 8 bytes, without reading 100 MB.
  TempDir dir;
  const std::string path = dir.file("huge.safetensors");
  {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0);
    const std::string prefix = le64(kSafetensorsMaxHeaderBytes + 1);
    ASSERT_EQ(::write(fd, prefix.data(), 8), 8);
    ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(kSafetensorsMaxHeaderBytes + 16)), 0);
    ::close(fd);
  }
  EXPECT_ST_ERROR((void)load_safetensors(path), Errc::format, "header length 100000001 exceeds the limit");
}

TEST(SafetensorsReject, HeaderNotJson) {
  EXPECT_FORMAT_ERROR(make_file(R"({"a":)", 0), "header is not valid JSON");
  EXPECT_FORMAT_ERROR(make_file("not json", 0), "header is not valid JSON");
  EXPECT_FORMAT_ERROR(make_file("", 0), "header is not valid JSON");
  EXPECT_FORMAT_ERROR(make_file("{}}", 0), "header is not valid JSON");
  EXPECT_FORMAT_ERROR(make_file(std::string("{}\0", 3), 0), "header is not valid JSON: NUL byte at header offset 2");
  EXPECT_FORMAT_ERROR(make_file(std::string("{}\0junk", 7), 0), "NUL byte");
  // Invalid UTF-8 inside a string, and a raw control character.
  EXPECT_FORMAT_ERROR(make_file("{\"__metadata__\":{\"k\":\"\xff\xfe\"}}", 0), "header is not valid JSON");
  EXPECT_FORMAT_ERROR(make_file("{\"__metadata__\":{\"k\":\"a\nb\"}}", 0), "header is not valid JSON");
  // Corrupting one byte of a real header.
  std::string file = make_file(R"({"a":{"dtype":"U8","shape":[1],"data_offsets":[0,1]}})", 1);
  file[8 + 5] = '#';
  EXPECT_FORMAT_ERROR(file, "header is not valid JSON");
}

TEST(SafetensorsReject, HeaderNotAnObject) {
  EXPECT_FORMAT_ERROR(make_file("[1, 2]", 0), "header is not a JSON object");
  EXPECT_FORMAT_ERROR(make_file("\"text\"", 0), "header is not a JSON object");
  EXPECT_FORMAT_ERROR(make_file("42", 0), "header is not a JSON object");
  EXPECT_FORMAT_ERROR(make_file("null", 0), "header is not a JSON object");
}

TEST(SafetensorsReject, TensorEntryMissingOrWronglyTypedFields) {
  EXPECT_FORMAT_ERROR(make_file(R"({"w":5})", 0), "tensor 'w': entry is not a JSON object");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":[1]})", 0), "tensor 'w': entry is not a JSON object");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"shape":[1],"data_offsets":[0,4]}})", 4), "tensor 'w': missing field \"dtype\"");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","data_offsets":[0,4]}})", 4), "tensor 'w': missing field \"shape\"");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1]}})", 4), "tensor 'w': missing field \"data_offsets\"");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":32,"shape":[1],"data_offsets":[0,4]}})", 4), "tensor 'w': dtype is not a string");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":"1","data_offsets":[0,4]}})", 4), "tensor 'w': shape is not an array");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1.0],"data_offsets":[0,4]}})", 4),
                      "tensor 'w': shape entry is not a non-negative integer (it is the number 1.0)");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[[1]],"data_offsets":[0,4]}})", 4), "tensor 'w': shape entry");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":{"b":0}}})", 4), "tensor 'w': data_offsets is not an array");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0]}})", 4), "tensor 'w': data_offsets has 1 entries, expected 2");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4,8]}})", 4), "tensor 'w': data_offsets has more than 2 entries");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":["0","4"]}})", 4),
                      "tensor 'w': data_offsets entry is not a non-negative integer (it is a string)");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,-4]}})", 4), "tensor 'w': data_offsets has a negative entry -4");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 4), "tensor 'w': duplicate field \"dtype\"");
}

TEST(SafetensorsReject, UnknownDtype) {
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F16","shape":[2],"data_offsets":[0,4]}})", 4),
                      "tensor 'w': unsupported dtype 'F16'");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"f32","shape":[1],"data_offsets":[0,4]}})", 4), "unsupported dtype 'f32'");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"","shape":[1],"data_offsets":[0,4]}})", 4), "unsupported dtype ''");
}

TEST(SafetensorsReject, NegativeOrOverflowingShape) {
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", 4),
                      "tensor 'w': shape has a negative dimension -1");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[2,-3],"data_offsets":[0,4]}})", 4), "negative dimension -3");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,4]}})", 4),
                      "tensor 'w': shape [4294967296, 4294967296] of F32 overflows");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"U8","shape":[18446744073709551615],"data_offsets":[0,4]}})", 4),
                      "tensor 'w': shape dimension 18446744073709551615 is too large");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"U8","shape":[1e3],"data_offsets":[0,4]}})", 4), "shape entry is not a non-negative integer");
}

TEST(SafetensorsReject, DataOffsetsOutOfOrderOrOutsideTheBuffer) {
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[4,0]}})", 4),
                      "tensor 'w': data_offsets [4, 0] has begin > end");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 4),
                      "tensor 'w': data_offsets [0, 8] extend past the end of the 4-byte data buffer");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[18446744073709551612,18446744073709551615]}})", 4),
                      "extend past the end");
}

TEST(SafetensorsReject, SizeNotMatchingDtypeAndShape) {
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", 8),
                      "tensor 'w': data_offsets [0, 8] hold 8 bytes, but dtype F32 and shape [3] need 12");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"F64","shape":[],"data_offsets":[0,4]}})", 4),
                      "dtype F64 and shape [] need 8");
  EXPECT_FORMAT_ERROR(make_file(R"({"w":{"dtype":"I64","shape":[0],"data_offsets":[0,8]}})", 8), "need 0");
}

TEST(SafetensorsReject, OverlappingTensors) {
  EXPECT_FORMAT_ERROR(make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},
                                    "b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})", 12),
                      "tensor 'b' (data_offsets [4, 12]) overlaps tensor 'a' (data_offsets [0, 8])");
  EXPECT_FORMAT_ERROR(make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},
                                    "b":{"dtype":"U8","shape":[8],"data_offsets":[0,8]}})", 8), "overlaps");
  // An empty tensor inside another one is rejected too, as the reference does.
  EXPECT_FORMAT_ERROR(make_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},
                                    "e":{"dtype":"F32","shape":[0],"data_offsets":[4,4]}})", 8), "tensor 'e'", "overlaps");
}

TEST(SafetensorsReject, HolesInTheBuffer) {
  EXPECT_FORMAT_ERROR(make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},
                                    "b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})", 12),
                      "hole in the data buffer: bytes [4, 8] belong to no tensor (before tensor 'b')");
  EXPECT_FORMAT_ERROR(make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8),
                      "bytes [0, 4] belong to no tensor");
  EXPECT_FORMAT_ERROR(make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 9),
                      "hole in the data buffer: bytes [4, 9] at its end belong to no tensor");
  EXPECT_FORMAT_ERROR(make_file("{}", 1), "bytes [0, 1] at its end");
}

TEST(SafetensorsReject, MetadataNotStrings) {
  EXPECT_FORMAT_ERROR(make_file(R"({"__metadata__":{"epoch":3}})", 0),
                      "__metadata__ value of key 'epoch' is not a string (it is the integer 3)");
  EXPECT_FORMAT_ERROR(make_file(R"({"__metadata__":{"cfg":{"a":"b"}}})", 0), "value of key 'cfg' is not a string (it is an object)");
  EXPECT_FORMAT_ERROR(make_file(R"({"__metadata__":{"x":null}})", 0), "value of key 'x' is not a string (it is null)");
  EXPECT_FORMAT_ERROR(make_file(R"({"__metadata__":["a"]})", 0), "__metadata__ is not a JSON object (it is an array)");
  EXPECT_FORMAT_ERROR(make_file(R"({"__metadata__":"a"})", 0), "__metadata__ is not a JSON object (it is a string)");
}

TEST(SafetensorsReject, DuplicateKeys) {
  EXPECT_FORMAT_ERROR(make_file(R"({"a":{"dtype":"U8","shape":[1],"data_offsets":[0,1]},
                                    "a":{"dtype":"U8","shape":[1],"data_offsets":[1,2]}})", 2), "duplicate tensor 'a'");
  EXPECT_FORMAT_ERROR(make_file(R"({"__metadata__":{"k":"1","k":"2"}})", 0), "__metadata__ has a duplicate key 'k'");
  EXPECT_FORMAT_ERROR(make_file(R"({"__metadata__":{},"__metadata__":{}})", 0), "duplicate key \"__metadata__\"");
}

TEST(SafetensorsReject, NamesInMessagesAreEscaped) {
  const std::string name(300, 'n');
  EXPECT_FORMAT_ERROR(make_file("{\"" + name + "\":5}", 0), std::string(200, 'n') + "...'");
  EXPECT_FORMAT_ERROR(make_file(R"({"a\u0001b":5})", 0), "tensor 'a\\x01b'");
  EXPECT_FORMAT_ERROR(make_file("{\"\xce\x94\":5}", 0), "tensor '\xce\x94': entry");  // valid UTF-8 kept
  // Invalid UTF-8 echoed by the JSON parser is escaped too.
  EXPECT_FORMAT_ERROR(make_file("{\"\xff\":5}", 0), "header is not valid JSON", "\\xff");
}

TEST(SafetensorsReject, RandomCorruptionNeverCrashes) {
  TempDir dir;
  const Fixture fx;
  const std::string path = dir.file("fuzz.safetensors");
  save_safetensors(path, fx.views(), fx.metadata);
  const std::string raw = slurp(path);
  std::mt19937_64 rng(12345);
  int loaded = 0, rejected = 0;
  for (int iter = 0; iter < 4000; ++iter) {
    std::string bad = raw;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) {
      const size_t at = (iter % 2 == 0) ? rng() % raw.size() : 8 + rng() % (raw.size() - 93);
      bad[at] = static_cast<char>(rng() & 0xff);
    }
    if (iter % 7 == 0) bad.resize(rng() % raw.size());
    try {
      const SafetensorsFile f = parse(bad);
      for (const std::string& name : f.names()) (void)f.bytes(name);
      ++loaded;
    } catch (const Error& e) {
      EXPECT_EQ(static_cast<int>(e.code()), static_cast<int>(Errc::format)) << e.what();
      ++rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "non-dener exception: " << e.what();
    }
  }
  EXPECT_GT(rejected, 1000);
  EXPECT_GT(loaded, 10);  // flips in the data bytes only change values
}

// ------------------------------------------------------------------------------------------
// Checks when reading a valid file

TEST(SafetensorsRead, WrongDtypeShapeOrNameAreFormatErrors) {
  const Fixture fx;
  TempDir dir;
  const std::string path = dir.file("policy.safetensors");
  save_safetensors(path, fx.views(), fx.metadata);
  const SafetensorsFile f = load_safetensors(path);
  EXPECT_ST_ERROR((void)f.f64("actor.w", {2, 3}), Errc::format, path + ": tensor 'actor.w' has dtype F32, expected F64");
  EXPECT_ST_ERROR((void)f.f32("actor.w", {3, 2}), Errc::format, path + ": tensor 'actor.w' has shape [2, 3], expected [3, 2]");
  EXPECT_ST_ERROR((void)f.f32("actor.w", {6}), Errc::format, "has shape [2, 3], expected [6]");
  EXPECT_ST_ERROR((void)f.i64("step", {1}), Errc::format, "tensor 'step' has shape [], expected [1]");
  EXPECT_ST_ERROR((void)f.u8("critic.w", {1}), Errc::format, path + ": no tensor 'critic.w'");
  EXPECT_ST_ERROR((void)f.info("critic.w"), Errc::format, "no tensor 'critic.w'");
  EXPECT_ST_ERROR((void)f.metadata_value("config"), Errc::format, "__metadata__ has no key 'config'");
  std::vector<float> small(5);
  EXPECT_ST_ERROR(f.read_into<float>("actor.w", {2, 3}, std::span<float>(small)), Errc::invalid_argument,
                  "tensor 'actor.w' has 24 bytes, the destination 20");
}

// ------------------------------------------------------------------------------------------
// Writing: bad arguments leave nothing behind

TEST(SafetensorsWrite, BadViewsAreInvalidArguments) {
  TempDir dir;
  const std::string path = dir.file("out.safetensors");
  const std::vector<float> v = {1, 2, 3, 4};
  const std::vector<double> d = {1};
  EXPECT_ST_ERROR(save_safetensors(path, {tensor_view<float>("w", {3}, v)}), Errc::invalid_argument,
                  "tensor 'w': shape [3] of F32 needs 12 bytes, the view has 16");
  EXPECT_ST_ERROR(save_safetensors(path, {tensor_view<float>("w", {-4}, v)}), Errc::invalid_argument, "negative dimension");
  EXPECT_ST_ERROR(save_safetensors(path, {tensor_view<float>("w", {4}, v), tensor_view<float>("w", {2, 2}, v)}),
                  Errc::invalid_argument, "duplicate tensor name 'w'");
  EXPECT_ST_ERROR(save_safetensors(path, {tensor_view<float>("w", {4}, v), tensor_view<double>("w", {1}, d)}),
                  Errc::invalid_argument, "duplicate tensor name 'w'");
  EXPECT_ST_ERROR(save_safetensors(path, {tensor_view<float>("__metadata__", {4}, v)}), Errc::invalid_argument, "reserved");
  EXPECT_ST_ERROR(save_safetensors(path, {TensorView{"w", Dtype::F32, {1}, nullptr, 4}}), Errc::invalid_argument, "null data");
  EXPECT_ST_ERROR(save_safetensors(path, {TensorView{"w", static_cast<Dtype>(99), {1}, v.data(), 4}}),
                  Errc::invalid_argument, "invalid dtype");
  EXPECT_ST_ERROR(save_safetensors(path, {tensor_view<float>("bad\xff", {4}, v)}), Errc::invalid_argument,
                  "tensor name 'bad\\xff' is not valid UTF-8");
  EXPECT_ST_ERROR(save_safetensors(path, {}, {{"k", "\xc3"}}), Errc::invalid_argument,
                  "metadata value of key 'k' is not valid UTF-8");
  EXPECT_ST_ERROR(save_safetensors(path, {}, {{"\xed\xa0\x80", "surrogate"}}), Errc::invalid_argument,
                  "metadata key '\\xed\\xa0\\x80' is not valid UTF-8");
  EXPECT_TRUE(dir.entries().empty());
  // Empty tensors may have null data.
  save_safetensors(path, {TensorView{"e", Dtype::F32, {0, 3}, nullptr, 0}});
  EXPECT_EQ(load_safetensors(path).info("e").shape, (std::vector<int64_t>{0, 3}));
}

TEST(SafetensorsWrite, MissingDirectoryIsIoErrorAndLeavesNothing) {
  TempDir dir;
  const std::vector<float> v = {1};
  EXPECT_ST_ERROR(save_safetensors(dir.file("no_such_dir/ckpt.safetensors"), {tensor_view<float>("w", {1}, v)}),
                  Errc::io, "no_such_dir/ckpt.safetensors", "No such file or directory");
  EXPECT_TRUE(dir.entries().empty());
}

// ------------------------------------------------------------------------------------------
// Atomic writes

TEST(AtomicFile, CreatesAndReplaces) {
  TempDir dir;
  const std::string path = dir.file("f.txt");
  write_file_atomic(path, std::string_view("one"));
  EXPECT_EQ(slurp(path), "one");
  write_file_atomic(path, [](std::FILE* f) { std::fputs("two, longer", f); });
  EXPECT_EQ(slurp(path), "two, longer");
  const std::string bin("\0\x01\x02", 3);
  write_file_atomic(path, std::as_bytes(std::span<const char>(bin.data(), bin.size())));
  EXPECT_EQ(slurp(path), bin);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"f.txt"});
  // A relative path (directory ".") works too.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  EXPECT_NO_THROW(write_file_atomic("rel.txt", std::string_view("r")));
  fs::current_path(cwd);
  EXPECT_EQ(slurp(dir.file("rel.txt")), "r");
}

// Temp files that a kill -9 mid-write left behind are removed by the next run's start; those of
// live writers (this process here) and every other name stay.
TEST(AtomicFile, StaleTempFilesOfDeadWritersAreRemoved) {
  TempDir dir;
  // INT32_MAX is beyond any pid_max (at most 2^22 on Linux): no process has it.
  const std::string dead = "2147483647", self = std::to_string(::getpid());
  const std::vector<std::string> stale = {"checkpoint.safetensors.tmp." + dead + ".0", "run.json.tmp." + dead + ".12"};
  const std::vector<std::string> kept = {"checkpoint.safetensors", "metrics.csv.tmp." + self + ".1",
                                         "notes.tmp.x.1", "a.tmp." + dead, "tmp." + dead + ".0", "b.tmp." + dead + ".0x"};
  for (const auto& n : stale) write_file_atomic(dir.file(n), std::string_view("x"));
  for (const auto& n : kept) write_file_atomic(dir.file(n), std::string_view("x"));
  fs::create_directory(dir.file("d.tmp." + dead + ".0"));  // not a regular file: kept
  EXPECT_EQ(dener::core::remove_stale_temp_files(dir.path().string()), stale.size());
  std::vector<std::string> expected = kept;
  expected.push_back("d.tmp." + dead + ".0");
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(dir.entries(), expected);
  EXPECT_EQ(dener::core::remove_stale_temp_files(dir.file("absent")), 0u) << "a missing directory is no error";
}

TEST(AtomicFile, MissingDirectoryIsIoErrorWithoutTempFiles) {
  TempDir dir;
  EXPECT_ST_ERROR(write_file_atomic(dir.file("missing/f.bin"), std::string_view("x")), Errc::io,
                  "missing/f.bin", "cannot create temporary file", "No such file or directory");
  EXPECT_TRUE(dir.entries().empty());
  EXPECT_ST_ERROR(write_file_atomic("", std::string_view("x")), Errc::invalid_argument, "empty path");
}

TEST(AtomicFile, ThrowingCallbackKeepsThePreviousFile) {
  TempDir dir;
  const std::string path = dir.file("ckpt.safetensors");
  write_file_atomic(path, std::string_view("previous"));
  const std::string chunk(100000, 'x');
  EXPECT_THROW(write_file_atomic(path,
                                 [&](std::FILE* f) {
                                   EXPECT_EQ(std::fwrite(chunk.data(), 1, chunk.size(), f), chunk.size());
                                   std::fflush(f);
                                   throw std::runtime_error("boom midway");
                                 }),
               std::runtime_error);
  EXPECT_EQ(slurp(path), "previous");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"ckpt.safetensors"});
  // A dener error from the callback comes through unchanged too.
  EXPECT_ST_ERROR(write_file_atomic(path, [](std::FILE*) { dener::core::fail(Errc::state, "stop"); }),
                  Errc::state, "stop");
  EXPECT_EQ(slurp(path), "previous");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"ckpt.safetensors"});
}

TEST(AtomicFile, StreamErrorFailsTheCommit) {
  TempDir dir;
  const std::string path = dir.file("f.bin");
  write_file_atomic(path, std::string_view("previous"));
  // Reading from the write-only stream sets its error flag, as a failed fwrite would.
  EXPECT_ST_ERROR(write_file_atomic(path,
                                    [](std::FILE* f) { (void)std::fgetc(f); }),
                  Errc::io, "cannot write temporary file");
  EXPECT_EQ(slurp(path), "previous");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"f.bin"});
}

TEST(AtomicFile, RenameFailureRemovesTheTempFile) {
  TempDir dir;
  const std::string target = dir.file("a_directory");
  fs::create_directory(target);
  spit(dir.file("a_directory/keep"), "k");
  EXPECT_ST_ERROR(write_file_atomic(target, std::string_view("x")), Errc::io, "cannot rename temporary file");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a_directory"});
  EXPECT_EQ(slurp(dir.file("a_directory/keep")), "k");
}

// ------------------------------------------------------------------------------------------
// Interop with an independent NumPy reader/writer (tests/unit/safetensors_numpy_check.py runs
// these two with the environment variables set).

TEST(SafetensorsInterop, WriteNumpyFixture) {
  const Fixture fx;
  TempDir dir;
  const char* out = std::getenv("DENER_SAFETENSORS_FIXTURE_OUT");
  const std::string path = out != nullptr ? std::string(out) : dir.file("fixture.safetensors");
  save_safetensors(path, fx.views(), fx.metadata);
  fx.expect_matches(load_safetensors(path));
}

TEST(SafetensorsInterop, ReadNumpyFixture) {
  const char* in = std::getenv("DENER_SAFETENSORS_NUMPY_FILE");
  if (in == nullptr) GTEST_SKIP() << "run by safetensors_numpy_check.py (DENER_SAFETENSORS_NUMPY_FILE)";
  const Fixture fx;
  const SafetensorsFile f = load_safetensors(in);
  fx.expect_matches(f);
  // The NumPy writer orders tensors by name only, so some are unaligned in the file.
  EXPECT_NE((f.info("step").begin) % 8, 0u);
}

}  // namespace
