// PpoLearner: policy-lag drops, batch formation, versioning, and that an update moves the
// policy towards advantageous actions on real chunks from a rollout worker.
#include "learner/trainer/ppo_learner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "actor/rollout_worker.hpp"
#include "common/rollout/in_process.hpp"

namespace srmt::learner {
namespace {

using rollout::CollectingSink;

PpoLearnerConfig SmallConfig() {
  PpoLearnerConfig c;
  c.batch_size = 64;
  c.num_batches_per_epoch = 2;  // experience = 128 samples = 8 chunks of 8 steps x 2 agents
  c.lr.learning_rate = 1e-3;
  c.lr.lr_schedule = LrSchedule::kConstant;
  c.advantages.gamma = 0.97;
  c.advantages.value_bootstrap = true;
  return c;
}

std::vector<rollout::TrajectoryChunk> Chunks(const PpoLearner& learner, int rollouts,
                                             uint64_t seed) {
  rollout::InProcessWeights weights;
  auto snap = std::make_shared<rollout::WeightsSnapshot>();
  snap->version = learner.version();
  snap->params = learner.model().params();
  weights.Publish(snap);
  env::EnvConfig base;
  base.obs_radius = 2;
  base.observation_type = env::ObservationType::kSrmt;
  base.reward_type = env::RewardType::kDirectional;
  base.max_episode_steps = 30;
  auto episodes = std::make_shared<env::BottleneckEpisodes>(std::vector<int>{3}, base);
  CollectingSink sink;
  actor::RolloutWorkerConfig wc;
  wc.num_envs = 4;
  wc.rollout = 8;
  wc.seed = seed;
  actor::RolloutWorker w(wc, learner.model().config(), episodes, &sink, &weights);
  std::atomic<bool> stop{false};
  for (int i = 0; i < rollouts; ++i) EXPECT_TRUE(w.CollectRollout(stop));
  return std::move(sink.chunks);
}

TEST(PpoLearner, FormsBatchesTrainsAndVersions) {
  PpoLearner learner(model::Preset("bottleneck"), SmallConfig());
  EXPECT_EQ(learner.version(), 0);
  auto chunks = Chunks(learner, 2, 1);  // 8 chunks = 128 samples
  ASSERT_EQ(chunks.size(), 8u);
  const std::vector<float> before = learner.model().params();
  for (size_t i = 0; i < chunks.size(); ++i) {
    EXPECT_FALSE(learner.Ready());
    EXPECT_TRUE(learner.Add(chunks[i]));
  }
  EXPECT_TRUE(learner.Ready());
  const TrainStats st = learner.Train();
  EXPECT_EQ(st.version, 1);
  EXPECT_EQ(learner.version(), 1);
  EXPECT_EQ(st.samples, 128);
  EXPECT_GT(st.valid_samples, 0);
  EXPECT_TRUE(std::isfinite(st.loss.loss));
  EXPECT_NEAR(st.lr, 1e-3, 1e-12);
  EXPECT_EQ(learner.held_samples(), 0);
  EXPECT_NE(learner.model().params(), before);
}

// sampling.learner_chunk_rows reaches the model's TrainStep: the same value trains bitwise the
// same weights, another one the same weights up to the rounding of the chunks' gradient sums.
TEST(PpoLearner, ChunkRowsAreReproducibleAndOnlyRound) {
  auto train = [](int64_t chunk_rows) {
    PpoLearnerConfig cfg = SmallConfig();
    cfg.dropout = false;
    cfg.chunk_rows = chunk_rows;
    PpoLearner learner(model::Preset("bottleneck"), cfg);
    for (const auto& c : Chunks(learner, 2, 1)) EXPECT_TRUE(learner.Add(c));
    learner.Train();
    return learner.model().params();
  };
  const std::vector<float> whole = train(0), small = train(16), again = train(16);
  EXPECT_EQ(small, again);
  EXPECT_NE(small, whole);  // four chunks per minibatch instead of one: other sums
  ASSERT_EQ(small.size(), whole.size());
  float worst = 0.f;
  for (size_t i = 0; i < small.size(); ++i) worst = std::max(worst, std::abs(small[i] - whole[i]));
  EXPECT_LT(worst, 1e-5f);
}

TEST(PpoLearner, FirstMinibatchReproducesTheBehaviourPolicy) {
  // One minibatch on the behaviour weights without dropout: the learner's layout of obs,
  // memory, history, first_step and (compacted) shared memory must give back the logits the
  // actor acted on, so the ratio is 1 and the KL 0.
  PpoLearnerConfig cfg = SmallConfig();
  cfg.batch_size = 128;
  cfg.num_batches_per_epoch = 1;
  cfg.dropout = false;
  PpoLearner learner(model::Preset("bottleneck"), cfg);
  for (const auto& c : Chunks(learner, 2, 8)) learner.Add(c);
  const TrainStats st = learner.Train();
  EXPECT_LT(st.loss.kl_divergence_max, 1e-6);
  EXPECT_NEAR(st.loss.ratio_min, 1.0, 1e-4);
  EXPECT_NEAR(st.loss.ratio_max, 1.0, 1e-4);
  EXPECT_EQ(st.loss.fraction_clipped, 0.0);
}

TEST(PpoLearner, DropsChunksPastMaxPolicyLag) {
  PpoLearnerConfig cfg = SmallConfig();
  cfg.max_policy_lag = 1;
  PpoLearner learner(model::Preset("bottleneck"), cfg);
  auto old_chunks = Chunks(learner, 3, 2);  // version 0, 12 chunks
  for (size_t i = 0; i < 8; ++i) learner.Add(old_chunks[i]);
  learner.Train();  // now version 1: version-0 chunks are 1 version old = dropped
  EXPECT_FALSE(learner.Add(old_chunks[8]));
  EXPECT_EQ(learner.dropped_chunks(), 1);
  EXPECT_EQ(learner.dropped_samples(), 16);
  auto fresh = Chunks(learner, 1, 3);
  EXPECT_TRUE(learner.Add(fresh[0]));

  PpoLearnerConfig lag2 = SmallConfig();
  lag2.max_policy_lag = 2;
  PpoLearner tolerant(model::Preset("bottleneck"), lag2);
  auto c0 = Chunks(tolerant, 3, 4);
  for (size_t i = 0; i < 8; ++i) tolerant.Add(c0[i]);
  tolerant.Train();
  EXPECT_TRUE(tolerant.Add(c0[8]));  // lag 1 < 2 kept
  EXPECT_EQ(tolerant.dropped_chunks(), 0);
}

TEST(PpoLearner, RejectsAnExperienceSizeThatChunksCannotFill) {
  PpoLearnerConfig cfg = SmallConfig();
  cfg.batch_size = 60;  // 120 samples is not a multiple of 16
  PpoLearner learner(model::Preset("bottleneck"), cfg);
  auto chunks = Chunks(learner, 1, 5);
  EXPECT_THROW(learner.Add(chunks[0]), std::invalid_argument);
}

TEST(PpoLearner, RepeatedUpdatesLowerThePolicyLossOnFixedExperience) {
  // On a fixed experience, PPO steps must raise the clipped surrogate (lower policy loss):
  // a wrong gradient sign or a broken row layout would not.
  PpoLearnerConfig cfg = SmallConfig();
  cfg.dropout = false;
  cfg.max_policy_lag = 100;
  PpoLearner learner(model::Preset("bottleneck"), cfg);
  auto chunks = Chunks(learner, 2, 6);
  double first_policy_loss = 0.0, last_policy_loss = 0.0;
  for (int it = 0; it < 6; ++it) {
    for (const auto& c : chunks) learner.Add(c);
    const TrainStats st = learner.Train();
    if (it == 0) first_policy_loss = st.loss.policy_loss;
    last_policy_loss = st.loss.policy_loss;
  }
  EXPECT_LT(last_policy_loss, first_policy_loss);
}

}  // namespace
}  // namespace srmt::learner

namespace srmt::learner {
namespace {

bool AllFinite(const std::vector<float>& v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

// Finite but extreme chunks (an actor gone wrong: rewards 3e38, observations 3e38) are refused
// by Add and counted; they never reach an update.
TEST(PpoLearner, RefusesChunksWithValuesOutOfRange) {
  PpoLearner learner(model::Preset("bottleneck"), SmallConfig());
  const auto honest = Chunks(learner, 2, 1);
  int64_t refused = 0;
  const auto poisoned = [&](auto corrupt) {
    auto c = honest[0];
    corrupt(c);
    EXPECT_FALSE(learner.Add(std::move(c)));
    EXPECT_EQ(learner.refused_chunks(), ++refused);
    EXPECT_EQ(learner.held_samples(), 0);
  };
  poisoned([](auto& c) { c.rewards[3] = 3e38f; });
  EXPECT_NE(learner.last_refusal().find("rewards[3] = 3e+38"), std::string::npos)
      << learner.last_refusal();
  poisoned([](auto& c) { c.obs[0] = 3e38f; });
  poisoned([](auto& c) { c.values[1] = -3e38f; });
  poisoned([](auto& c) { c.log_probs[2] = -3e38f; });
  poisoned([](auto& c) { c.shared_memory[5] = std::nanf(""); });
  EXPECT_EQ(learner.dropped_chunks(), 0);
}

// An update whose loss or gradients are not finite (here: weights that overflow the forward
// pass) is refused whole: weights, version and returns statistics stay, and the learner says
// what was not finite.
TEST(PpoLearner, RefusesAnUpdateThatIsNotFinite) {
  PpoLearner learner(model::Preset("bottleneck"), SmallConfig());
  const auto honest = Chunks(learner, 2, 1);
  PpoLearnerState state = learner.ExportState();
  std::fill(state.params.begin(), state.params.end(), 1e30f);  // finite, but x * 1e30 ... overflows
  learner.ImportState(state);
  const std::vector<float> before = learner.model().params();
  for (auto c : honest) ASSERT_TRUE(learner.Add(std::move(c)));
  const TrainStats st = learner.Train();
  EXPECT_TRUE(st.refused);
  EXPECT_FALSE(st.refusal.empty());
  EXPECT_EQ(st.version, 0);
  EXPECT_EQ(learner.version(), 0);
  EXPECT_EQ(learner.model().params(), before);  // bit for bit
  EXPECT_EQ(learner.held_samples(), 0);
  // An honest learner on the same chunks trains.
  PpoLearner good(model::Preset("bottleneck"), SmallConfig());
  for (auto c : honest) ASSERT_TRUE(good.Add(std::move(c)));
  const TrainStats ok = good.Train();
  EXPECT_FALSE(ok.refused);
  EXPECT_EQ(ok.skipped_minibatches, 0);
  EXPECT_EQ(ok.version, 1);
  EXPECT_TRUE(AllFinite(good.model().params()));
}

// An update that would leave weights non-finite or beyond model::kMaxAbsWeight (an exploding
// step: here a learning rate of 1e30, which the config refuses but a program could set) is
// refused whole: weights, Adam's moments and step, and the version stay as they were.
TEST(PpoLearner, RefusesAnUpdateThatExplodesTheWeights) {
  PpoLearnerConfig config = SmallConfig();
  config.lr.learning_rate = 1e30;
  PpoLearner learner(model::Preset("bottleneck"), config);
  const auto chunks = Chunks(learner, 2, 1);
  const PpoLearnerState before = learner.ExportState();
  for (auto c : chunks) ASSERT_TRUE(learner.Add(std::move(c)));
  const TrainStats st = learner.Train();
  EXPECT_TRUE(st.refused);
  EXPECT_NE(st.refusal.find("non-finite or beyond +-1e+06 after the update"), std::string::npos)
      << st.refusal;
  const PpoLearnerState after = learner.ExportState();
  EXPECT_EQ(after.params, before.params);  // bit for bit
  EXPECT_EQ(after.adam_m, before.adam_m);
  EXPECT_EQ(after.adam_v, before.adam_v);
  EXPECT_EQ(after.adam_step, before.adam_step);
  EXPECT_EQ(learner.version(), 0);
}

// A stop flag raised during an update interrupts it between two minibatches, long before the
// update would end, and undoes what its first minibatches applied: the state is the one before
// the update bit for bit (weights, Adam, scheduler, normaliser, generator), the version too.
// The next update, the flag down again, is the one an uninterrupted learner makes.
TEST(PpoLearner, AStopDuringAnUpdateEndsItAndUndoesIt) {
  PpoLearnerConfig config = SmallConfig();
  config.num_epochs = 4000;  // long enough to be caught in the middle (seconds)
  PpoLearner learner(model::Preset("bottleneck"), config);
  const auto chunks = Chunks(learner, 2, 1);
  std::atomic<bool> stop{false};
  learner.set_stop(&stop);
  const PpoLearnerState before = learner.ExportState();
  for (auto c : chunks) ASSERT_TRUE(learner.Add(c));
  std::thread raise([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop.store(true);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const TrainStats st = learner.Train();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  raise.join();
  EXPECT_TRUE(st.interrupted);
  EXPECT_TRUE(st.refused);
  EXPECT_LT(seconds, 1.0) << "the stop waited for the update";
  const PpoLearnerState after = learner.ExportState();
  EXPECT_EQ(after.params, before.params);
  EXPECT_EQ(after.adam_m, before.adam_m);
  EXPECT_EQ(after.adam_v, before.adam_v);
  EXPECT_EQ(after.adam_step, before.adam_step);
  EXPECT_EQ(after.scheduler, before.scheduler);
  EXPECT_EQ(after.rng, before.rng);
  EXPECT_EQ(learner.version(), 0);
  // Flag down: the same chunks give the update an uninterrupted twin makes, bit for bit.
  stop.store(false);
  config.num_epochs = 1;
  PpoLearner one(model::Preset("bottleneck"), config);
  PpoLearner one_twin(model::Preset("bottleneck"), config);
  one.set_stop(&stop);
  stop.store(true);
  for (auto c : chunks) ASSERT_TRUE(one.Add(c));
  EXPECT_TRUE(one.Train().interrupted);  // flag up before the first minibatch
  stop.store(false);
  for (auto c : chunks) {
    ASSERT_TRUE(one.Add(c));
    ASSERT_TRUE(one_twin.Add(c));
  }
  EXPECT_EQ(one.Train().version, 1);
  EXPECT_EQ(one_twin.Train().version, 1);
  EXPECT_EQ(one.model().params(), one_twin.model().params());
}

}  // namespace
}  // namespace srmt::learner
