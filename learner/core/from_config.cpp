// The learner core's settings taken from the experiment config (one place for the mapping).
#include "learner/core/from_config.hpp"

namespace srmt::learner {

PpoLossConfig PpoLossConfigFrom(const config::Config& config) {
  const config::PpoSection& p = config.ppo;
  return {.ppo_clip_ratio = p.ppo_clip_ratio,
          .ppo_clip_value = p.ppo_clip_value,
          .value_loss_coeff = p.value_loss_coeff,
          .exploration_loss_coeff = p.exploration_loss_coeff};
}

AdvantagesConfig AdvantagesConfigFrom(const config::Config& config) {
  const config::PpoSection& p = config.ppo;
  return {.gamma = p.gamma, .gae_lambda = p.gae_lambda, .value_bootstrap = p.value_bootstrap};
}

LrSchedulerConfig LrSchedulerConfigFrom(const config::Config& config) {
  LrSchedulerConfig c;
  c.lr_schedule = ParseLrSchedule(config.optimizer.lr_schedule);
  c.learning_rate = config.optimizer.learning_rate;
  c.lr_schedule_kl_threshold = config.optimizer.lr_schedule_kl_threshold;
  c.lr_adaptive_min = config.optimizer.lr_adaptive_min;
  c.lr_adaptive_max = config.optimizer.lr_adaptive_max;
  c.num_batches_per_epoch = config.sampling.num_batches_per_epoch;
  return c;
}

}  // namespace srmt::learner
