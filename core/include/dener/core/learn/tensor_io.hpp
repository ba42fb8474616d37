// Named tensors going into, and coming out of, a checkpoint or a policy file, so that a learner
// can save and restore its state without knowing about files: checkpoint.cpp owns the path, the
// format and the metadata and hands a learner a TensorWriter to fill or a TensorReader to read.
//
// Names and layouts are the file format: a learner must keep the names it writes stable, as
// files written by older versions have to keep loading. MLP weights are stored row-major,
// [out, in], like torch.nn.Linear.weight (checkpoint.hpp), biases as [out].
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "dener/core/learn/mlp.hpp"
#include "dener/core/learn/safetensors.hpp"

namespace dener::core::learn {

using TensorShape = std::vector<int64_t>;

// Collects tensors in memory; the caller then writes them all at once (save_safetensors of
// views()), so the order of the add calls does not matter: the file is laid out by dtype and name.
class TensorWriter {
 public:
  // A tensor the writer keeps a copy of.
  template <class T>
    requires is_tensor_element_v<T>
  void add(std::string name, TensorShape shape, std::vector<T> data) {
    const std::vector<T>& kept = kept_of<T>().emplace_back(std::move(data));
    views_.push_back(tensor_view(std::move(name), std::move(shape), std::span<const T>(kept)));
  }
  // A tensor read in place (no copy of a large buffer): data must outlive the writer's use.
  template <class T>
    requires is_tensor_element_v<T>
  void add_view(std::string name, TensorShape shape, std::span<const T> data) {
    views_.push_back(tensor_view(std::move(name), std::move(shape), data));
  }
  // "<prefix>.w<l>" (F32 [out, in], row-major) and "<prefix>.b<l>" (F32 [out]) for every layer.
  void add_mlp(const std::string& prefix, const MlpParams& p);

  const std::vector<TensorView>& views() const { return views_; }

 private:
  template <class T>
  std::deque<std::vector<T>>& kept_of() {
    if constexpr (std::is_same_v<T, float>) return f32_;
    else if constexpr (std::is_same_v<T, double>) return f64_;
    else if constexpr (std::is_same_v<T, int32_t>) return i32_;
    else if constexpr (std::is_same_v<T, int64_t>) return i64_;
    else if constexpr (std::is_same_v<T, uint8_t>) return u8_;
    else return u64_;
  }
  std::vector<TensorView> views_;
  // Deques: adding never moves the vectors the views already point into.
  std::deque<std::vector<float>> f32_;
  std::deque<std::vector<double>> f64_;
  std::deque<std::vector<int32_t>> i32_;
  std::deque<std::vector<int64_t>> i64_;
  std::deque<std::vector<uint8_t>> u8_;
  std::deque<std::vector<uint64_t>> u64_;
};

// Reads tensors of a loaded file, checking dtype and exact shape; every problem is an
// Error(Errc::format) naming the file and the tensor (SafetensorsFile's messages).
class TensorReader {
 public:
  explicit TensorReader(const SafetensorsFile& file) : file_(file) {}

  // The file's name, for a learner's own messages.
  const std::string& source() const { return file_.source(); }
  bool has(const std::string& name) const { return file_.has(name); }

  template <class T>
    requires is_tensor_element_v<T>
  std::vector<T> read(const std::string& name, const TensorShape& shape) const {
    return file_.read<T>(name, shape);
  }
  template <class T>
    requires is_tensor_element_v<T>
  void read_into(const std::string& name, const TensorShape& shape, std::span<T> dst) const {
    file_.read_into<T>(name, shape, dst);
  }
  // Into an MLP whose layer shapes are already set (they are the expected shapes).
  void read_mlp(const std::string& prefix, MlpParams& p) const;

 private:
  const SafetensorsFile& file_;
};

}  // namespace dener::core::learn
