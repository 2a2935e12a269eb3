// Running mean/std normaliser of a scalar stream (Sample Factory's RunningMeanStdInPlace, shape
// (1,)).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

namespace srmt::learner {

// The serialisable state: SF's running_mean, running_var and count buffers (float64).
struct RunningMeanStdState {
  double mean = 0.0;
  double var = 1.0;
  double count = 1.0;  // SF starts the count at 1, not 0
};

// Sample Factory / rl_games running mean and variance with Chan's parallel merge:
//   delta = mu_b - mu; n = count + n_b; mu += delta * n_b / n;
//   var = (var * count + var_b * n_b + delta^2 * count * n_b / n) / n; count = n,
// where var_b is the unbiased (N-1) variance of the batch. Normalising uses the float32 cast
// of the statistics as SF does: x = clamp((x - mu) * (1 / sqrt(var + eps)), -clip, clip);
// denormalising: x = clamp(x, -clip, clip) * sqrt(var + eps) + mu.
class RunningMeanStd {
 public:
  static constexpr double kDefaultEpsilon = 1e-5;  // SF _NORM_EPS
  static constexpr double kDefaultClip = 5.0;      // SF _DEFAULT_CLIP

  explicit RunningMeanStd(double epsilon = kDefaultEpsilon, double clip = kDefaultClip);

  // Merges the batch's moments into the running statistics. Needs n >= 2 (the unbiased batch
  // variance of one sample is undefined; SF would turn its statistics into NaN).
  void Update(const float* x,  // (n)
              int64_t n);
  // In place.
  void Normalize(float* x,  // (n)
                 int64_t n) const;
  void Denormalize(float* x,  // (n)
                   int64_t n) const;

  const RunningMeanStdState& state() const { return state_; }
  void set_state(const RunningMeanStdState& state);
  double epsilon() const { return epsilon_; }
  double clip() const { return clip_; }

  // {"mean":..,"var":..,"count":..}; doubles round-trip exactly.
  nlohmann::json ToJson() const;
  // Throws std::invalid_argument on a missing or malformed field.
  void LoadJson(const nlohmann::json& j);

 private:
  double epsilon_;
  double clip_;
  RunningMeanStdState state_;
};

}  // namespace srmt::learner
