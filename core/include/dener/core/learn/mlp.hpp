// Batched multi-layer perceptrons in float32 Eigen, with hand-written backward passes.
//
// A batch is a column-major matrix with one sample per column (features x batch), so every
// layer is one GEMM: Z = W X + b. Hidden layers are ReLU; the output is linear (actors apply
// tanh themselves, which keeps the pre-tanh values for the actor's regulariser).
// Nothing here allocates once the caches have seen the batch size.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "dener/core/rng.hpp"

namespace dener::core::learn {

using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
using Vec = Eigen::Matrix<float, Eigen::Dynamic, 1>;

// Weights and biases of every layer: w[l] is out x in, b[l] is out.
struct MlpParams {
  std::vector<Mat> w;
  std::vector<Vec> b;

  int32_t n_layers() const { return static_cast<int32_t>(w.size()); }
  int32_t in_dim() const { return static_cast<int32_t>(w.front().cols()); }
  int32_t out_dim() const { return static_cast<int32_t>(w.back().rows()); }
  int64_t n_params() const;

  void set_zero();  // same shapes, all zeros (gradients, Adam moments)
  void add(const MlpParams& other);  // this += other (same shapes)
  // this = (1 - tau) this + tau other (Polyak averaging of target networks)
  void polyak_from(const MlpParams& other, float tau);
};

// Layer sizes {in, h1, ..., out}; weights Glorot-uniform (TF's default, as openai/maddpg),
// biases zero.
// Layer sizes of an MLP: in, `layers` hidden layers of `hidden` units, out.
std::vector<int32_t> mlp_sizes(int32_t in, int32_t hidden, int32_t layers, int32_t out);
MlpParams make_mlp(const std::vector<int32_t>& sizes, Rng& rng);
MlpParams zeros_like(const MlpParams& p);

// Activations kept for the backward pass.
struct MlpCache {
  std::vector<Mat> h;  // the hidden layers' outputs, after ReLU (h > 0 is where z > 0)
  Mat out;             // the last layer's output (no activation)
  std::vector<Mat> dz; // backward scratch
};

// dst += a b, for every product of the MLPs and of the learners around them. Eigen's GEMM packs
// `a` in panels of 48 rows, so a product of two rows (an actor's output layer: its 2 actions,
// forward and in its gradient) ran at a fifth of its rate; row by row each row is a
// matrix-vector product (Eigen already does one row so). The values can differ from the
// GEMM's in the last bits (another order of the sums).
template <class A, class B>
void add_product(Eigen::Ref<Mat> dst, const A& a, const B& b) {
  if (a.rows() == 2) {
    for (Eigen::Index r = 0; r < 2; ++r) dst.row(r).noalias() += a.row(r) * b;
    return;
  }
  dst.noalias() += a * b;
}

// y = mlp(x). x: in x batch. Returns a reference to cache.out (out x batch).
const Mat& mlp_forward(const MlpParams& p, const Eigen::Ref<const Mat>& x, MlpCache& cache);

// mlp_forward in two steps, for a caller that changes the first layer's pre-activation
// z_0 = W_0 x + b_0 in between (a low-rank correction instead of a changed copy of x):
// mlp_first_layer returns z_0 (in cache.h[0], before its ReLU; cache.out without hidden
// layers), mlp_finish_forward applies the ReLU and the other layers and returns cache.out.
Mat& mlp_first_layer(const MlpParams& p, const Eigen::Ref<const Mat>& x, MlpCache& cache);
const Mat& mlp_finish_forward(const MlpParams& p, MlpCache& cache);

// Backward of the last forward through `cache` with x its input. If grads is not null, adds
// dL/dparams into it (grads += ...); if dx is not null, writes dL/dx (in x batch).
// dy: out x batch. The cache's activations are kept; its dz scratch is overwritten, and
// cache.dz[0] is then dL/dz_0, z_0 = W_0 x + b_0 the first layer's pre-activation (a caller
// that needs only some rows of dL/dx = W_0^T dz_0 computes them from it, with dx null).
void mlp_backward(const MlpParams& p, const Eigen::Ref<const Mat>& x, MlpCache& cache,
                  const Eigen::Ref<const Mat>& dy, MlpParams* grads, Mat* dx);

// Scales each tensor of grads so that its L2 norm is at most max_norm (TF's clip_by_norm per
// variable, as openai/maddpg). max_norm <= 0 does nothing.
void clip_grad_norm_per_tensor(MlpParams& grads, float max_norm);

// Adam (Kingma & Ba) with TF's defaults: beta1 0.9, beta2 0.999, eps 1e-8.
struct Adam {
  MlpParams m, v;
  int64_t t = 0;
  float lr = 1e-2f;
  float beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f;

  Adam() = default;
  explicit Adam(const MlpParams& like, float learning_rate);
  void step(MlpParams& params, const MlpParams& grads);
};

}  // namespace dener::core::learn
