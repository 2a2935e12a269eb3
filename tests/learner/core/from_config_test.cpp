// The experiment config reaches the learner core's settings key by key.
#include "learner/core/from_config.hpp"

#include <gtest/gtest.h>

namespace srmt::learner {
namespace {

TEST(FromConfig, MapsEveryKey) {
  config::Config c;
  c.ppo.ppo_clip_ratio = 0.3;
  c.ppo.ppo_clip_value = 0.7;
  c.ppo.value_loss_coeff = 0.25;
  c.ppo.exploration_loss_coeff = 0.023;
  c.ppo.gamma = 0.9756;
  c.ppo.gae_lambda = 0.9;
  c.ppo.value_bootstrap = false;
  c.optimizer.lr_schedule = "kl_adaptive_epoch";
  c.optimizer.learning_rate = 0.00022;
  c.optimizer.lr_schedule_kl_threshold = 0.01;
  c.optimizer.lr_adaptive_min = 1e-5;
  c.optimizer.lr_adaptive_max = 1e-3;
  c.sampling.num_batches_per_epoch = 7;

  const PpoLossConfig loss = PpoLossConfigFrom(c);
  EXPECT_EQ(loss.ppo_clip_ratio, 0.3);
  EXPECT_EQ(loss.ppo_clip_value, 0.7);
  EXPECT_EQ(loss.value_loss_coeff, 0.25);
  EXPECT_EQ(loss.exploration_loss_coeff, 0.023);
  const AdvantagesConfig adv = AdvantagesConfigFrom(c);
  EXPECT_EQ(adv.gamma, 0.9756);
  EXPECT_EQ(adv.gae_lambda, 0.9);
  EXPECT_FALSE(adv.value_bootstrap);
  const LrSchedulerConfig lr = LrSchedulerConfigFrom(c);
  EXPECT_EQ(lr.lr_schedule, LrSchedule::kKlAdaptiveEpoch);
  EXPECT_EQ(lr.learning_rate, 0.00022);
  EXPECT_EQ(lr.lr_schedule_kl_threshold, 0.01);
  EXPECT_EQ(lr.lr_adaptive_min, 1e-5);
  EXPECT_EQ(lr.lr_adaptive_max, 1e-3);
  EXPECT_EQ(lr.num_batches_per_epoch, 7);
}

TEST(FromConfig, DefaultsAgree) {
  // The core's own defaults are the config's defaults.
  const config::Config c;
  const PpoLossConfig loss = PpoLossConfigFrom(c);
  const PpoLossConfig core_loss;
  EXPECT_EQ(loss.ppo_clip_ratio, core_loss.ppo_clip_ratio);
  EXPECT_EQ(loss.ppo_clip_value, core_loss.ppo_clip_value);
  EXPECT_EQ(loss.value_loss_coeff, core_loss.value_loss_coeff);
  EXPECT_EQ(loss.exploration_loss_coeff, core_loss.exploration_loss_coeff);
  const LrSchedulerConfig lr = LrSchedulerConfigFrom(c);
  const LrSchedulerConfig core_lr;
  EXPECT_EQ(lr.lr_schedule, core_lr.lr_schedule);
  EXPECT_EQ(lr.learning_rate, core_lr.learning_rate);
  EXPECT_EQ(lr.lr_schedule_kl_threshold, core_lr.lr_schedule_kl_threshold);
  EXPECT_EQ(lr.lr_adaptive_min, core_lr.lr_adaptive_min);
  EXPECT_EQ(lr.lr_adaptive_max, core_lr.lr_adaptive_max);
}

}  // namespace
}  // namespace srmt::learner
