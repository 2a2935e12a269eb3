// Running mean/std normaliser of a scalar stream (Sample Factory's RunningMeanStdInPlace).
#include "learner/core/running_mean_std.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/util/check.hpp"

namespace srmt::learner {

RunningMeanStd::RunningMeanStd(double epsilon, double clip) : epsilon_(epsilon), clip_(clip) {
  SRMT_CHECK_GT(epsilon, 0.0);
  SRMT_CHECK_GT(clip, 0.0);
}

void RunningMeanStd::Update(const float* x, int64_t n) {
  SRMT_CHECK_GE(n, int64_t(2));
  double sum = 0.0;
  for (int64_t i = 0; i < n; ++i) sum += x[i];
  const double batch_mean = sum / static_cast<double>(n);
  double sq = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    const double d = x[i] - batch_mean;
    sq += d * d;
  }
  const double batch_var = sq / static_cast<double>(n - 1);
  const double batch_count = static_cast<double>(n);

  const double delta = batch_mean - state_.mean;
  const double tot_count = state_.count + batch_count;
  const double new_mean = state_.mean + delta * batch_count / tot_count;
  const double m_a = state_.var * state_.count;
  const double m_b = batch_var * batch_count;
  const double m2 = m_a + m_b + delta * delta * state_.count * batch_count / tot_count;
  state_.mean = new_mean;
  state_.var = m2 / tot_count;
  state_.count = tot_count;
}

void RunningMeanStd::Normalize(float* x, int64_t n) const {
  const float mu = static_cast<float>(state_.mean);
  const float sigma = std::sqrt(static_cast<float>(state_.var) + static_cast<float>(epsilon_));
  const float inv_sigma = 1.0f / sigma;
  const float clip = static_cast<float>(clip_);
  for (int64_t i = 0; i < n; ++i) x[i] = std::clamp((x[i] - mu) * inv_sigma, -clip, clip);
}

void RunningMeanStd::Denormalize(float* x, int64_t n) const {
  const float mu = static_cast<float>(state_.mean);
  const float sigma = std::sqrt(static_cast<float>(state_.var) + static_cast<float>(epsilon_));
  const float clip = static_cast<float>(clip_);
  for (int64_t i = 0; i < n; ++i) x[i] = std::clamp(x[i], -clip, clip) * sigma + mu;
}

void RunningMeanStd::set_state(const RunningMeanStdState& state) {
  SRMT_CHECK(std::isfinite(state.mean) && std::isfinite(state.var) && state.var >= 0.0 &&
                 state.count > 0.0,
             "mean {} var {} count {}", state.mean, state.var, state.count);
  state_ = state;
}

nlohmann::json RunningMeanStd::ToJson() const {
  return {{"mean", state_.mean}, {"var", state_.var}, {"count", state_.count}};
}

void RunningMeanStd::LoadJson(const nlohmann::json& j) {
  RunningMeanStdState s;
  for (const char* key : {"mean", "var", "count"}) {
    if (!j.is_object() || !j.contains(key) || !j.at(key).is_number()) {
      throw std::invalid_argument(std::string("running mean/std state: missing number '") + key +
                                  "'");
    }
  }
  s.mean = j.at("mean").get<double>();
  s.var = j.at("var").get<double>();
  s.count = j.at("count").get<double>();
  if (!(std::isfinite(s.mean) && std::isfinite(s.var) && s.var >= 0.0 && s.count > 0.0)) {
    throw std::invalid_argument("running mean/std state: invalid values " + j.dump());
  }
  state_ = s;
}

}  // namespace srmt::learner
