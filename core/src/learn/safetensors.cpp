#include "dener/core/learn/safetensors.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "../regular_file.hpp"
#include "dener/core/atomic_file.hpp"
#include "dener/core/error.hpp"

namespace dener::core::learn {
namespace {

constexpr std::string_view kMetadataKey = "__metadata__";

// The reference implementation's dtype order (its enum order): files lay tensors out by
// descending rank, so larger elements come first and every tensor stays aligned.
int dtype_rank(Dtype d) {
  switch (d) {
    case Dtype::U8: return 1;
    case Dtype::I32: return 9;
    case Dtype::F32: return 11;
    case Dtype::F64: return 12;
    case Dtype::I64: return 13;
    case Dtype::U64: return 14;
  }
  return 0;
}

std::optional<Dtype> parse_dtype(std::string_view s) {
  for (Dtype d : {Dtype::U8, Dtype::I32, Dtype::I64, Dtype::U64, Dtype::F32, Dtype::F64}) {
    if (s == dtype_name(d)) return d;
  }
  return std::nullopt;
}

// Length of the valid UTF-8 sequence at s[i], or 0 if there is none.
size_t utf8_sequence(std::string_view s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  size_t len = 0;
  unsigned char lo = 0x80, hi = 0xbf;  // the range of the second byte
  if (c >= 0xc2 && c <= 0xdf) len = 2;
  else if (c == 0xe0) len = 3, lo = 0xa0;
  else if (c >= 0xe1 && c <= 0xef) len = 3, hi = (c == 0xed ? 0x9f : 0xbf);
  else if (c == 0xf0) len = 4, lo = 0x90;
  else if (c >= 0xf1 && c <= 0xf4) len = 4, hi = (c == 0xf4 ? 0x8f : 0xbf);
  else return 0;
  if (i + len > s.size() || b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (size_t k = 2; k < len; ++k) {
    if (b(i + k) < 0x80 || b(i + k) > 0xbf) return 0;
  }
  return len;
}

// Text from an untrusted file made safe for a message: control characters and bytes that are
// not valid UTF-8 become \xNN, and anything beyond max bytes becomes "...".
std::string printable(std::string_view s, size_t max) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  size_t i = 0;
  while (i < s.size() && i < max) {
    const size_t len = utf8_sequence(s, i);
    const auto c = static_cast<unsigned char>(s[i]);
    if (len == 0 || c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
      i += 1;
    } else {
      out.append(s.substr(i, len));
      i += len;
    }
  }
  if (i < s.size()) out += "...";
  return out;
}

// A name as it appears in messages: quoted, escaped, long names shortened.
std::string quote_name(std::string_view s) { return "'" + printable(s, 200) + "'"; }

std::string offsets_string(uint64_t begin, uint64_t end) {
  return "[" + std::to_string(begin) + ", " + std::to_string(end) + "]";
}

[[noreturn]] void format_error(const std::string& source, const std::string& what) {
  fail(Errc::format, source + ": " + what);
}

// ------------------------------------------------------------------------------------------
// Header parsing: a SAX handler that accepts exactly the safetensors schema, so memory stays
// proportional to what is kept and every problem gets a message naming its place.

struct ParsedTensor {
  std::optional<Dtype> dtype;
  bool has_shape = false;
  std::vector<int64_t> shape;
  std::vector<uint64_t> offsets;
  bool has_offsets = false;
};

class HeaderParser final : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::map<std::string, std::string> metadata;
  std::map<std::string, TensorInfo> tensors;
  std::string error;

  bool null() override {
    if (state_ == State::top_value && key_ == kMetadataKey) {  // "__metadata__": null, i.e. none
      state_ = State::top;
      return true;
    }
    return scalar("null");
  }
  bool boolean(bool) override { return scalar("a boolean"); }
  bool number_integer(number_integer_t v) override {  // negative integers (and "-0")
    if (v >= 0) return number_unsigned(static_cast<number_unsigned_t>(v));
    if (state_ == State::shape) {
      return bad(tensor_ctx() + "shape has a negative dimension " + std::to_string(v));
    }
    if (state_ == State::offsets) {
      return bad(tensor_ctx() + "data_offsets has a negative entry " + std::to_string(v));
    }
    return scalar("the integer " + std::to_string(v));
  }
  bool number_unsigned(number_unsigned_t v) override {
    if (state_ == State::shape) {
      if (v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
        return bad(tensor_ctx() + "shape dimension " + std::to_string(v) + " is too large");
      }
      cur_.shape.push_back(static_cast<int64_t>(v));
      return true;
    }
    if (state_ == State::offsets) {
      if (cur_.offsets.size() == 2) return bad(tensor_ctx() + "data_offsets has more than 2 entries");
      cur_.offsets.push_back(v);
      return true;
    }
    return scalar("the integer " + std::to_string(v));
  }
  bool number_float(number_float_t, const string_t& text) override {
    return scalar("the number " + text);
  }
  bool binary(binary_t&) override { return scalar("binary data"); }
  bool string(string_t& s) override {
    if (state_ == State::dtype) {
      cur_.dtype = parse_dtype(s);
      if (!cur_.dtype) {
        return bad(tensor_ctx() + "unsupported dtype " + quote_name(s) +
                   " (supported: F32, F64, I32, I64, U8, U64)");
      }
      state_ = State::tensor;
      return true;
    }
    if (state_ == State::meta_value) {
      metadata.emplace(std::move(key_), std::move(s));
      state_ = State::meta;
      return true;
    }
    return scalar("a string");
  }

  bool start_object(std::size_t) override {
    switch (state_) {
      case State::start: state_ = State::top; return true;
      case State::top_value:
        if (key_ == kMetadataKey) {
          state_ = State::meta;
        } else {
          cur_ = ParsedTensor{};
          state_ = State::tensor;
        }
        return true;
      case State::skip: ++skip_depth_; return true;
      default: return unexpected("an object");
    }
  }
  bool key(string_t& k) override {
    switch (state_) {
      case State::top:
        if (k == kMetadataKey) {
          if (seen_metadata_) return bad("duplicate key \"__metadata__\" in the header");
          seen_metadata_ = true;
        } else if (tensors.count(k) != 0) {
          return bad("duplicate tensor " + quote_name(k) + " in the header");
        }
        key_ = std::move(k);
        state_ = State::top_value;
        return true;
      case State::meta:
        if (metadata.count(k) != 0) return bad("__metadata__ has a duplicate key " + quote_name(k));
        key_ = std::move(k);
        state_ = State::meta_value;
        return true;
      case State::tensor:
        if (k == "dtype") {
          if (cur_.dtype) return bad(tensor_ctx() + "duplicate field \"dtype\"");
          state_ = State::dtype;
        } else if (k == "shape") {
          if (cur_.has_shape) return bad(tensor_ctx() + "duplicate field \"shape\"");
          state_ = State::shape_start;
        } else if (k == "data_offsets") {
          if (cur_.has_offsets) return bad(tensor_ctx() + "duplicate field \"data_offsets\"");
          state_ = State::offsets_start;
        } else {
          // Unknown fields are ignored, as the reference implementation does.
          state_ = State::skip;
          skip_depth_ = 0;
        }
        return true;
      case State::skip: return true;
      default: return bad("internal error: unexpected key");
    }
  }
  bool end_object() override {
    switch (state_) {
      case State::top: state_ = State::done; return true;
      case State::meta: state_ = State::top; return true;
      case State::tensor: return finish_tensor();
      case State::skip: return end_nested();
      default: return bad("internal error: unexpected end of object");
    }
  }
  bool start_array(std::size_t) override {
    switch (state_) {
      case State::shape_start: cur_.has_shape = true; state_ = State::shape; return true;
      case State::offsets_start: cur_.has_offsets = true; state_ = State::offsets; return true;
      case State::skip: ++skip_depth_; return true;
      default: return unexpected("an array");
    }
  }
  bool end_array() override {
    switch (state_) {
      case State::shape: state_ = State::tensor; return true;
      case State::offsets:
        if (cur_.offsets.size() != 2) {
          return bad(tensor_ctx() + "data_offsets has " + std::to_string(cur_.offsets.size()) +
                     " entries, expected 2 ([begin, end])");
        }
        state_ = State::tensor;
        return true;
      case State::skip: return end_nested();
      default: return bad("internal error: unexpected end of array");
    }
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& ex) override {
    // nlohmann's text starts with "[json.exception.parse_error.101] "; keep the useful part.
    std::string what = ex.what();
    if (const size_t p = what.find("] "); what.rfind("[json.exception", 0) == 0 && p != std::string::npos) {
      what = what.substr(p + 2);
    }
    return bad("header is not valid JSON: " + printable(what, 500));
  }

  bool done() const { return state_ == State::done; }

 private:
  enum class State {
    start,          // before the top-level value
    top,            // in the top-level object, expecting a key
    top_value,      // expecting the value of key_ (a tensor entry or __metadata__)
    meta,           // in __metadata__, expecting a key
    meta_value,     // expecting the string value of __metadata__[key_]
    tensor,         // in the entry of tensor key_, expecting a field
    dtype,          // expecting the dtype string
    shape_start,    // expecting the shape array
    shape,          // in the shape array
    offsets_start,  // expecting the data_offsets array
    offsets,        // in the data_offsets array
    skip,           // skipping the value of an unknown tensor field
    done,
  };

  bool bad(std::string message) {
    error = std::move(message);
    return false;
  }
  std::string tensor_ctx() const { return "tensor " + quote_name(key_) + ": "; }

  // A scalar value arrived.
  bool scalar(const std::string& what) {
    if (state_ == State::skip) {
      if (skip_depth_ == 0) state_ = State::tensor;
      return true;
    }
    return unexpected(what);
  }
  bool end_nested() {
    if (--skip_depth_ == 0) state_ = State::tensor;
    return true;
  }
  // A value of the wrong kind for the current state.
  bool unexpected(const std::string& what) {
    switch (state_) {
      case State::start: return bad("header is not a JSON object (it is " + what + ")");
      case State::top_value:
        if (key_ == kMetadataKey) return bad("__metadata__ is not a JSON object (it is " + what + ")");
        return bad(tensor_ctx() + "entry is not a JSON object (it is " + what + ")");
      case State::meta_value:
        return bad("__metadata__ value of key " + quote_name(key_) + " is not a string (it is " + what + ")");
      case State::dtype: return bad(tensor_ctx() + "dtype is not a string (it is " + what + ")");
      case State::shape_start: return bad(tensor_ctx() + "shape is not an array (it is " + what + ")");
      case State::shape:
        return bad(tensor_ctx() + "shape entry is not a non-negative integer (it is " + what + ")");
      case State::offsets_start:
        return bad(tensor_ctx() + "data_offsets is not an array (it is " + what + ")");
      case State::offsets:
        return bad(tensor_ctx() + "data_offsets entry is not a non-negative integer (it is " + what + ")");
      default: return bad("internal error: unexpected " + what);
    }
  }
  bool finish_tensor() {
    if (!cur_.dtype) return bad(tensor_ctx() + "missing field \"dtype\"");
    if (!cur_.has_shape) return bad(tensor_ctx() + "missing field \"shape\"");
    if (!cur_.has_offsets) return bad(tensor_ctx() + "missing field \"data_offsets\"");
    TensorInfo t;
    t.dtype = *cur_.dtype;
    t.shape = std::move(cur_.shape);
    t.begin = cur_.offsets[0];
    t.end = cur_.offsets[1];
    tensors.emplace(std::move(key_), std::move(t));
    state_ = State::top;
    return true;
  }

  State state_ = State::start;
  std::string key_;
  bool seen_metadata_ = false;
  ParsedTensor cur_;
  int64_t skip_depth_ = 0;
};

// Checks the 8-byte prefix against the file size (before anything large is allocated).
uint64_t check_header_length(const std::string& source, const std::byte* prefix, uint64_t file_size) {
  if (file_size < 8) {
    format_error(source, "file is " + std::to_string(file_size) +
                             " bytes, shorter than the 8-byte header length of a safetensors file");
  }
  uint64_t n = 0;
  std::memcpy(&n, prefix, 8);  // little-endian host (static_assert in the header)
  if (n > file_size - 8) {
    format_error(source, "header length " + std::to_string(n) + " exceeds file size " +
                             std::to_string(file_size) + " (minus the 8-byte length prefix)");
  }
  if (n > kSafetensorsMaxHeaderBytes) {
    format_error(source, "header length " + std::to_string(n) + " exceeds the limit of " +
                             std::to_string(kSafetensorsMaxHeaderBytes) + " bytes");
  }
  return n;
}

// product(shape) * size, or nullopt on overflow.
std::optional<std::pair<uint64_t, uint64_t>> numel_and_bytes(std::span<const int64_t> shape,
                                                             size_t elem_size) {
  uint64_t numel = 1;
  for (int64_t d : shape) {
    if (d < 0) return std::nullopt;
    if (__builtin_mul_overflow(numel, static_cast<uint64_t>(d), &numel)) return std::nullopt;
  }
  uint64_t bytes = 0;
  if (__builtin_mul_overflow(numel, static_cast<uint64_t>(elem_size), &bytes)) return std::nullopt;
  return std::make_pair(numel, bytes);
}

std::vector<const TensorView*> sorted_for_writing(const std::vector<TensorView>& tensors) {
  std::vector<const TensorView*> order;
  order.reserve(tensors.size());
  for (const TensorView& t : tensors) order.push_back(&t);
  std::sort(order.begin(), order.end(), [](const TensorView* a, const TensorView* b) {
    const int ra = dtype_rank(a->dtype), rb = dtype_rank(b->dtype);
    if (ra != rb) return ra > rb;
    return a->name < b->name;
  });
  return order;
}

bool valid_utf8(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    const size_t len = utf8_sequence(s, i);
    if (len == 0) return false;
    i += len;
  }
  return true;
}

}  // namespace

std::string_view dtype_name(Dtype d) noexcept {
  switch (d) {
    case Dtype::U8: return "U8";
    case Dtype::I32: return "I32";
    case Dtype::I64: return "I64";
    case Dtype::U64: return "U64";
    case Dtype::F32: return "F32";
    case Dtype::F64: return "F64";
  }
  return "?";
}

size_t dtype_size(Dtype d) noexcept {
  switch (d) {
    case Dtype::U8: return 1;
    case Dtype::I32: return 4;
    case Dtype::F32: return 4;
    case Dtype::I64: return 8;
    case Dtype::U64: return 8;
    case Dtype::F64: return 8;
  }
  return 0;
}

std::string shape_string(std::span<const int64_t> shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

// ------------------------------------------------------------------------------------------
// Writing

void save_safetensors(const std::string& path, const std::vector<TensorView>& tensors,
                      const std::map<std::string, std::string>& metadata) {
  const auto bad_arg = [&](const std::string& what) {
    fail(Errc::invalid_argument, "save_safetensors(" + path + "): " + what);
  };
  for (const TensorView& t : tensors) {
    const std::string ctx = "tensor " + quote_name(t.name) + ": ";
    if (t.name == kMetadataKey) bad_arg("the tensor name \"__metadata__\" is reserved");
    const size_t esize = dtype_size(t.dtype);
    if (esize == 0) bad_arg(ctx + "invalid dtype " + std::to_string(static_cast<int>(t.dtype)));
    for (int64_t d : t.shape) {
      if (d < 0) bad_arg(ctx + "negative dimension in shape " + shape_string(t.shape));
    }
    const auto sizes = numel_and_bytes(t.shape, esize);
    if (!sizes) bad_arg(ctx + "shape " + shape_string(t.shape) + " is too large");
    if (sizes->second != t.nbytes) {
      bad_arg(ctx + "shape " + shape_string(t.shape) + " of " + std::string(dtype_name(t.dtype)) +
              " needs " + std::to_string(sizes->second) + " bytes, the view has " +
              std::to_string(t.nbytes));
    }
    if (t.nbytes > 0 && t.data == nullptr) bad_arg(ctx + "null data");
    if (!valid_utf8(t.name)) bad_arg("tensor name " + quote_name(t.name) + " is not valid UTF-8");
  }
  for (const auto& [k, v] : metadata) {
    if (!valid_utf8(k)) bad_arg("metadata key " + quote_name(k) + " is not valid UTF-8");
    if (!valid_utf8(v)) bad_arg("metadata value of key " + quote_name(k) + " is not valid UTF-8");
  }
  {
    std::vector<std::string_view> names;
    names.reserve(tensors.size());
    for (const TensorView& t : tensors) names.push_back(t.name);
    std::sort(names.begin(), names.end());
    const auto dup = std::adjacent_find(names.begin(), names.end());
    if (dup != names.end()) bad_arg("duplicate tensor name " + quote_name(*dup));
  }

  const std::vector<const TensorView*> order = sorted_for_writing(tensors);

  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) {
    nlohmann::ordered_json meta = nlohmann::ordered_json::object();
    for (const auto& [k, v] : metadata) meta[k] = v;
    header[std::string(kMetadataKey)] = std::move(meta);
  }
  uint64_t offset = 0;
  for (const TensorView* t : order) {
    nlohmann::ordered_json entry = nlohmann::ordered_json::object();
    entry["dtype"] = std::string(dtype_name(t->dtype));
    nlohmann::ordered_json shape = nlohmann::ordered_json::array();
    for (int64_t d : t->shape) shape.push_back(d);
    entry["shape"] = std::move(shape);
    entry["data_offsets"] = nlohmann::ordered_json::array({offset, offset + t->nbytes});
    offset += t->nbytes;
    header[t->name] = std::move(entry);
  }
  std::string text;
  try {
    text = header.dump();
  } catch (const nlohmann::json::exception& e) {
    bad_arg(std::string("cannot serialize the header: ") + e.what());
  }
  text.append((8 - text.size() % 8) % 8, ' ');  // the byte buffer starts 8-byte aligned
  const uint64_t n = text.size();

  write_file_atomic(path, [&](std::FILE* f) {
    const auto put = [&](const void* p, size_t bytes) {
      if (bytes > 0 && std::fwrite(p, 1, bytes, f) != bytes) {
        const int err = errno;
        fail(Errc::io, path + ": cannot write" + (err != 0 ? ": " + std::string(std::strerror(err)) : ""));
      }
    };
    put(&n, 8);  // little-endian host
    put(text.data(), text.size());
    for (const TensorView* t : order) put(t->data, t->nbytes);
  });
}

// ------------------------------------------------------------------------------------------
// Reading

namespace {

using TensorEntry = std::pair<const std::string*, const TensorInfo*>;  // name, tensor

// The header's n bytes at hbegin into parser, or a format error naming what is wrong.
void parse_header(const std::string& source, const char* hbegin, uint64_t n, HeaderParser& parser) {
  // nlohmann's lexer takes a NUL byte for the end of the input, which would let anything after
  // it pass; a raw NUL is never valid JSON (strings must escape it).
  if (const void* nul = std::memchr(hbegin, 0, static_cast<size_t>(n)); nul != nullptr) {
    format_error(source, "header is not valid JSON: NUL byte at header offset " +
                             std::to_string(static_cast<const char*>(nul) - hbegin));
  }
  bool ok = false;
  try {
    ok = nlohmann::json::sax_parse(hbegin, hbegin + n, &parser);
  } catch (const nlohmann::json::exception& e) {
    format_error(source, std::string("header is not valid JSON: ") + e.what());
  }
  if (!ok) format_error(source, parser.error.empty() ? "header is not valid JSON" : parser.error);
  if (!parser.done()) format_error(source, "header is not a complete JSON object");
}

// Each tensor: offsets within the data_len-byte buffer, size matching dtype and shape. Sets
// every tensor's numel; returns the tensors in name order.
std::vector<TensorEntry> check_tensor_extents(const std::string& source, uint64_t data_len,
                                              std::map<std::string, TensorInfo>& tensors) {
  std::vector<TensorEntry> entries;
  entries.reserve(tensors.size());
  for (auto& [name, t] : tensors) {
    const std::string ctx = "tensor " + quote_name(name) + ": ";
    const auto sizes = numel_and_bytes(t.shape, dtype_size(t.dtype));
    if (!sizes) {
      format_error(source, ctx + "shape " + shape_string(t.shape) + " of " +
                               std::string(dtype_name(t.dtype)) + " overflows 64-bit sizes");
    }
    if (t.begin > t.end) {
      format_error(source, ctx + "data_offsets " + offsets_string(t.begin, t.end) +
                               " has begin > end");
    }
    if (t.end > data_len) {
      format_error(source, ctx + "data_offsets " + offsets_string(t.begin, t.end) +
                               " extend past the end of the " + std::to_string(data_len) +
                               "-byte data buffer (file truncated?)");
    }
    if (t.end - t.begin != sizes->second) {
      format_error(source, ctx + "data_offsets " + offsets_string(t.begin, t.end) + " hold " +
                               std::to_string(t.end - t.begin) + " bytes, but dtype " +
                               std::string(dtype_name(t.dtype)) + " and shape " +
                               shape_string(t.shape) + " need " + std::to_string(sizes->second));
    }
    t.numel = sizes->first;
    entries.emplace_back(&name, &t);
  }
  return entries;
}

// Together the tensors cover the data_len-byte buffer exactly, in some order: no overlap, no hole.
void check_coverage(const std::string& source, std::vector<TensorEntry> by_offset, uint64_t data_len) {
  std::sort(by_offset.begin(), by_offset.end(), [](const auto& a, const auto& b) {
    return std::pair(a.second->begin, a.second->end) < std::pair(b.second->begin, b.second->end);
  });
  uint64_t covered = 0;
  const TensorEntry* prev = nullptr;
  for (const auto& entry : by_offset) {
    const TensorInfo& t = *entry.second;
    if (t.begin < covered) {
      format_error(source, "tensor " + quote_name(*entry.first) + " (data_offsets " +
                               offsets_string(t.begin, t.end) + ") overlaps tensor " +
                               quote_name(*prev->first) + " (data_offsets " +
                               offsets_string(prev->second->begin, prev->second->end) + ")");
    }
    if (t.begin > covered) {
      format_error(source, "hole in the data buffer: bytes " + offsets_string(covered, t.begin) +
                               " belong to no tensor (before tensor " + quote_name(*entry.first) + ")");
    }
    covered = t.end;
    prev = &entry;
  }
  if (covered != data_len) {
    format_error(source, "hole in the data buffer: bytes " + offsets_string(covered, data_len) +
                             " at its end belong to no tensor");
  }
}

}  // namespace

SafetensorsFile parse_safetensors(std::vector<std::byte> file, std::string source) {
  try {
    const uint64_t file_size = file.size();
    const uint64_t n = check_header_length(source, file.data(), file_size);
    const uint64_t data_len = file_size - 8 - n;

    HeaderParser parser;
    parse_header(source, reinterpret_cast<const char*>(file.data()) + 8, n, parser);
    check_coverage(source, check_tensor_extents(source, data_len, parser.tensors), data_len);

    SafetensorsFile out;
    out.source_ = std::move(source);
    out.file_ = std::move(file);
    out.data_start_ = static_cast<size_t>(8 + n);
    out.metadata_ = std::move(parser.metadata);
    out.tensors_ = std::move(parser.tensors);
    return out;
  } catch (const std::bad_alloc&) {
    fail(Errc::out_of_memory, source + ": out of memory while reading the safetensors header");
  }
}

SafetensorsFile load_safetensors(const std::string& path) {
  const RegularFile f(path);  // refuses FIFOs and devices before opening them
  const uint64_t file_size = f.size();
  const auto read_fully = [&](std::byte* dst, size_t len, uint64_t at) { f.read(dst, len, at); };

  // Validate the header length before allocating the file.
  std::byte prefix[8] = {};
  if (file_size >= 8) read_fully(prefix, 8, 0);
  check_header_length(path, prefix, file_size);
  if (file_size > std::numeric_limits<size_t>::max()) fail(Errc::out_of_memory, path + ": too large");

  std::vector<std::byte> bytes;
  try {
    bytes.resize(static_cast<size_t>(file_size));
  } catch (const std::bad_alloc&) {
    fail(Errc::out_of_memory, path + ": cannot allocate " + std::to_string(file_size) + " bytes");
  } catch (const std::length_error&) {
    fail(Errc::out_of_memory, path + ": cannot allocate " + std::to_string(file_size) + " bytes");
  }
  read_fully(bytes.data(), bytes.size(), 0);
  return parse_safetensors(std::move(bytes), path);
}

// ------------------------------------------------------------------------------------------
// Accessors

const std::string& SafetensorsFile::metadata_value(const std::string& key) const {
  const auto it = metadata_.find(key);
  if (it == metadata_.end()) format_error(source_, "__metadata__ has no key " + quote_name(key));
  return it->second;
}

std::vector<std::string> SafetensorsFile::names() const {
  std::vector<std::string> out;
  out.reserve(tensors_.size());
  for (const auto& [name, t] : tensors_) out.push_back(name);
  return out;
}

const TensorInfo& SafetensorsFile::info(const std::string& name) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) format_error(source_, "no tensor " + quote_name(name));
  return it->second;
}

std::span<const std::byte> SafetensorsFile::bytes(const std::string& name) const {
  const TensorInfo& t = info(name);
  return std::span<const std::byte>(file_.data() + data_start_ + t.begin, static_cast<size_t>(t.nbytes()));
}

const TensorInfo& SafetensorsFile::check(const std::string& name, Dtype dtype,
                                         const std::vector<int64_t>& expected_shape) const {
  const TensorInfo& t = info(name);
  if (t.dtype != dtype) {
    format_error(source_, "tensor " + quote_name(name) + " has dtype " + std::string(dtype_name(t.dtype)) +
                              ", expected " + std::string(dtype_name(dtype)));
  }
  if (t.shape != expected_shape) {
    format_error(source_, "tensor " + quote_name(name) + " has shape " + shape_string(t.shape) +
                              ", expected " + shape_string(expected_shape));
  }
  return t;
}

void SafetensorsFile::read_into(const std::string& name, Dtype dtype,
                                const std::vector<int64_t>& expected_shape, void* dst,
                                size_t dst_bytes) const {
  const TensorInfo& t = check(name, dtype, expected_shape);
  if (dst_bytes != t.nbytes()) {
    fail(Errc::invalid_argument, source_ + ": tensor " + quote_name(name) + " has " +
                                     std::to_string(t.nbytes()) + " bytes, the destination " +
                                     std::to_string(dst_bytes));
  }
  if (dst_bytes == 0) return;
  if (dst == nullptr) {
    fail(Errc::null_pointer, source_ + ": read_into " + quote_name(name) + ": null destination");
  }
  std::memcpy(dst, file_.data() + data_start_ + t.begin, dst_bytes);
}

}  // namespace dener::core::learn
