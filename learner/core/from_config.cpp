// The learner core's settings taken from the experiment config (one place for the mapping).
#include "learner/core/from_config.hpp"

namespace srmt::learner {

PpoLossConfig PpoLossConfigFrom(const config::Config& config) {
  PpoLossConfig c;
  c.ppo_clip_ratio = config.ppo.ppo_clip_ratio;
  c.ppo_clip_value = config.ppo.ppo_clip_value;
  c.value_loss_coeff = config.ppo.value_loss_coeff;
  c.exploration_loss_coeff = config.ppo.exploration_loss_coeff;
  return c;
}

AdvantagesConfig AdvantagesConfigFrom(const config::Config& config) {
  AdvantagesConfig c;
  c.gamma = config.ppo.gamma;
  c.gae_lambda = config.ppo.gae_lambda;
  c.value_bootstrap = config.ppo.value_bootstrap;
  return c;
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
