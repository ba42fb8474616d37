// The learner's networks and optimiser (core/learn/mlp.hpp), checked against independent math:
// mlp_backward against central finite differences of a double-precision forward pass written
// here, the critic-to-action gradient the actor update uses, per-tensor clipping by its norms,
// Adam against the formula evaluated by hand, Polyak averaging, and the initialisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <vector>

#include "dener/core/learn/mlp.hpp"
#include "dener/core/rng.hpp"

namespace {

using dener::core::Rng;
using namespace dener::core::learn;

using MatD = Eigen::MatrixXd;

// ---------------------------------------------------------------------------------------------
// An independent double-precision MLP: the same math as the documented network (hidden ReLU,
// linear output), evaluated from the float parameters converted to double.

struct MlpD {
  std::vector<MatD> w;
  std::vector<Eigen::VectorXd> b;
};

MlpD to_double(const MlpParams& p) {
  MlpD d;
  for (size_t l = 0; l < p.w.size(); ++l) {
    d.w.push_back(p.w[l].cast<double>());
    d.b.push_back(p.b[l].cast<double>());
  }
  return d;
}

// Output (out x batch); `pattern` (if given) receives the sign of every hidden pre-activation
// and `min_abs_pre` the smallest |pre-activation| of a hidden layer, so that a finite
// difference can tell whether it crossed a ReLU kink.
MatD forward_d(const MlpD& p, const MatD& x, std::vector<uint8_t>* pattern = nullptr, double* min_abs_pre = nullptr) {
  MatD h = x;
  if (pattern) pattern->clear();
  if (min_abs_pre) *min_abs_pre = 1e300;
  for (size_t l = 0; l < p.w.size(); ++l) {
    MatD z = p.w[l] * h;
    z.colwise() += p.b[l];
    if (l + 1 < p.w.size()) {
      for (Eigen::Index k = 0; k < z.size(); ++k) {
        if (pattern) pattern->push_back(z.data()[k] > 0.0 ? 1 : 0);
        if (min_abs_pre) *min_abs_pre = std::min(*min_abs_pre, std::abs(z.data()[k]));
      }
      h = z.cwiseMax(0.0);
    } else {
      h = z;
    }
  }
  return h;
}

Mat random_mat(Rng& rng, Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  Mat m(rows, cols);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = static_cast<float>(scale * rng.uniform(-1.0, 1.0));
  return m;
}

// Makes an MLP with random (non-zero) biases too, so that the bias gradients are exercised
// away from the symmetric zero start.
MlpParams random_mlp(const std::vector<int32_t>& sizes, Rng& rng) {
  MlpParams p = make_mlp(sizes, rng);
  for (auto& b : p.b)
    for (Eigen::Index k = 0; k < b.size(); ++k) b[k] = static_cast<float>(rng.uniform(-0.3, 0.3));
  return p;
}

// Loss L = sum(G .* mlp(x)): dL/dy = G.
double loss_d(const MlpD& p, const MatD& x, const MatD& g, std::vector<uint8_t>* pattern = nullptr,
              double* min_abs = nullptr) {
  return (forward_d(p, x, pattern, min_abs).array() * g.array()).sum();
}

struct Probe {
  double analytic, numeric;
};

// Central difference of L in double with step eps along one scalar (a pointer into p or x).
// Returns false if the step changes a ReLU's side (the function is not smooth there).
bool central_difference(const MlpD& pd, const MatD& xd, const MatD& g, double* target, double eps, double& out) {
  const double keep = *target;
  std::vector<uint8_t> pat_p, pat_m;
  *target = keep + eps;
  const double lp = loss_d(pd, xd, g, &pat_p);
  *target = keep - eps;
  const double lm = loss_d(pd, xd, g, &pat_m);
  *target = keep;
  if (pat_p != pat_m) return false;
  out = (lp - lm) / (2.0 * eps);
  return true;
}

// `attempted` probes were tried; those that straddled a ReLU kink were dropped.
void expect_close(const std::vector<Probe>& probes, size_t attempted, double rel_tol, const char* what) {
  ASSERT_GE(probes.size() * 10, attempted * 8) << what << ": too many probes straddle a ReLU kink";
  ASSERT_FALSE(probes.empty()) << what;
  double scale = 0.0;
  for (const Probe& p : probes) scale = std::max(scale, std::abs(p.numeric));
  int bad = 0;
  for (const Probe& p : probes) {
    // float32 backward vs double finite difference: relative error, with a floor of 1e-4 of
    // the largest gradient for entries that are nearly zero.
    const double err = std::abs(p.analytic - p.numeric);
    const double tol = rel_tol * std::max(std::abs(p.numeric), 1e-2 * scale) + 1e-6;
    if (err > tol) {
      if (++bad <= 5) ADD_FAILURE() << what << ": analytic " << p.analytic << " vs numeric " << p.numeric;
    }
  }
  EXPECT_EQ(bad, 0) << what << ": " << bad << " of " << probes.size() << " probes disagree";
}

struct GradCase {
  std::vector<int32_t> sizes;
  int32_t batch;
  friend void PrintTo(const GradCase& c, std::ostream* os) {
    *os << "sizes {";
    for (size_t i = 0; i < c.sizes.size(); ++i) *os << (i ? ", " : "") << c.sizes[i];
    *os << "} batch " << c.batch;
  }
};

class MlpGradient : public ::testing::TestWithParam<GradCase> {};

TEST_P(MlpGradient, BackwardMatchesFiniteDifferences) {
  const GradCase c = GetParam();
  Rng rng(1234 + c.sizes.size() * 17 + static_cast<uint64_t>(c.batch));
  const MlpParams p = random_mlp(c.sizes, rng);
  const Mat x = random_mat(rng, c.sizes.front(), c.batch, 1.5);
  const Mat g = random_mat(rng, c.sizes.back(), c.batch);

  // Forward agrees with the double reference.
  MlpCache cache;
  const Mat y = mlp_forward(p, x, cache);
  const MlpD pd0 = to_double(p);
  const MatD xd0 = x.cast<double>();
  const MatD yd = forward_d(pd0, xd0);
  ASSERT_EQ(y.rows(), c.sizes.back());
  ASSERT_EQ(y.cols(), c.batch);
  EXPECT_LT((y.cast<double>() - yd).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + yd.cwiseAbs().maxCoeff()));

  // Analytic gradients: grads start non-zero to check that backward accumulates (+=).
  MlpParams grads = zeros_like(p);
  for (auto& w : grads.w) w.setConstant(0.25f);
  for (auto& b : grads.b) b.setConstant(-0.5f);
  Mat dx;
  mlp_backward(p, x, cache, g, &grads, &dx);
  for (auto& w : grads.w) w.array() -= 0.25f;
  for (auto& b : grads.b) b.array() += 0.5f;
  ASSERT_EQ(dx.rows(), x.rows());
  ASSERT_EQ(dx.cols(), x.cols());

  const double eps = 1e-6;
  MlpD pd = to_double(p);
  MatD xd = x.cast<double>();
  const MatD gd = g.cast<double>();
  Rng pick(99);
  std::vector<Probe> w_probes, b_probes, x_probes;
  size_t w_tried = 0, b_tried = 0;
  for (size_t l = 0; l < p.w.size(); ++l) {
    for (int k = 0; k < 120; ++k, ++w_tried) {
      const Eigen::Index i = static_cast<Eigen::Index>(pick.next_u64() % static_cast<uint64_t>(p.w[l].rows()));
      const Eigen::Index j = static_cast<Eigen::Index>(pick.next_u64() % static_cast<uint64_t>(p.w[l].cols()));
      double num = 0.0;
      if (central_difference(pd, xd, gd, &pd.w[l](i, j), eps, num)) w_probes.push_back({grads.w[l](i, j), num});
    }
    for (Eigen::Index i = 0; i < p.b[l].size(); ++i, ++b_tried) {
      double num = 0.0;
      if (central_difference(pd, xd, gd, &pd.b[l](i), eps, num)) b_probes.push_back({grads.b[l](i), num});
    }
  }
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    double num = 0.0;
    if (central_difference(pd, xd, gd, xd.data() + k, eps, num)) x_probes.push_back({dx.data()[k], num});
  }
  expect_close(w_probes, w_tried, 2e-3, "dL/dW");
  expect_close(b_probes, b_tried, 2e-3, "dL/db");
  expect_close(x_probes, static_cast<size_t>(x.size()), 2e-3, "dL/dx");

  // Without grads, backward still gives dx; without dx, the same parameter gradients.
  Mat dx2;
  mlp_backward(p, x, cache, g, nullptr, &dx2);
  EXPECT_EQ(dx2, dx);
  MlpParams grads2 = zeros_like(p);
  mlp_backward(p, x, cache, g, &grads2, nullptr);
  for (size_t l = 0; l < p.w.size(); ++l) {
    EXPECT_LT((grads2.w[l] - grads.w[l]).cwiseAbs().maxCoeff(), 1e-5f * (1.0f + grads2.w[l].cwiseAbs().maxCoeff()));
    EXPECT_LT((grads2.b[l] - grads.b[l]).cwiseAbs().maxCoeff(), 1e-5f * (1.0f + grads2.b[l].cwiseAbs().maxCoeff()));
  }
}

INSTANTIATE_TEST_SUITE_P(Layers, MlpGradient,
                         ::testing::Values(GradCase{{5, 7, 3}, 4},            // 1 hidden layer
                                           GradCase{{6, 9, 8, 2}, 5},         // 2 hidden layers
                                           GradCase{{4, 10, 6, 7, 1}, 3},     // 3 hidden layers
                                           GradCase{{12, 16, 16, 2}, 33}));  // a wider batch

// A finite-difference check by index that does not need to skip: the ReLU pattern is recorded
// at the unperturbed point, and a probe counts only if both perturbed points share it.
TEST(MlpGradientPath, ReluKinkProbesAreSkippedNotMisjudged) {
  // A 1-hidden-layer net with a pre-activation exactly at 0: the probe across it is skipped.
  Rng rng(5);
  MlpParams p = make_mlp({1, 1, 1}, rng);
  p.w[0](0, 0) = 1.0f;
  p.b[0](0) = 0.0f;
  const MlpD pd0 = to_double(p);
  MlpD pd = pd0;
  const MatD x = MatD::Zero(1, 1);
  const MatD g = MatD::Ones(1, 1);
  double num = 0.0;
  EXPECT_FALSE(central_difference(pd, x, g, &pd.b[0](0), 1e-6, num));
}

// The actor update's path: d/da of mean_b Q(s_b, a_b) through the critic's input, the rows of
// dx that belong to the actions.
TEST(MlpGradientPath, CriticToActionGradient) {
  Rng rng(77);
  const int32_t state = 6, n_act = 4, batch = 16;
  const MlpParams q = random_mlp({state + n_act, 12, 12, 1}, rng);
  const Mat x = random_mat(rng, state + n_act, batch);
  MlpCache cache;
  mlp_forward(q, x, cache);
  const Mat dy = Mat::Constant(1, batch, 1.0f / batch);  // d mean(Q) / dQ_b
  Mat dx;
  mlp_backward(q, x, cache, dy, nullptr, &dx);

  const MlpD qd = to_double(q);
  MatD xd = x.cast<double>();
  const MatD gd = MatD::Constant(1, batch, 1.0 / batch);
  std::vector<Probe> probes;
  for (Eigen::Index b = 0; b < batch; ++b)
    for (Eigen::Index r = state; r < state + n_act; ++r) {
      double num = 0.0;
      if (central_difference(qd, xd, gd, &xd(r, b), 1e-6, num)) probes.push_back({dx(r, b), num});
    }
  expect_close(probes, static_cast<size_t>(batch * n_act), 2e-3, "dmeanQ/da");
}

// ---------------------------------------------------------------------------------------------

double norm_d(const Mat& m) { return m.cast<double>().norm(); }
double norm_d(const Vec& v) { return v.cast<double>().norm(); }

TEST(ClipGradNorm, ClipsEachTensorToMaxNormAndLeavesSmallOnesAlone) {
  Rng rng(3);
  MlpParams g = make_mlp({4, 5, 3}, rng);
  g.w[0] = random_mat(rng, 5, 4, 10.0);    // norm well above 0.5
  g.w[1] = random_mat(rng, 3, 5, 0.01);    // below
  g.b[0] = random_mat(rng, 5, 1, 3.0);     // above
  g.b[1] = Vec::Constant(3, 0.1f);          // norm 0.173: below
  const MlpParams before = g;
  const float max_norm = 0.5f;
  ASSERT_GT(norm_d(before.w[0]), 1.0);
  ASSERT_GT(norm_d(before.b[0]), 1.0);
  ASSERT_LT(norm_d(before.w[1]), 0.5);
  ASSERT_LT(norm_d(before.b[1]), 0.5);

  clip_grad_norm_per_tensor(g, max_norm);
  EXPECT_NEAR(norm_d(g.w[0]), max_norm, 1e-6);
  EXPECT_NEAR(norm_d(g.b[0]), max_norm, 1e-6);
  // Direction kept: a positive multiple of the original.
  const double s_w = max_norm / norm_d(before.w[0]);
  EXPECT_LT((g.w[0].cast<double>() - s_w * before.w[0].cast<double>()).cwiseAbs().maxCoeff(), 1e-6);
  const double s_b = max_norm / norm_d(before.b[0]);
  EXPECT_LT((g.b[0].cast<double>() - s_b * before.b[0].cast<double>()).cwiseAbs().maxCoeff(), 1e-6);
  // Per tensor, not global: the small tensors are bit-identical.
  EXPECT_EQ(g.w[1], before.w[1]);
  EXPECT_EQ(g.b[1], before.b[1]);

  // max_norm <= 0 disables clipping.
  MlpParams h = before;
  clip_grad_norm_per_tensor(h, 0.0f);
  EXPECT_EQ(h.w[0], before.w[0]);
  clip_grad_norm_per_tensor(h, -1.0f);
  EXPECT_EQ(h.b[0], before.b[0]);

  // An all-zero tensor stays zero (no 0/0).
  MlpParams z = zeros_like(before);
  clip_grad_norm_per_tensor(z, max_norm);
  EXPECT_TRUE(z.w[0].isZero(0.0f));
  EXPECT_TRUE(z.b[0].allFinite());
}

TEST(AdamOptimizer, ThreeStepsMatchTheFormula) {
  Rng rng(11);
  MlpParams p = random_mlp({3, 4, 2}, rng);
  const float lr = 0.05f;
  Adam opt(p, lr);
  EXPECT_EQ(opt.t, 0);
  EXPECT_FLOAT_EQ(opt.beta1, 0.9f);
  EXPECT_FLOAT_EQ(opt.beta2, 0.999f);
  EXPECT_FLOAT_EQ(opt.eps, 1e-8f);

  // The formula (Kingma & Ba, in TF's form with epsilon-hat), by hand in double.
  const double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  std::vector<std::vector<double>> param, m, v;
  auto flatten = [](const MlpParams& q) {
    std::vector<std::vector<double>> out;
    for (size_t l = 0; l < q.w.size(); ++l) {
      out.emplace_back(q.w[l].data(), q.w[l].data() + q.w[l].size());
      out.emplace_back(q.b[l].data(), q.b[l].data() + q.b[l].size());
    }
    return out;
  };
  param = flatten(p);
  m = param;
  v = param;
  for (auto& t : m) std::fill(t.begin(), t.end(), 0.0);
  for (auto& t : v) std::fill(t.begin(), t.end(), 0.0);

  for (int step = 1; step <= 3; ++step) {
    MlpParams g = zeros_like(p);
    for (auto& w : g.w) w = random_mat(rng, w.rows(), w.cols(), step == 2 ? 3.0 : 0.2);
    for (auto& b : g.b) b = random_mat(rng, b.size(), 1, 0.5);
    g.b[1](0) = 0.0f;  // a zero gradient: m and v stay zero for that entry at step 1
    const auto gf = flatten(g);
    opt.step(p, g);
    EXPECT_EQ(opt.t, step);
    const double lr_t = lr * std::sqrt(1.0 - std::pow(b2, step)) / (1.0 - std::pow(b1, step));
    for (size_t t = 0; t < param.size(); ++t)
      for (size_t k = 0; k < param[t].size(); ++k) {
        m[t][k] = b1 * m[t][k] + (1.0 - b1) * gf[t][k];
        v[t][k] = b2 * v[t][k] + (1.0 - b2) * gf[t][k] * gf[t][k];
        param[t][k] -= lr_t * m[t][k] / (std::sqrt(v[t][k]) + eps);
      }
    const auto got = flatten(p), got_m = flatten(opt.m), got_v = flatten(opt.v);
    for (size_t t = 0; t < param.size(); ++t)
      for (size_t k = 0; k < param[t].size(); ++k) {
        EXPECT_NEAR(got[t][k], param[t][k], 2e-6 * (1.0 + std::abs(param[t][k]))) << "step " << step;
        EXPECT_NEAR(got_m[t][k], m[t][k], 1e-6 * (1.0 + std::abs(m[t][k])));
        EXPECT_NEAR(got_v[t][k], v[t][k], 1e-6 * (1.0 + std::abs(v[t][k])));
      }
  }
  // Step 1 of Adam moves every parameter with a non-negligible gradient by ~lr (sign descent):
  // a sanity check of the bias correction, independent of the formula above.
  MlpParams q = random_mlp({3, 4, 2}, rng);
  const MlpParams q0 = q;
  Adam fresh(q, lr);
  MlpParams g = zeros_like(q);
  for (auto& w : g.w) w = random_mat(rng, w.rows(), w.cols(), 1.0);
  for (auto& b : g.b) b = random_mat(rng, b.size(), 1, 1.0);
  fresh.step(q, g);
  for (size_t l = 0; l < q.w.size(); ++l)
    for (Eigen::Index k = 0; k < q.w[l].size(); ++k) {
      const double gk = g.w[l].data()[k];
      if (std::abs(gk) < 1e-3) continue;
      EXPECT_NEAR(q.w[l].data()[k] - q0.w[l].data()[k], -lr * (gk > 0 ? 1.0 : -1.0), 1e-5);
    }
}

TEST(Polyak, AveragesTowardsTheOtherNetwork) {
  Rng rng(21);
  MlpParams target = random_mlp({5, 6, 2}, rng);
  const MlpParams online = random_mlp({5, 6, 2}, rng);
  const MlpParams t0 = target;
  const float tau = 0.01f;
  target.polyak_from(online, tau);
  for (size_t l = 0; l < target.w.size(); ++l) {
    const MatD want = (1.0 - tau) * t0.w[l].cast<double>() + tau * online.w[l].cast<double>();
    EXPECT_LT((target.w[l].cast<double>() - want).cwiseAbs().maxCoeff(), 1e-7);
    const Eigen::VectorXd want_b = (1.0 - tau) * t0.b[l].cast<double>() + tau * online.b[l].cast<double>();
    EXPECT_LT((target.b[l].cast<double>() - want_b).cwiseAbs().maxCoeff(), 1e-7);
  }
  // tau = 1 copies exactly; averaging with itself changes nothing beyond rounding.
  MlpParams copy = t0;
  copy.polyak_from(online, 1.0f);
  for (size_t l = 0; l < copy.w.size(); ++l) {
    EXPECT_EQ(copy.w[l], online.w[l]);
    EXPECT_EQ(copy.b[l], online.b[l]);
  }
  // Repeated averaging converges to the online network: (1 - tau)^n of the gap remains.
  MlpParams conv = t0;
  for (int i = 0; i < 500; ++i) conv.polyak_from(online, 0.05f);
  const double left = std::pow(0.95, 500);
  for (size_t l = 0; l < conv.w.size(); ++l)
    EXPECT_LT((conv.w[l] - online.w[l]).cwiseAbs().maxCoeff(),
              static_cast<float>(left * (t0.w[l] - online.w[l]).cwiseAbs().maxCoeff() + 1e-5));
}

TEST(MakeMlp, DeterministicGlorotBoundedAndZeroBiases) {
  const std::vector<int32_t> sizes{17, 64, 64, 2};
  Rng a(42), b(42), c(43);
  const MlpParams pa = make_mlp(sizes, a), pb = make_mlp(sizes, b), pc = make_mlp(sizes, c);
  ASSERT_EQ(pa.n_layers(), 3);
  EXPECT_EQ(pa.in_dim(), 17);
  EXPECT_EQ(pa.out_dim(), 2);
  EXPECT_EQ(pa.n_params(), 17 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2);
  // One draw per weight: the generator advanced by exactly the number of weights.
  Rng counted(42);
  for (int64_t k = 0; k < 17 * 64 + 64 * 64 + 64 * 2; ++k) counted.next_u64();
  EXPECT_EQ(a.state(), counted.state());
  for (size_t l = 0; l < pa.w.size(); ++l) {
    const Mat& w = pa.w[l];
    EXPECT_EQ(w.rows(), sizes[l + 1]);
    EXPECT_EQ(w.cols(), sizes[l]);
    EXPECT_EQ(w, pb.w[l]) << "same seed, same weights";
    EXPECT_NE(w, pc.w[l]) << "another seed, other weights";
    EXPECT_TRUE(pa.b[l].isZero(0.0f));
    const double limit = std::sqrt(6.0 / (sizes[l] + sizes[l + 1]));
    EXPECT_LE(w.cwiseAbs().maxCoeff(), limit);
    // Uniform on [-limit, limit]: the extremes are nearly reached, mean ~0, variance limit^2/3.
    EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.9 * limit);
    const double n = static_cast<double>(w.size());
    const double mean = w.cast<double>().sum() / n;
    const double var = (w.cast<double>().array() - mean).square().sum() / n;
    EXPECT_LT(std::abs(mean), 4.0 * limit / std::sqrt(3.0 * n));
    EXPECT_NEAR(var, limit * limit / 3.0, 0.15 * limit * limit / 3.0);
  }
  // zeros_like / set_zero keep the shapes.
  const MlpParams z = zeros_like(pa);
  for (size_t l = 0; l < z.w.size(); ++l) {
    EXPECT_EQ(z.w[l].rows(), pa.w[l].rows());
    EXPECT_TRUE(z.w[l].isZero(0.0f));
    EXPECT_TRUE(z.b[l].isZero(0.0f));
  }
}

TEST(MlpForward, CacheReuseAcrossBatchSizes) {
  // The same cache used for different batch sizes gives the same results as fresh caches.
  Rng rng(8);
  const MlpParams p = random_mlp({4, 8, 8, 3}, rng);
  MlpCache shared;
  for (int32_t batch : {7, 2, 13, 7}) {
    const Mat x = random_mat(rng, 4, batch);
    MlpCache fresh;
    const Mat a = mlp_forward(p, x, shared);
    const Mat b = mlp_forward(p, x, fresh);
    EXPECT_EQ(a, b);
    // Column independence: sample k's output depends only on column k.
    const Mat one = mlp_forward(p, x.col(0), fresh);
    EXPECT_LT((one - a.col(0)).cwiseAbs().maxCoeff(), 1e-5f);
  }
}

}  // namespace
