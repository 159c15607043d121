// A small fully connected network in the MonoLoco style, in Eigen: Linear -> BN -> ReLU
// -> Dropout, residual stages of two such blocks, a linear output layer. Forward,
// backward and Adam, all deterministic: seeded init and dropout masks (csrd::Rng), and
// single-threaded Eigen products, so the same seed gives the same bits.
//
// Activations are column-major (features x batch): one column per sample.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry.h"
#include "core/rng.h"

namespace csrd {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

// One trainable tensor and its gradient, viewed as flat arrays (for Adam and IO).
struct ParamRef {
  std::string name;
  double* value = nullptr;
  double* grad = nullptr;
  int rows = 0, cols = 1;
  int size() const { return rows * cols; }
};

struct Linear {
  MatX w;  // out x in
  VecX b;
  MatX grad_w;
  VecX grad_b;
  MatX x;  // cached input

  void init(int in, int out, Rng& rng);  // PyTorch's default: U(-1/sqrt(in), 1/sqrt(in))
  MatX forward(const MatX& input);
  MatX apply(const MatX& input) const;  // forward without caching (inference)
  MatX backward(const MatX& grad_out);  // accumulates grads, returns grad of the input
};

struct BatchNorm {
  VecX gamma, beta, running_mean, running_var;
  VecX grad_gamma, grad_beta;
  MatX x_hat;  // cached normalised input (training)
  VecX inv_std;
  double momentum = 0.1, eps = 1e-5;

  void init(int n);
  // Training uses the batch statistics (biased variance, PyTorch's convention) and
  // updates the running ones; inference uses the running ones.
  MatX forward(const MatX& input, bool train);
  MatX apply(const MatX& input) const;  // inference: running statistics, nothing cached
  MatX backward(const MatX& grad_out);
};

// Linear -> BN -> ReLU -> Dropout.
struct DenseBlock {
  Linear linear;
  BatchNorm bn;
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> relu_on;
  MatX drop_mask;  // 0 or 1/(1-p)

  void init(int in, int out, Rng& rng);
  MatX forward(const MatX& input, bool train, double dropout, Rng& rng);
  MatX apply(const MatX& input) const;  // inference (no dropout), nothing cached
  MatX backward(const MatX& grad_out);
};

// Limits of a weight file's config (and of `csrd train --hidden`): an input error beyond.
constexpr int kMaxMlpHidden = 8192;
constexpr int kMaxMlpStages = 64;

struct MlpConfig {
  int input = 51;
  int hidden = 512;
  int output = 4;
  int stages = 1;  // residual stages of two dense blocks
  double dropout = 0.2;
};

class ResidualMlp {
 public:
  ResidualMlp() = default;
  ResidualMlp(const MlpConfig& config, uint64_t seed);

  const MlpConfig& config() const { return config_; }
  // train = batch statistics and dropout (masks drawn from `rng`).
  MatX forward(const MatX& input, bool train, Rng& rng);
  MatX forward_eval(const MatX& input) const;
  // After forward(train): back-propagates d loss / d output; returns d loss / d input.
  MatX backward(const MatX& grad_out);
  void zero_grad();
  // Every trainable tensor plus the BN running statistics (grad = nullptr), in a fixed
  // order: what the weight file stores.
  std::vector<ParamRef> params(bool with_running_stats);
  // The number of values params() lists for `config`, without building the network.
  static size_t param_count(const MlpConfig& config, bool with_running_stats);

 private:
  friend class FrozenMlp;
  MlpConfig config_;
  DenseBlock in_;
  std::vector<DenseBlock> stage_blocks_;  // 2 per stage
  std::vector<MatX> stage_inputs_;
  Linear out_;
};

// A trained ResidualMlp for inference in float32, the precision of its weight file. Each
// BatchNorm is folded into the Linear before it (inference uses the fixed running
// statistics), so a block is one product, a bias and a ReLU. On x86-64's baseline SSE2 a float
// product runs faster than a double one; the outputs agree with forward_eval's to float
// precision (tests/pipeline/mlp_test.cpp). A snapshot: later changes to the net do not reach it.
class FrozenMlp {
 public:
  FrozenMlp() = default;
  explicit FrozenMlp(const ResidualMlp& net);
  // Features x batch in and out, as ResidualMlp::forward_eval; const and thread-safe.
  MatX forward(const MatX& input) const;

 private:
  struct Layer {
    Eigen::MatrixXf w;  // out x in, the BatchNorm folded in
    Eigen::VectorXf b;
    Eigen::MatrixXf apply(const Eigen::MatrixXf& input, bool relu) const;
  };
  static Layer fold(const DenseBlock& block);
  Layer in_, out_;
  std::vector<Layer> stage_blocks_;  // 2 per stage
};

// Cosine decay from `lr` at progress 0 to `lr_final` at progress 1.
inline double cosine_decay_lr(double lr, double lr_final, double progress) {
  return lr_final + 0.5 * (lr - lr_final) * (1 + std::cos(kPi * progress));
}

// Adam (Kingma & Ba) with optional decoupled weight decay.
class Adam {
 public:
  Adam(std::vector<ParamRef> params, double lr, double weight_decay = 0.0);
  void step();
  void set_lr(double lr) { lr_ = lr; }
  double lr() const { return lr_; }

 private:
  std::vector<ParamRef> params_;
  std::vector<VecX> m_, v_;
  double lr_, weight_decay_;
  double beta1_ = 0.9, beta2_ = 0.999, eps_ = 1e-8;
  int t_ = 0;
};

}  // namespace csrd
