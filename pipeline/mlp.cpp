#include "pipeline/mlp.h"

#include <cmath>

#include "core/error.h"

namespace csrd {

void Linear::init(int in, int out, Rng& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  w.resize(out, in);
  b.resize(out);
  // Row-major draw order so the init does not depend on Eigen's storage order.
  for (int r = 0; r < out; ++r)
    for (int c = 0; c < in; ++c) w(r, c) = rng.uniform(-bound, bound);
  for (int r = 0; r < out; ++r) b(r) = rng.uniform(-bound, bound);
  grad_w = MatX::Zero(out, in);
  grad_b = VecX::Zero(out);
}

MatX Linear::forward(const MatX& input) {
  x = input;
  return apply(input);
}

MatX Linear::apply(const MatX& input) const {
  MatX y = w * input;
  y.colwise() += b;
  return y;
}

MatX Linear::backward(const MatX& grad_out) {
  grad_w.noalias() += grad_out * x.transpose();
  grad_b += grad_out.rowwise().sum();
  return w.transpose() * grad_out;
}

void BatchNorm::init(int n) {
  gamma = VecX::Ones(n);
  beta = VecX::Zero(n);
  running_mean = VecX::Zero(n);
  running_var = VecX::Ones(n);
  grad_gamma = VecX::Zero(n);
  grad_beta = VecX::Zero(n);
}

MatX BatchNorm::apply(const MatX& input) const {
  const VecX s = (running_var.array() + eps).rsqrt().matrix();
  MatX y = (input.colwise() - running_mean);
  y = (y.array().colwise() * (s.array() * gamma.array())).matrix();
  y.colwise() += beta;
  return y;
}

MatX BatchNorm::forward(const MatX& input, bool train) {
  if (!train) return apply(input);
  const int n = static_cast<int>(input.cols());
  CSRD_CHECK(n > 1, "batch norm needs a batch of at least 2 in training");
  const VecX mean = input.rowwise().mean();
  MatX centred = input.colwise() - mean;
  const VecX var = centred.array().square().rowwise().mean().matrix();
  inv_std = (var.array() + eps).rsqrt().matrix();
  x_hat = (centred.array().colwise() * inv_std.array()).matrix();
  // PyTorch keeps the unbiased variance in the running estimate.
  const double unbias = static_cast<double>(n) / (n - 1);
  running_mean = (1 - momentum) * running_mean + momentum * mean;
  running_var = (1 - momentum) * running_var + momentum * unbias * var;
  MatX y = (x_hat.array().colwise() * gamma.array()).matrix();
  y.colwise() += beta;
  return y;
}

MatX BatchNorm::backward(const MatX& grad_out) {
  const double n = static_cast<double>(grad_out.cols());
  grad_beta += grad_out.rowwise().sum();
  grad_gamma += (grad_out.array() * x_hat.array()).rowwise().sum().matrix();
  const MatX g_hat = (grad_out.array().colwise() * gamma.array()).matrix();
  const VecX mean_g = g_hat.rowwise().mean();
  const VecX mean_gx = (g_hat.array() * x_hat.array()).rowwise().mean().matrix();
  MatX gx = g_hat.colwise() - mean_g;
  gx -= (x_hat.array().colwise() * mean_gx.array()).matrix();
  (void)n;
  return (gx.array().colwise() * inv_std.array()).matrix();
}

void DenseBlock::init(int in, int out, Rng& rng) {
  linear.init(in, out, rng);
  bn.init(out);
}

MatX DenseBlock::forward(const MatX& input, bool train, double dropout, Rng& rng) {
  MatX y = bn.forward(linear.forward(input), train);
  relu_on = y.array() > 0.0;
  y = relu_on.select(y, 0.0);
  if (train && dropout > 0) {
    drop_mask.resize(y.rows(), y.cols());
    const double keep = 1.0 / (1.0 - dropout);
    for (int c = 0; c < y.cols(); ++c)
      for (int r = 0; r < y.rows(); ++r) drop_mask(r, c) = rng.uniform() < dropout ? 0.0 : keep;
    y = y.cwiseProduct(drop_mask);
  } else {
    drop_mask.resize(0, 0);
  }
  return y;
}

MatX DenseBlock::backward(const MatX& grad_out) {
  MatX g = drop_mask.size() ? MatX(grad_out.cwiseProduct(drop_mask)) : grad_out;
  g = relu_on.select(g, 0.0);
  return linear.backward(bn.backward(g));
}

ResidualMlp::ResidualMlp(const MlpConfig& config, uint64_t seed) : config_(config) {
  Rng rng(seed);
  in_.init(config.input, config.hidden, rng);
  stage_blocks_.resize(2 * config.stages);
  for (auto& b : stage_blocks_) b.init(config.hidden, config.hidden, rng);
  out_.init(config.hidden, config.output, rng);
}

MatX ResidualMlp::forward(const MatX& input, bool train, Rng& rng) {
  MatX y = in_.forward(input, train, config_.dropout, rng);
  stage_inputs_.clear();
  for (int s = 0; s < config_.stages; ++s) {
    stage_inputs_.push_back(y);
    MatX z = stage_blocks_[2 * s].forward(y, train, config_.dropout, rng);
    z = stage_blocks_[2 * s + 1].forward(z, train, config_.dropout, rng);
    y += z;
  }
  return out_.forward(y);
}

MatX DenseBlock::apply(const MatX& input) const {
  const MatX y = bn.apply(linear.apply(input));
  return (y.array() > 0.0).select(y, 0.0);
}

// The same operations as forward(input, false) without touching any cache, so inference
// is const and thread-safe without copying the net (its weights and gradients are
// megabytes: copying them per call was most of LocoNet's time).
MatX ResidualMlp::forward_eval(const MatX& input) const {
  MatX y = in_.apply(input);
  for (int s = 0; s < config_.stages; ++s) {
    const MatX z = stage_blocks_[2 * s + 1].apply(stage_blocks_[2 * s].apply(y));
    y += z;
  }
  return out_.apply(y);
}

FrozenMlp::Layer FrozenMlp::fold(const DenseBlock& block) {
  // BN(W x + b) = g * (W x + b - mean) + beta with g = gamma / sqrt(var + eps).
  const BatchNorm& bn = block.bn;
  const VecX g = (bn.gamma.array() * (bn.running_var.array() + bn.eps).rsqrt()).matrix();
  Layer l;
  l.w = (g.asDiagonal() * block.linear.w).cast<float>();
  l.b = (g.array() * (block.linear.b - bn.running_mean).array() + bn.beta.array())
            .matrix()
            .cast<float>();
  return l;
}

FrozenMlp::FrozenMlp(const ResidualMlp& net) {
  in_ = fold(net.in_);
  for (const DenseBlock& b : net.stage_blocks_) stage_blocks_.push_back(fold(b));
  out_.w = net.out_.w.cast<float>();
  out_.b = net.out_.b.cast<float>();
}

Eigen::MatrixXf FrozenMlp::Layer::apply(const Eigen::MatrixXf& input, bool relu) const {
  Eigen::MatrixXf y(w.rows(), input.cols());
  y.noalias() = w * input;
  y.colwise() += b;
  if (relu) y = y.cwiseMax(0.0f);
  return y;
}

MatX FrozenMlp::forward(const MatX& input) const {
  CSRD_CHECK(input.rows() == in_.w.cols(), "FrozenMlp input size");
  Eigen::MatrixXf y = in_.apply(input.cast<float>(), true);
  for (size_t s = 0; s + 1 < stage_blocks_.size(); s += 2)
    y += stage_blocks_[s + 1].apply(stage_blocks_[s].apply(y, true), true);
  return out_.apply(y, false).cast<double>();
}

MatX ResidualMlp::backward(const MatX& grad_out) {
  MatX g = out_.backward(grad_out);
  for (int s = config_.stages - 1; s >= 0; --s) {
    MatX gz = stage_blocks_[2 * s + 1].backward(g);
    gz = stage_blocks_[2 * s].backward(gz);
    g += gz;  // the skip connection
  }
  return in_.backward(g);
}

void ResidualMlp::zero_grad() {
  for (auto& p : params(false)) std::fill(p.grad, p.grad + p.size(), 0.0);
}

std::vector<ParamRef> ResidualMlp::params(bool with_running_stats) {
  std::vector<ParamRef> out;
  auto add_linear = [&](const std::string& name, Linear& l) {
    out.push_back({name + ".weight", l.w.data(), l.grad_w.data(), static_cast<int>(l.w.rows()),
                   static_cast<int>(l.w.cols())});
    out.push_back({name + ".bias", l.b.data(), l.grad_b.data(), static_cast<int>(l.b.size()), 1});
  };
  auto add_block = [&](const std::string& name, DenseBlock& b) {
    add_linear(name + ".linear", b.linear);
    const int n = static_cast<int>(b.bn.gamma.size());
    out.push_back({name + ".bn.weight", b.bn.gamma.data(), b.bn.grad_gamma.data(), n, 1});
    out.push_back({name + ".bn.bias", b.bn.beta.data(), b.bn.grad_beta.data(), n, 1});
    if (with_running_stats) {
      out.push_back({name + ".bn.running_mean", b.bn.running_mean.data(), nullptr, n, 1});
      out.push_back({name + ".bn.running_var", b.bn.running_var.data(), nullptr, n, 1});
    }
  };
  add_block("input", in_);
  for (size_t i = 0; i < stage_blocks_.size(); ++i)
    add_block("stage" + std::to_string(i / 2) + ".block" + std::to_string(i % 2), stage_blocks_[i]);
  add_linear("output", out_);
  return out;
}

size_t ResidualMlp::param_count(const MlpConfig& c, bool with_running_stats) {
  const size_t bn = with_running_stats ? 4 : 2;
  auto block = [&](size_t in, size_t out) { return out * in + out + bn * out; };
  const size_t h = static_cast<size_t>(c.hidden);
  return block(c.input, h) + 2 * static_cast<size_t>(c.stages) * block(h, h) +
         static_cast<size_t>(c.output) * h + c.output;
}

Adam::Adam(std::vector<ParamRef> params, double lr, double weight_decay)
    : params_(std::move(params)), lr_(lr), weight_decay_(weight_decay) {
  for (const auto& p : params_) {
    CSRD_CHECK(p.grad != nullptr, "Adam over a tensor without gradient: " + p.name);
    m_.push_back(VecX::Zero(p.size()));
    v_.push_back(VecX::Zero(p.size()));
  }
}

void Adam::step() {
  ++t_;
  const double c1 = 1.0 - std::pow(beta1_, t_), c2 = 1.0 - std::pow(beta2_, t_);
  for (size_t k = 0; k < params_.size(); ++k) {
    Eigen::Map<VecX> w(params_[k].value, params_[k].size());
    Eigen::Map<VecX> g(params_[k].grad, params_[k].size());
    m_[k] = beta1_ * m_[k] + (1 - beta1_) * g;
    v_[k] = beta2_ * v_[k] + (1 - beta2_) * g.cwiseAbs2();
    if (weight_decay_ > 0) w *= (1.0 - lr_ * weight_decay_);
    w.array() -= lr_ * (m_[k].array() / c1) / ((v_[k].array() / c2).sqrt() + eps_);
  }
}

}  // namespace csrd
