// Learning-rate schedules of Sample Factory: constant and adaptive-KL (per minibatch or per epoch).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace srmt::learner {

enum class LrSchedule { kConstant, kKlAdaptiveMinibatch, kKlAdaptiveEpoch };

// "constant", "kl_adaptive_minibatch", "kl_adaptive_epoch" (SF's --lr_schedule choices);
// throws std::invalid_argument otherwise.
LrSchedule ParseLrSchedule(std::string_view name);
std::string_view LrScheduleName(LrSchedule schedule);

struct LrSchedulerConfig {
  LrSchedule lr_schedule = LrSchedule::kKlAdaptiveMinibatch;
  double learning_rate = 0.00013;           // the initial lr
  double lr_schedule_kl_threshold = 0.008;  // SF default
  double lr_adaptive_min = 1e-6;            // SF default
  double lr_adaptive_max = 1e-2;            // SF default
  int64_t num_batches_per_epoch = 1;        // "recent" for kl_adaptive_epoch
};

// Sample Factory's learner LR schedule. The learner calls, per training iteration (SF _train):
//   BeginTrainingIteration();            // SF: recent_kls = []
//   for each epoch: for each minibatch: ...optimizer step...; AfterMinibatch(kl_mean);
//                   AfterEpoch();
// With the adaptive schedules, the mean of the recent KLs (the last one per minibatch; the
// last num_batches_per_epoch per epoch) moves lr:
//   mean_kl > 2 * threshold   -> lr = max(lr / 1.5, lr_adaptive_min)
//   mean_kl < 0.5 * threshold -> lr = min(lr * 1.5, lr_adaptive_max)
// Constant never changes lr. The initial lr is not clamped into [min, max] (as SF).
class LrScheduler {
 public:
  explicit LrScheduler(const LrSchedulerConfig& config);

  double lr() const { return lr_; }
  const LrSchedulerConfig& config() const { return config_; }
  const std::vector<double>& recent_kls() const { return recent_kls_; }

  void BeginTrainingIteration();
  // Records the minibatch's mean KL(pi_new || pi_behaviour) (measured before its optimizer
  // step, as SF) and, for kl_adaptive_minibatch, updates lr. Returns the new lr.
  double AfterMinibatch(double kl_divergence_mean);
  // For kl_adaptive_epoch, updates lr. Returns the new lr.
  double AfterEpoch();

  // {"lr_schedule":..,"lr":..,"recent_kls":[..]}; LoadJson throws std::invalid_argument on a
  // malformed state or a state of another schedule.
  nlohmann::json ToJson() const;
  void LoadJson(const nlohmann::json& j);

 private:
  double Update(size_t num_recent_kls);

  LrSchedulerConfig config_;
  double lr_;
  std::vector<double> recent_kls_;
};

// SF scales the lr of a step by the valid fraction of the whole experience batch so that a
// mostly invalid batch does not take full-size noisy steps:
//   lr * (experience_size - num_invalids) / experience_size   (lr itself when none invalid).
double masked_learning_rate(double lr, int64_t experience_size, int64_t num_invalids);

}  // namespace srmt::learner
