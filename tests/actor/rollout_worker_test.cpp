// The rollout worker on tiny Bottleneck envs: chunk layout, the stored model inputs reproduce
// the behaviour policy exactly, memory / history / shared-memory snapshot contents, episode
// boundaries (first_step, dones, time-outs, valids), determinism for a fixed seed.
#include "actor/rollout_worker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "common/rollout/in_process.hpp"

namespace srmt::actor {
namespace {

// Keeps every chunk pushed.
using rollout::CollectingSink;

model::ModelConfig TinyModel() {
  model::ModelConfig m = model::Preset("bottleneck", model::CoreKind::kSrmt);
  m.history_len = 3;
  m.max_position_embeddings = 16;
  return m;
}

std::shared_ptr<const env::EpisodeSource> Episodes(int max_episode_steps,
                                                   std::vector<int> lengths) {
  env::EnvConfig base;
  base.obs_radius = 2;
  base.observation_type = env::ObservationType::kSrmt;
  base.reward_type = env::RewardType::kDirectional;
  base.max_episode_steps = max_episode_steps;
  return std::make_shared<env::BottleneckEpisodes>(std::move(lengths), base);
}

// Goals next to the starts on an open 4x4 map, so a random policy finishes often.
class AdjacentGoals : public env::EpisodeSource {
 public:
  env::Episode Make(uint64_t seed) const override {
    env::Episode ep{env::Grid(4, 4), {}};
    ep.config.obs_radius = 2;
    ep.config.collision_system = env::CollisionSystem::kBlockBoth;
    ep.config.on_target = env::OnTarget::kFinish;
    ep.config.observation_type = env::ObservationType::kSrmt;
    ep.config.reward_type = env::RewardType::kSparse;
    ep.config.max_episode_steps = 30;
    ep.config.seed = seed;
    ep.config.agents_xy = {{0, 0}, {3, 3}};
    ep.config.targets_xy = {{{0, 1}}, {{3, 2}}};
    return ep;
  }
};

struct Collected {
  std::vector<rollout::TrajectoryChunk> chunks;
  std::vector<float> params;
};

Collected Collect(uint64_t seed, int rollouts, int max_episode_steps = 12, int num_envs = 3,
                  std::shared_ptr<const env::EpisodeSource> source = nullptr) {
  const model::ModelConfig m = TinyModel();
  model::SrmtModel<float> init(m);
  init.InitWeights(5);
  rollout::InProcessWeights weights;
  auto snap = std::make_shared<rollout::WeightsSnapshot>();
  snap->version = 7;
  snap->params = init.params();
  weights.Publish(snap);
  CollectingSink sink;
  RolloutWorkerConfig wc;
  wc.worker_id = 4;
  wc.num_envs = num_envs;
  wc.rollout = 4;
  wc.seed = seed;
  RolloutWorker worker(wc, m, source ? source : Episodes(max_episode_steps, {3, 4}), &sink,
                       &weights);
  std::atomic<bool> stop{false};
  for (int i = 0; i < rollouts; ++i) EXPECT_TRUE(worker.CollectRollout(stop));
  EXPECT_EQ(worker.weights_version(), 7);
  const rollout::RolloutTimings tm = worker.timings();
  EXPECT_EQ(tm.agent_steps, int64_t(rollouts) * num_envs * 2 * 4);
  EXPECT_EQ(tm.chunks, int64_t(rollouts) * num_envs);
  return {std::move(sink.chunks), init.params()};
}

TEST(RolloutWorker, ChunkHeaderAndLayout) {
  const Collected run = Collect(11, 2);
  ASSERT_EQ(run.chunks.size(), 6u);
  for (size_t i = 0; i < run.chunks.size(); ++i) {
    const auto& c = run.chunks[i];
    c.CheckSizes();
    EXPECT_EQ(c.worker_id, 4);
    EXPECT_EQ(c.env_index, int(i % 3));
    EXPECT_EQ(c.sequence, int64_t(i));
    EXPECT_EQ(c.weights_version, 7);
    EXPECT_EQ(c.shape, (rollout::ChunkShape{4, 2, 3, 5, 16, 3, 5}));
  }
}

TEST(RolloutWorker, StoredInputsReproduceTheBehaviourPolicy) {
  const Collected run = Collect(12, 3);
  const model::ModelConfig m = TinyModel();
  model::SrmtModel<float> model(m);
  model.params() = run.params;
  const int T = 4, A = 2, H = m.hidden_size, L = m.history_len, N = 5, O = 75;
  int first_steps = 0, memory_steps = 0;
  for (const auto& c : run.chunks) {
    for (int t = 0; t < T; ++t) {
      // Step t of this env alone (other row counts block the kernels differently, hence the
      // tolerance on model outputs): rows = agents, one shared-memory set (the snapshot).
      std::vector<int32_t> group(A, 0);
      model::StepBatch<float> b{A,
                                c.obs.data() + t * A * O,
                                c.shared_memory.data() + t * A * H,  // own memory: own row
                                c.history.data() + t * A * L * H,
                                c.first_step.data() + t * A,
                                c.shared_memory.data() + t * A * H,
                                1,
                                A,
                                group.data()};
      std::vector<float> logits(A * N), value(A), new_memory(A * H), encoding(A * H);
      model.Infer(b, {logits.data(), value.data(), new_memory.data(), encoding.data()});
      for (int a = 0; a < A; ++a) {
        const int k = t * A + a;
        for (int n = 0; n < N; ++n)
          EXPECT_NEAR(logits[a * N + n], c.logits[k * N + n], 1e-5) << "t " << t << " a " << a;
        EXPECT_NEAR(value[a], c.values[k], 1e-5);
        double z = 0.0;
        for (int n = 0; n < N; ++n) z += std::exp(double(c.logits[k * N + n]));
        EXPECT_NEAR(c.log_probs[k], c.logits[k * N + c.actions[k]] - std::log(z), 1e-5);
        const int next = (t + 1) * A + a;
        if (c.first_step[k]) {
          ++first_steps;
          for (int h = 0; h < H; ++h) EXPECT_EQ(c.shared_memory[k * H + h], 0.0f);
          for (int h = 0; h < L * H; ++h) EXPECT_EQ(c.history[k * L * H + h], 0.0f);
        }
        if (!c.first_step[next]) {
          ++memory_steps;
          // Next step's memory is this step's new memory; the history FIFO moved by one and
          // took this step's encoder output.
          for (int h = 0; h < H; ++h) {
            // The shared-memory snapshot is every agent's memory of this env at this step.
            EXPECT_NEAR(c.shared_memory[next * H + h], new_memory[a * H + h], 1e-5);
            EXPECT_NEAR(c.history[(next * L + L - 1) * H + h], encoding[a * H + h], 1e-5);
          }
          for (int l = 0; l + 1 < L; ++l)
            for (int h = 0; h < H; ++h)
              EXPECT_EQ(c.history[(next * L + l) * H + h], c.history[(k * L + l + 1) * H + h]);
        } else {
          EXPECT_EQ(c.dones[k], 1) << "a new episode follows only a done";
        }
      }
    }
  }
  EXPECT_GT(first_steps, 0);
  EXPECT_GT(memory_steps, 0);
}

TEST(RolloutWorker, ConsecutiveChunksOfAnEnvJoinAtTheBootstrapStep) {
  const Collected run = Collect(13, 3);
  const int E = 3, T = 4, A = 2, O = 75, H = 16, L = 3;
  for (size_t i = 0; i + E < run.chunks.size(); ++i) {
    const auto& a = run.chunks[i];
    const auto& b = run.chunks[i + E];
    ASSERT_EQ(a.env_index, b.env_index);
    for (int x = 0; x < A * O; ++x) EXPECT_EQ(a.obs[T * A * O + x], b.obs[x]);
    for (int x = 0; x < A * H; ++x) EXPECT_EQ(a.shared_memory[T * A * H + x], b.shared_memory[x]);
    for (int x = 0; x < A * L * H; ++x) EXPECT_EQ(a.history[T * A * L * H + x], b.history[x]);
    for (int x = 0; x < A; ++x) EXPECT_EQ(a.first_step[T * A + x], b.first_step[x]);
  }
}

TEST(RolloutWorker, EpisodeBoundariesOnTimeOut) {
  // Corridor 4 cannot be crossed in 5 steps: every episode times out after 5 steps.
  const model::ModelConfig m = TinyModel();
  model::SrmtModel<float> init(m);
  init.InitWeights(1);
  rollout::InProcessWeights weights;
  auto snap = std::make_shared<rollout::WeightsSnapshot>();
  snap->params = init.params();
  weights.Publish(snap);
  CollectingSink sink;
  RolloutWorkerConfig wc;
  wc.num_envs = 1;
  wc.rollout = 4;
  wc.seed = 3;
  wc.reward_scale = 2.0;
  RolloutWorker worker(wc, m, Episodes(5, {4}), &sink, &weights);
  std::atomic<bool> stop{false};
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(worker.CollectRollout(stop));
  // Global step s (0-based) of env 0: episodes cover steps [5j, 5j + 5).
  for (int s = 0; s < 20; ++s) {
    const auto& c = sink.chunks[size_t(s / 4)];
    const int t = s % 4;
    for (int a = 0; a < 2; ++a) {
      const int k = t * 2 + a;
      EXPECT_EQ(c.first_step[k], s % 5 == 0 ? 1 : 0) << "step " << s;
      EXPECT_EQ(c.time_outs[k], s % 5 == 4 ? 1 : 0) << "step " << s;
      EXPECT_EQ(c.dones[k], s % 5 == 4 ? 1 : 0) << "step " << s;
      EXPECT_EQ(c.valids[k], 1);
      // Directional reward 0.005 per step on the path, scaled by 2; no goal reached.
      EXPECT_TRUE(c.rewards[k] == 0.0f || std::abs(c.rewards[k] - 0.01f) < 1e-7f) << c.rewards[k];
    }
  }
  EXPECT_EQ(worker.DrainEpisodes().size(), 4u);
  EXPECT_TRUE(worker.DrainEpisodes().empty());
}

TEST(RolloutWorker, AgentsThatFinishedAreInvalidUntilTheEpisodeEnds) {
  const Collected run = Collect(21, 40, 0, /*num_envs=*/2, std::make_shared<AdjacentGoals>());
  int finished_then_invalid = 0;
  const int E = 2, T = 4, A = 2;
  for (int e = 0; e < E; ++e) {
    std::vector<int> state(A, 0);  // 0 acting, 1 finished in this episode
    for (size_t i = size_t(e); i < run.chunks.size(); i += E) {
      const auto& c = run.chunks[i];
      for (int t = 0; t < T; ++t) {
        if (c.first_step[t * A]) std::fill(state.begin(), state.end(), 0);
        for (int a = 0; a < A; ++a) {
          const int k = t * A + a;
          EXPECT_EQ(c.valids[k], state[a] == 0 ? 1 : 0);
          if (state[a] == 1) ++finished_then_invalid;
          if (c.valids[k] && c.dones[k] && !c.time_outs[k]) {
            EXPECT_GE(c.rewards[k], 1.0f);  // the goal reward
            state[a] = 1;
          }
        }
      }
    }
  }
  EXPECT_GT(finished_then_invalid, 0) << "no agent finished before the other: weak test";
}

TEST(RolloutWorker, DeterministicForAFixedSeed) {
  const Collected a = Collect(99, 3), b = Collect(99, 3), c = Collect(100, 3);
  ASSERT_EQ(a.chunks.size(), b.chunks.size());
  bool any_difference = false;
  for (size_t i = 0; i < a.chunks.size(); ++i) {
    EXPECT_EQ(a.chunks[i].obs, b.chunks[i].obs);
    EXPECT_EQ(a.chunks[i].actions, b.chunks[i].actions);
    EXPECT_EQ(a.chunks[i].logits, b.chunks[i].logits);
    EXPECT_EQ(a.chunks[i].shared_memory, b.chunks[i].shared_memory);
    EXPECT_EQ(a.chunks[i].rewards, b.chunks[i].rewards);
    any_difference |=
        a.chunks[i].obs != c.chunks[i].obs || a.chunks[i].actions != c.chunks[i].actions;
  }
  EXPECT_TRUE(any_difference);
}

}  // namespace
}  // namespace srmt::actor
