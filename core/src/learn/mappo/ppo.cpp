#include "dener/core/learn/mappo/ppo.hpp"

#include <algorithm>
#include <cmath>

namespace dener::core::learn::mappo {
namespace {

constexpr double kHalfLog2Pi = 0.91893853320467274178;  // 0.5 log(2 pi)
constexpr double kLog2 = 0.69314718055994530942;

// log(1 - tanh(z)^2) = 2 (log 2 - z - softplus(-2 z)), without cancellation for large |z|.
double log1m_tanh_sq(double z) {
  const double m = -2.0 * z;
  const double softplus = m > 0.0 ? m + std::log1p(std::exp(-m)) : std::log1p(std::exp(m));
  return 2.0 * (kLog2 - z - softplus);
}

}  // namespace

double squashed_log_prob(const double* z, const double* mu, const double* log_std) {
  double lp = 0.0;
  for (int d = 0; d < 2; ++d) {
    const double e = (z[d] - mu[d]) * std::exp(-log_std[d]);
    lp += -0.5 * e * e - log_std[d] - kHalfLog2Pi - log1m_tanh_sq(z[d]);
  }
  return lp;
}

double gaussian_entropy(const double* log_std) {
  return 2.0 * (0.5 + kHalfLog2Pi) + log_std[0] + log_std[1];
}

double huber(double e, double delta) {
  const double a = std::abs(e);
  return a <= delta ? 0.5 * e * e : delta * (a - 0.5 * delta);
}

double huber_grad(double e, double delta) { return std::clamp(e, -delta, delta); }

double surrogate_loss_grad(const Mat& mu, const Vec& log_std, const Mat& z, const float* logp_old,
                           const float* adv, int64_t total, double clip, Mat& dmu, Eigen::Vector2d& dlog_std,
                           int64_t* clipped_count) {
  const Eigen::Index n = mu.cols();
  const double inv = 1.0 / static_cast<double>(total);
  const double ls[2] = {log_std[0], log_std[1]};
  const double inv_var[2] = {std::exp(-2.0 * ls[0]), std::exp(-2.0 * ls[1])};
  dmu.resize(2, n);
  double loss = 0.0;
  int64_t clipped = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double e[2];
    double lp = 0.0;
    for (int d = 0; d < 2; ++d) {
      const double zd = z(d, i);
      e[d] = zd - static_cast<double>(mu(d, i));
      lp += -0.5 * e[d] * e[d] * inv_var[d] - ls[d] - kHalfLog2Pi - log1m_tanh_sq(zd);
    }
    const double ratio = std::exp(lp - static_cast<double>(logp_old[i]));
    const double a = adv[i];
    const double unclipped = ratio * a, clipped_term = std::clamp(ratio, 1.0 - clip, 1.0 + clip) * a;
    loss -= std::min(unclipped, clipped_term);
    // d/dlogp of -min(.): -r A where the unclipped term is the smaller (at a tie the ratio is
    // inside the range and both terms are r A); 0 where the clipped one is (flat in r there).
    const double g = unclipped <= clipped_term ? -unclipped * inv : 0.0;
    if (g == 0.0 && a != 0.0) ++clipped;
    for (int d = 0; d < 2; ++d) {
      // dlogp/dmu = e / sigma^2, dlogp/dlog_std = e^2 / sigma^2 - 1.
      dmu(d, i) = static_cast<float>(g * e[d] * inv_var[d]);
      dlog_std[d] += g * (e[d] * e[d] * inv_var[d] - 1.0);
    }
  }
  if (clipped_count) *clipped_count += clipped;
  return loss * inv;
}

double value_loss_grad(const Mat& v, const float* v_old, const float* target, int64_t total,
                       const PpoSettings& s, Mat& dv) {
  const Eigen::Index n = v.cols();
  const double inv = 1.0 / static_cast<double>(total);
  dv.resize(1, n);
  double loss = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double vi = v(0, i), r = target[i];
    const double l1 = huber(r - vi, s.huber_delta);
    double l = l1, g = -huber_grad(r - vi, s.huber_delta);
    if (s.clip_value) {
      const double old = v_old[i];
      const double dv_raw = vi - old;
      const double vc = old + std::clamp(dv_raw, -s.clip, s.clip);
      const double l2 = huber(r - vc, s.huber_delta);
      if (l2 > l1) {
        l = l2;
        // v_clip moves with v only inside the clip range.
        g = std::abs(dv_raw) < s.clip ? -huber_grad(r - vc, s.huber_delta) : 0.0;
      }
    }
    loss += l;
    dv(0, i) = static_cast<float>(s.value_coef * g * inv);
  }
  return loss * inv;
}

void gae(int32_t T, const float* reward, const float* value, const float* next_value, const uint8_t* terminated,
         const uint8_t* ended, int64_t stride, int64_t flag_stride, double gamma, double lambda, float* adv,
         float* ret) {
  double next_adv = 0.0;
  for (int32_t t = T; t-- > 0;) {
    const int64_t i = t * stride, f = t * flag_stride;
    const double bootstrap = terminated[f] ? 0.0 : gamma * static_cast<double>(next_value[i]);
    const double delta = static_cast<double>(reward[i]) + bootstrap - static_cast<double>(value[i]);
    const double a = delta + (ended[f] ? 0.0 : gamma * lambda * next_adv);
    adv[i] = static_cast<float>(a);
    ret[i] = static_cast<float>(a + static_cast<double>(value[i]));
    next_adv = a;
  }
}

void ValueNorm::update(const float* x, int64_t n) {
  if (n <= 0) return;
  double s = 0.0, sq = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    s += x[i];
    sq += static_cast<double>(x[i]) * x[i];
  }
  const double m = s / static_cast<double>(n), m2 = sq / static_cast<double>(n);
  mean_acc = kBeta * mean_acc + (1.0 - kBeta) * m;
  sq_acc = kBeta * sq_acc + (1.0 - kBeta) * m2;
  debias = kBeta * debias + (1.0 - kBeta);
}

double ValueNorm::mean() const { return mean_acc / std::max(debias, 1e-5); }

double ValueNorm::std() const {
  const double m = mean();
  return std::sqrt(std::max(sq_acc / std::max(debias, 1e-5) - m * m, 1e-2));
}

}  // namespace dener::core::learn::mappo
