// Adaptive-KL and constant learning-rate schedules: each threshold and bound, both variants.
#include "learner/core/lr_scheduler.hpp"

#include <gtest/gtest.h>

namespace srmt::learner {
namespace {

LrSchedulerConfig Config(LrSchedule schedule, double lr, int64_t batches = 1) {
  LrSchedulerConfig c;
  c.lr_schedule = schedule;
  c.learning_rate = lr;
  c.num_batches_per_epoch = batches;
  return c;  // threshold 0.008, min 1e-6, max 1e-2
}

TEST(LrScheduler, DefaultsAreSampleFactorys) {
  const LrSchedulerConfig c;
  EXPECT_EQ(c.lr_schedule_kl_threshold, 0.008);
  EXPECT_EQ(c.lr_adaptive_min, 1e-6);
  EXPECT_EQ(c.lr_adaptive_max, 1e-2);
}

TEST(LrScheduler, PerMinibatchThresholds) {
  LrScheduler s(Config(LrSchedule::kKlAdaptiveMinibatch, 1e-3));
  s.BeginTrainingIteration();
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.0161), 1e-3 / 1.5);  // > 2 x threshold
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.016), 1e-3 / 1.5);   // == 2 x threshold: unchanged
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.008), 1e-3 / 1.5);   // in band: unchanged
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.004), 1e-3 / 1.5);   // == 0.5 x threshold: unchanged
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.0039), 1e-3);        // < 0.5 x threshold
  // Only the last KL counts: a huge earlier KL does not matter.
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.0), 1.5e-3);
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 1.5e-3);  // the epoch hook does nothing for this variant
  EXPECT_EQ(s.recent_kls().size(), 6u);
}

TEST(LrScheduler, PerMinibatchBounds) {
  LrScheduler down(Config(LrSchedule::kKlAdaptiveMinibatch, 1.2e-6));
  EXPECT_DOUBLE_EQ(down.AfterMinibatch(1.0), 1e-6);  // 8e-7 clamped to lr_adaptive_min
  EXPECT_DOUBLE_EQ(down.AfterMinibatch(1.0), 1e-6);
  LrScheduler up(Config(LrSchedule::kKlAdaptiveMinibatch, 8e-3));
  EXPECT_DOUBLE_EQ(up.AfterMinibatch(0.0), 1e-2);  // 1.2e-2 clamped to lr_adaptive_max
  EXPECT_DOUBLE_EQ(up.AfterMinibatch(0.0), 1e-2);
}

TEST(LrScheduler, PerEpochUsesMeanOfTheEpochsMinibatches) {
  LrScheduler s(Config(LrSchedule::kKlAdaptiveEpoch, 1e-3, 3));
  s.BeginTrainingIteration();
  // Minibatches do not move lr in this variant.
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.1), 1e-3);
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.0), 1e-3);
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.0), 1e-3);
  // mean(0.1, 0, 0) = 0.0333 > 0.016
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 1e-3 / 1.5);
  // Second epoch of the same iteration: only its 3 KLs count (mean 0.003 < 0.004).
  s.AfterMinibatch(0.003);
  s.AfterMinibatch(0.002);
  s.AfterMinibatch(0.004);
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 1e-3);
  // Exactly at the thresholds nothing changes.
  s.AfterMinibatch(0.016);
  s.AfterMinibatch(0.016);
  s.AfterMinibatch(0.016);
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 1e-3);
  s.AfterMinibatch(0.004);
  s.AfterMinibatch(0.004);
  s.AfterMinibatch(0.004);
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 1e-3);
}

TEST(LrScheduler, PerEpochBoundsAndFewerKlsThanBatches) {
  LrScheduler s(Config(LrSchedule::kKlAdaptiveEpoch, 9e-3, 4));
  s.BeginTrainingIteration();
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 9e-3);  // no KL yet: SF's mean of [] is NaN, no change
  s.AfterMinibatch(0.001);                 // fewer than 4: the mean of those present
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 1e-2);  // 1.35e-2 clamped to max
  LrScheduler d(Config(LrSchedule::kKlAdaptiveEpoch, 1.1e-6, 2));
  d.AfterMinibatch(0.5);
  d.AfterMinibatch(0.5);
  EXPECT_DOUBLE_EQ(d.AfterEpoch(), 1e-6);
}

TEST(LrScheduler, BeginTrainingIterationForgetsKls) {
  LrScheduler s(Config(LrSchedule::kKlAdaptiveEpoch, 1e-3, 2));
  s.AfterMinibatch(1.0);
  s.AfterMinibatch(1.0);
  s.BeginTrainingIteration();
  EXPECT_TRUE(s.recent_kls().empty());
  s.AfterMinibatch(0.008);
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 1e-3);  // only the new KL counts
}

TEST(LrScheduler, ConstantNeverChanges) {
  LrScheduler s(Config(LrSchedule::kConstant, 2.2e-4));
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(10.0), 2.2e-4);
  EXPECT_DOUBLE_EQ(s.AfterMinibatch(0.0), 2.2e-4);
  EXPECT_DOUBLE_EQ(s.AfterEpoch(), 2.2e-4);
}

TEST(LrScheduler, StateRoundTrips) {
  LrScheduler s(Config(LrSchedule::kKlAdaptiveMinibatch, 1e-3));
  s.AfterMinibatch(0.5);
  s.AfterMinibatch(0.01);
  LrScheduler t(Config(LrSchedule::kKlAdaptiveMinibatch, 1e-3));
  t.LoadJson(nlohmann::json::parse(s.ToJson().dump()));
  EXPECT_EQ(t.lr(), s.lr());
  EXPECT_EQ(t.recent_kls(), s.recent_kls());
  LrScheduler other(Config(LrSchedule::kConstant, 1e-3));
  EXPECT_THROW(other.LoadJson(s.ToJson()), std::invalid_argument);
  EXPECT_THROW(t.LoadJson(nlohmann::json{{"lr", 1.0}}), std::invalid_argument);
}

TEST(LrScheduler, ParsesScheduleNames) {
  EXPECT_EQ(ParseLrSchedule("constant"), LrSchedule::kConstant);
  EXPECT_EQ(ParseLrSchedule("kl_adaptive_minibatch"), LrSchedule::kKlAdaptiveMinibatch);
  EXPECT_EQ(ParseLrSchedule("kl_adaptive_epoch"), LrSchedule::kKlAdaptiveEpoch);
  EXPECT_THROW(ParseLrSchedule("linear"), std::invalid_argument);
  for (auto s :
       {LrSchedule::kConstant, LrSchedule::kKlAdaptiveMinibatch, LrSchedule::kKlAdaptiveEpoch}) {
    EXPECT_EQ(ParseLrSchedule(LrScheduleName(s)), s);
  }
}

TEST(MaskedLearningRate, ScalesByValidFraction) {
  EXPECT_EQ(masked_learning_rate(1e-3, 100, 0), 1e-3);
  EXPECT_DOUBLE_EQ(masked_learning_rate(1e-3, 100, 25), 0.75e-3);
  EXPECT_ANY_THROW(masked_learning_rate(1e-3, 100, 101));
}

}  // namespace
}  // namespace srmt::learner
