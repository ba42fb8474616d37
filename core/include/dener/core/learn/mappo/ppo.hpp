// The PPO maths of MAPPO (Yu et al. 2022), per sample and without networks: the squashed
// Gaussian's log-probability, GAE, the clipped surrogate loss, the (clipped) Huber value loss,
// and their gradients with respect to the networks' outputs. mappo_learner.cpp backpropagates
// these through the MLPs (mlp.hpp). Everything is computed in double; a minibatch's loss is the
// mean over its `total` samples, of which a call may see a block.
//
// Policy: z ~ N(mu, diag(exp(log_std))^2), u = tanh(z) (2 dimensions). log pi(u) carries the
// tanh correction -sum_d log(1 - tanh(z_d)^2); it cancels in the probability ratio, as z is
// kept, but the stored log-probabilities are those of the action taken. The entropy bonus is
// the Gaussian's (the squashed one has no closed form), as in MAPPO's and CleanRL's code.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "dener/core/learn/mlp.hpp"

namespace dener::core::learn::mappo {

// log N(z; mu, exp(log_std)) - sum_d log(1 - tanh(z_d)^2), for 2 dimensions.
double squashed_log_prob(const double* z, const double* mu, const double* log_std);
// The entropy of the Gaussian, 2 dimensions: sum_d (0.5 + 0.5 log(2 pi) + log_std_d).
double gaussian_entropy(const double* log_std);

// Huber loss of an error e with threshold delta (0.5 e^2 inside, linear outside) and its
// derivative in e.
double huber(double e, double delta);
double huber_grad(double e, double delta);

struct PpoSettings {
  double clip = 0.2;
  double entropy_coef = 0.01;
  double value_coef = 1.0;
  double huber_delta = 10.0;
  bool clip_value = true;
};

// The surrogate loss of a block of n samples of a minibatch of `total`:
//   sum_i -min(r_i A_i, clip(r_i, 1 - eps, 1 + eps) A_i) / total,  r_i = exp(logp_i - logp_old_i)
// with logp_i the log-probability of z_i under (mu_i, log_std). Writes dL/dmu into dmu (2 x n)
// and adds dL/dlog_std into dlog_std; the entropy term is not in it (policy_entropy_term).
// clipped_count: adds the samples whose gradient the clip zeroed.
double surrogate_loss_grad(const Mat& mu, const Vec& log_std, const Mat& z, const float* logp_old,
                           const float* adv, int64_t total, double clip, Mat& dmu, Eigen::Vector2d& dlog_std,
                           int64_t* clipped_count = nullptr);

// The value loss of a block of n samples of a minibatch of `total`, value_coef times
//   sum_i max(huber(R_i - v_i), huber(R_i - v_clip_i)) / total,
//   v_clip_i = v_old_i + clip(v_i - v_old_i, -eps, eps)   (with clip_value; else the first term)
// on normalised values v (1 x n, the value network's output), targets R and old values v_old.
// Writes dL/dv into dv (1 x n). Returns the loss without value_coef (for reporting).
double value_loss_grad(const Mat& v, const float* v_old, const float* target, int64_t total,
                       const PpoSettings& s, Mat& dv);

// GAE(gamma, lambda) over one agent's T steps, newest last: value[t] = V(s_t), next_value[t] =
// V(s_{t+1}) (the final observation for an episode that ended at t), terminated[t] cuts the
// bootstrap, ended[t] (terminated or truncated) cuts the recursion. stride: the distance of
// step t + 1's entries from step t's in every array but the flags (flag_stride for those).
// Writes the advantages and returns (advantage + value).
void gae(int32_t T, const float* reward, const float* value, const float* next_value, const uint8_t* terminated,
         const uint8_t* ended, int64_t stride, int64_t flag_stride, double gamma, double lambda, float* adv,
         float* ret);

// MAPPO's ValueNorm: debiased exponential running mean and mean square of the value targets
// (beta 0.99999, so in practice the mean over all updates so far), variance at least 1e-2.
struct ValueNorm {
  static constexpr double kBeta = 0.99999;
  double mean_acc = 0.0, sq_acc = 0.0, debias = 0.0;

  void update(const float* x, int64_t n);
  double mean() const;
  double std() const;
  double normalize(double x) const { return (x - mean()) / std(); }
  double denormalize(double y) const { return y * std() + mean(); }
};

}  // namespace dener::core::learn::mappo
