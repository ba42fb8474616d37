#include "dener/core/learn/tensor_io.hpp"

namespace dener::core::learn {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string layer_name(const std::string& prefix, char kind, int32_t l) {
  return prefix + "." + kind + std::to_string(l);
}

}  // namespace

void TensorWriter::add_mlp(const std::string& prefix, const MlpParams& p) {
  for (int32_t l = 0; l < p.n_layers(); ++l) {
    const Mat& w = p.w[static_cast<size_t>(l)];
    std::vector<float> rm(static_cast<size_t>(w.size()));
    Eigen::Map<RowMajor>(rm.data(), w.rows(), w.cols()) = w;
    add(layer_name(prefix, 'w', l), {w.rows(), w.cols()}, std::move(rm));
    const Vec& b = p.b[static_cast<size_t>(l)];
    add(layer_name(prefix, 'b', l), {b.size()}, std::vector<float>(b.data(), b.data() + b.size()));
  }
}

void TensorReader::read_mlp(const std::string& prefix, MlpParams& p) const {
  for (int32_t l = 0; l < p.n_layers(); ++l) {
    Mat& w = p.w[static_cast<size_t>(l)];
    const std::vector<float> rm = read<float>(layer_name(prefix, 'w', l), {w.rows(), w.cols()});
    w = Eigen::Map<const RowMajor>(rm.data(), w.rows(), w.cols());
    Vec& b = p.b[static_cast<size_t>(l)];
    const std::vector<float> bv = read<float>(layer_name(prefix, 'b', l), {b.size()});
    b = Eigen::Map<const Vec>(bv.data(), b.size());
  }
}

}  // namespace dener::core::learn
