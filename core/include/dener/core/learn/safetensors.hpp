// safetensors files (the format of huggingface/safetensors), for checkpoints and exported
// policies that PyTorch and NumPy users can load without dener.
//
// Layout: an 8-byte little-endian u64 N, then N bytes of UTF-8 JSON header, then the byte
// buffer. The header maps each tensor name to {"dtype", "shape", "data_offsets": [begin, end]}
// (offsets relative to the start of the byte buffer), plus an optional "__metadata__" object of
// string values. Tensors are stored C-order (row-major), little-endian.
//
// Writing follows the reference implementation byte for byte: tensors are laid out by
// descending dtype (U64, I64, F64, F32, I32, U8), then by name, so every tensor starts aligned
// to its element size; the header is compact JSON with "__metadata__" first, padded with
// spaces so that the byte buffer starts 8-byte aligned.
//
// Reading loads the whole file and validates it as strictly as the reference does (the tensors
// must cover the byte buffer exactly, without overlaps or holes) plus: duplicate keys, negative
// or overflowing shapes and non-string metadata values are rejected. Every problem is an
// Error(Errc::format) naming the file and what is wrong; a missing or unreadable file is
// Errc::io. Nothing else escapes reading (std::bad_alloc becomes Errc::out_of_memory).
//
// Eigen note: a column-major Eigen matrix of rows x cols has the bytes of a C-order array of
// shape [cols, rows]; save such a matrix as shape {cols, rows} or transpose it to row-major first
// if PyTorch users should see [rows, cols].
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dener::core::learn {

static_assert(std::endian::native == std::endian::little,
              "safetensors tensors are little-endian; dener writes and reads them as raw memory");

enum class Dtype : uint8_t { U8, I32, I64, U64, F32, F64 };

// "F32", "F64", "I32", "I64", "U8", "U64" (the file's spelling); "?" for an invalid value.
std::string_view dtype_name(Dtype d) noexcept;
// Bytes per element; 0 for an invalid value.
size_t dtype_size(Dtype d) noexcept;

template <class T>
inline constexpr bool is_tensor_element_v =
    std::is_same_v<T, float> || std::is_same_v<T, double> || std::is_same_v<T, int32_t> ||
    std::is_same_v<T, int64_t> || std::is_same_v<T, uint8_t> || std::is_same_v<T, uint64_t>;

template <class T>
  requires is_tensor_element_v<T>
constexpr Dtype dtype_of() noexcept {
  if constexpr (std::is_same_v<T, float>) return Dtype::F32;
  else if constexpr (std::is_same_v<T, double>) return Dtype::F64;
  else if constexpr (std::is_same_v<T, int32_t>) return Dtype::I32;
  else if constexpr (std::is_same_v<T, int64_t>) return Dtype::I64;
  else if constexpr (std::is_same_v<T, uint8_t>) return Dtype::U8;
  else return Dtype::U64;
}

// "[2, 3]"; "[]" for a scalar. For messages.
std::string shape_string(std::span<const int64_t> shape);

// A tensor to write: C-order data of nbytes == product(shape) * dtype_size(dtype) bytes (shape {}
// is a scalar of one element; a zero dimension makes an empty tensor, data may then be null).
struct TensorView {
  std::string name;
  Dtype dtype;
  std::vector<int64_t> shape;
  const void* data;
  size_t nbytes;
};

template <class T>
  requires is_tensor_element_v<T>
TensorView tensor_view(std::string name, std::vector<int64_t> shape, std::span<const T> data) {
  return TensorView{std::move(name), dtype_of<T>(), std::move(shape), data.data(),
                    data.size_bytes()};
}

// Writes the tensors and the metadata (empty: no "__metadata__") to `path` atomically (see
// atomic_file.hpp). Errc::invalid_argument for a bad view (size not matching dtype and shape,
// negative dimension, null data, duplicate or reserved name "__metadata__", invalid UTF-8 in a
// name or the metadata), before anything is written; Errc::io when writing fails.
void save_safetensors(const std::string& path, const std::vector<TensorView>& tensors,
                      const std::map<std::string, std::string>& metadata = {});

// Where a tensor lies in the byte buffer, as validated on load.
struct TensorInfo {
  Dtype dtype;
  std::vector<int64_t> shape;
  uint64_t begin = 0;  // data_offsets, relative to the start of the byte buffer
  uint64_t end = 0;
  uint64_t numel = 0;  // product(shape); 1 for a scalar
  uint64_t nbytes() const { return end - begin; }
};

// A whole safetensors file in memory, validated.
class SafetensorsFile {
 public:
  // The path (or label) used in messages.
  const std::string& source() const noexcept { return source_; }
  const std::map<std::string, std::string>& metadata() const noexcept { return metadata_; }
  // The value of a metadata key; Errc::format "<file>: __metadata__ has no key 'k'" if absent.
  const std::string& metadata_value(const std::string& key) const;

  size_t size() const noexcept { return tensors_.size(); }
  bool has(const std::string& name) const { return tensors_.count(name) != 0; }
  std::vector<std::string> names() const;  // sorted
  // Errc::format "<file>: no tensor 'name'" if absent (as for every accessor below).
  const TensorInfo& info(const std::string& name) const;
  // The tensor's raw little-endian bytes (not necessarily aligned for its dtype).
  std::span<const std::byte> bytes(const std::string& name) const;

  // Errc::format unless the tensor exists with this dtype and exactly this shape (the messages
  // of read_into); nothing is copied.
  const TensorInfo& check(const std::string& name, Dtype dtype,
                          const std::vector<int64_t>& expected_shape) const;

  // Copies the tensor into dst after checking that its dtype is `dtype` and its shape is exactly
  // `expected_shape`: Errc::format "<file>: tensor 'w' has shape [64, 10], expected [64, 12]"
  // (and likewise for the dtype). dst_bytes must be the tensor's size (Errc::invalid_argument).
  void read_into(const std::string& name, Dtype dtype, const std::vector<int64_t>& expected_shape,
                 void* dst, size_t dst_bytes) const;

  template <class T>
    requires is_tensor_element_v<T>
  void read_into(const std::string& name, const std::vector<int64_t>& expected_shape,
                 std::span<T> dst) const {
    read_into(name, dtype_of<T>(), expected_shape, dst.data(), dst.size_bytes());
  }

  template <class T>
    requires is_tensor_element_v<T>
  std::vector<T> read(const std::string& name, const std::vector<int64_t>& expected_shape) const {
    const TensorInfo& t = check(name, dtype_of<T>(), expected_shape);
    std::vector<T> out(static_cast<size_t>(t.numel));  // fits: validated against the file size
    read_into(name, dtype_of<T>(), expected_shape, out.data(), out.size() * sizeof(T));
    return out;
  }

  std::vector<float> f32(const std::string& name, const std::vector<int64_t>& shape) const {
    return read<float>(name, shape);
  }
  std::vector<double> f64(const std::string& name, const std::vector<int64_t>& shape) const {
    return read<double>(name, shape);
  }
  std::vector<int32_t> i32(const std::string& name, const std::vector<int64_t>& shape) const {
    return read<int32_t>(name, shape);
  }
  std::vector<int64_t> i64(const std::string& name, const std::vector<int64_t>& shape) const {
    return read<int64_t>(name, shape);
  }
  std::vector<uint8_t> u8(const std::string& name, const std::vector<int64_t>& shape) const {
    return read<uint8_t>(name, shape);
  }
  std::vector<uint64_t> u64(const std::string& name, const std::vector<int64_t>& shape) const {
    return read<uint64_t>(name, shape);
  }

 private:
  friend SafetensorsFile parse_safetensors(std::vector<std::byte> file, std::string source);
  SafetensorsFile() = default;

  std::string source_;
  std::vector<std::byte> file_;
  size_t data_start_ = 0;  // 8 + header length
  std::map<std::string, std::string> metadata_;
  std::map<std::string, TensorInfo> tensors_;
};

// Reads and validates a file. The header length is checked against the file size before the
// file is read into memory.
SafetensorsFile load_safetensors(const std::string& path);

// Validates the bytes of a whole file; `source` names it in messages.
SafetensorsFile parse_safetensors(std::vector<std::byte> file, std::string source);

// The largest header accepted (as the reference implementation: 100 MB).
inline constexpr uint64_t kSafetensorsMaxHeaderBytes = 100'000'000;

}  // namespace dener::core::learn
