#include "dener/core/learn/tensor_io.hpp"

#include <cmath>

#include "dener/core/error.hpp"

namespace dener::core::learn {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string layer_name(const std::string& prefix, char kind, int32_t l) {
  return prefix + "." + kind + std::to_string(l);
}

// A NaN or Inf parameter would load and then turn every action (and every gradient step) into
// NaN while the calls return DENER_OK, so a tensor with one is refused here, where the file and
// the tensor are known, naming the first bad element.
void require_finite(const std::string& source, const std::string& name, const std::vector<float>& v) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      fail(Errc::format, source + ": tensor '" + name + "': element " + std::to_string(i) + " is " +
                             (std::isnan(v[i]) ? "NaN" : "infinite") + "; parameters must be finite");
    }
  }
}

// The writing side of the same rule: a trainer whose update rounds overflowed into NaN/Inf
// (finite but huge parameters or Adam moments, from a tampered checkpoint say) would otherwise
// write a checkpoint or policy file that read_mlp then refuses. Refused before anything is
// written (the caller writes the file only after every tensor was added).
void require_finite_to_save(const std::string& name, const float* v, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      fail(Errc::state, "tensor '" + name + "': element " + std::to_string(i) + " is " +
                            (std::isnan(v[i]) ? "NaN" : "infinite") +
                            ": the trainer's parameters are no longer finite (its training diverged); nothing "
                            "was written");
    }
  }
}

}  // namespace

void TensorWriter::add_mlp(const std::string& prefix, const MlpParams& p) {
  for (int32_t l = 0; l < p.n_layers(); ++l) {
    const Mat& w = p.w[static_cast<size_t>(l)];
    const std::string wname = layer_name(prefix, 'w', l);
    require_finite_to_save(wname, w.data(), static_cast<size_t>(w.size()));
    std::vector<float> rm(static_cast<size_t>(w.size()));
    Eigen::Map<RowMajor>(rm.data(), w.rows(), w.cols()) = w;
    add(wname, {w.rows(), w.cols()}, std::move(rm));
    const Vec& b = p.b[static_cast<size_t>(l)];
    const std::string bname = layer_name(prefix, 'b', l);
    require_finite_to_save(bname, b.data(), static_cast<size_t>(b.size()));
    add(bname, {b.size()}, std::vector<float>(b.data(), b.data() + b.size()));
  }
}

void TensorReader::read_mlp(const std::string& prefix, MlpParams& p) const {
  for (int32_t l = 0; l < p.n_layers(); ++l) {
    Mat& w = p.w[static_cast<size_t>(l)];
    const std::string wname = layer_name(prefix, 'w', l);
    const std::vector<float> rm = read<float>(wname, {w.rows(), w.cols()});
    require_finite(source(), wname, rm);
    w = Eigen::Map<const RowMajor>(rm.data(), w.rows(), w.cols());
    Vec& b = p.b[static_cast<size_t>(l)];
    const std::string bname = layer_name(prefix, 'b', l);
    const std::vector<float> bv = read<float>(bname, {b.size()});
    require_finite(source(), bname, bv);
    b = Eigen::Map<const Vec>(bv.data(), b.size());
  }
}

}  // namespace dener::core::learn
