#include "dener/core/learn/mlp.hpp"

#include <cmath>

namespace dener::core::learn {
namespace {

// d *= (h > 0), the ReLU's derivative. Eigen's `d.array() *= (h.array() > 0).cast<float>()`
// compiles to a scalar loop (the bool cast does not vectorise) that took 12% of an update round;
// this loop is vectorised, and multiplying by 1 or 0 gives the same bits as that expression.
void relu_mask(const Mat& h, Mat& d) {
  const float* hp = h.data();
  float* dp = d.data();
  const Eigen::Index n = d.size();
  for (Eigen::Index i = 0; i < n; ++i) dp[i] *= hp[i] > 0.0f ? 1.0f : 0.0f;
}

// dst = a b. A product of depth 1 (a value's layer, backward: its weights' column times the
// row of its gradient) is an outer product, at a third of the GEMM's time (the GEMM's zeroing
// and packing of a depth of 1); each entry is the one product either way, the same bits.
template <class A, class B>
void set_product(Mat& dst, const A& a, const B& b) {
  if (a.cols() == 1) {
    dst.noalias() = a.col(0) * b.row(0);
    return;
  }
  dst.noalias() = a * b;
}

}  // namespace

int64_t MlpParams::n_params() const {
  int64_t n = 0;
  for (size_t l = 0; l < w.size(); ++l) n += w[l].size() + b[l].size();
  return n;
}

void MlpParams::set_zero() {
  for (auto& m : w) m.setZero();
  for (auto& v : b) v.setZero();
}

void MlpParams::add(const MlpParams& other) {
  for (size_t l = 0; l < w.size(); ++l) {
    w[l] += other.w[l];
    b[l] += other.b[l];
  }
}

void MlpParams::polyak_from(const MlpParams& other, float tau) {
  for (size_t l = 0; l < w.size(); ++l) {
    w[l] = (1.0f - tau) * w[l] + tau * other.w[l];
    b[l] = (1.0f - tau) * b[l] + tau * other.b[l];
  }
}

std::vector<int32_t> mlp_sizes(int32_t in, int32_t hidden, int32_t layers, int32_t out) {
  std::vector<int32_t> s{in};
  for (int32_t l = 0; l < layers; ++l) s.push_back(hidden);
  s.push_back(out);
  return s;
}

MlpParams make_mlp(const std::vector<int32_t>& sizes, Rng& rng) {
  MlpParams p;
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const int32_t in = sizes[l], out = sizes[l + 1];
    const double limit = std::sqrt(6.0 / (in + out));
    Mat w(out, in);
    // Column-major fill order, one draw per weight: reproducible across platforms.
    for (Eigen::Index j = 0; j < w.cols(); ++j)
      for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, j) = static_cast<float>(rng.uniform(-limit, limit));
    p.w.push_back(std::move(w));
    p.b.push_back(Vec::Zero(out));
  }
  return p;
}

MlpParams zeros_like(const MlpParams& p) {
  MlpParams z = p;
  z.set_zero();
  return z;
}

Mat& mlp_first_layer(const MlpParams& p, const Eigen::Ref<const Mat>& x, MlpCache& c) {
  c.h.resize(p.w.size() - 1);
  Mat& z = p.w.size() > 1 ? c.h[0] : c.out;
  z.resize(p.w[0].rows(), x.cols());
  // The bias first and the product added to it: Eigen's `z = W x` would zero z first, a
  // memset of every output (10% of an update round), and the bias another pass.
  z.colwise() = p.b[0];
  add_product(z, p.w[0], x);
  return z;
}

const Mat& mlp_finish_forward(const MlpParams& p, MlpCache& c) {
  const size_t n = p.w.size();
  for (size_t l = 1; l < n; ++l) {
    c.h[l - 1] = c.h[l - 1].cwiseMax(0.0f);  // ReLU in place
    Mat& z = l + 1 < n ? c.h[l] : c.out;
    z.resize(p.w[l].rows(), c.h[l - 1].cols());
    z.colwise() = p.b[l];
    add_product(z, p.w[l], c.h[l - 1]);
  }
  return c.out;
}

const Mat& mlp_forward(const MlpParams& p, const Eigen::Ref<const Mat>& x, MlpCache& c) {
  mlp_first_layer(p, x, c);
  return mlp_finish_forward(p, c);
}

void mlp_backward(const MlpParams& p, const Eigen::Ref<const Mat>& x, MlpCache& c,
                  const Eigen::Ref<const Mat>& dy, MlpParams* g, Mat* dx) {
  const size_t n = p.w.size();
  c.dz.resize(n);
  c.dz[n - 1] = dy;
  for (size_t l = n; l-- > 0;) {
    const Mat& dz = c.dz[l];
    if (g) {
      if (l == 0)
        add_product(g->w[0], dz, x.transpose());
      else
        add_product(g->w[l], dz, c.h[l - 1].transpose());
      g->b[l] += dz.rowwise().sum();
    }
    if (l > 0) {
      Mat& prev = c.dz[l - 1];
      prev.resize(p.w[l].cols(), dz.cols());
      set_product(prev, p.w[l].transpose(), dz);
      relu_mask(c.h[l - 1], prev);
    } else if (dx) {
      dx->resize(p.w[0].cols(), dz.cols());
      dx->noalias() = p.w[0].transpose() * dz;
    }
  }
}

void clip_grad_norm_per_tensor(MlpParams& g, float max_norm) {
  if (!(max_norm > 0.0f)) return;
  auto clip = [max_norm](auto& t) {
    const float norm = t.norm();
    if (norm > max_norm) t *= max_norm / norm;
  };
  for (auto& w : g.w) clip(w);
  for (auto& b : g.b) clip(b);
}

Adam::Adam(const MlpParams& like, float learning_rate) : m(zeros_like(like)), v(zeros_like(like)), lr(learning_rate) {}

void Adam::step(MlpParams& p, const MlpParams& g) {
  ++t;
  // TF's formulation: lr_t = lr sqrt(1 - b2^t) / (1 - b1^t); p -= lr_t m / (sqrt(v) + eps).
  const float lr_t = lr * std::sqrt(1.0f - std::pow(beta2, static_cast<float>(t))) /
                     (1.0f - std::pow(beta1, static_cast<float>(t)));
  auto update = [&](auto& param, const auto& grad, auto& mom, auto& var) {
    mom = beta1 * mom + (1.0f - beta1) * grad;
    var = beta2 * var + (1.0f - beta2) * grad.cwiseProduct(grad);
    param.array() -= lr_t * mom.array() / (var.array().sqrt() + eps);
  };
  for (size_t l = 0; l < p.w.size(); ++l) {
    update(p.w[l], g.w[l], m.w[l], v.w[l]);
    update(p.b[l], g.b[l], m.b[l], v.b[l]);
  }
}

}  // namespace dener::core::learn
