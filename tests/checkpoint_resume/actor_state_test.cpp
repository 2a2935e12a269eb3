// Actor state for exact resume: Rng, AgentMemory, EnvPool (rebuild + replay, and the
// replay check), RolloutWorker (a restored worker produces bitwise the same chunks; SaveState
// waits for a rollout in progress).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "actor/rollout_worker.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/rollout/in_process.hpp"
#include "common/model/agent_memory.hpp"
#include "env_server/env/env_pool.hpp"
#include "tests/checkpoint_resume/test_util.hpp"

namespace srmt::actor {
namespace {

using checkpoint::ByteReader;
using checkpoint::ByteWriter;
using checkpoint::CheckpointError;
using srmt::testing::ExpectSameChunk;
using srmt::testing::SameBytes;
using srmt::testing::TinyEpisodes;
using srmt::testing::TinyModel;

template <typename T>
std::vector<T> Vec(std::span<const T> s) {
  return {s.begin(), s.end()};
}

TEST(RngState, RoundTripContinuesTheStream) {
  util::Rng a(123);
  for (int i = 0; i < 10; ++i) a.Next();
  util::Rng b(999);
  b.set_state(a.state());
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.Next(), b.Next());
  EXPECT_THROW(b.set_state({0, 0, 0, 0}), std::invalid_argument);
}

TEST(AgentMemoryState, RoundTripAndSizeCheck) {
  model::AgentMemory a(2, 3, 4, 2);
  std::vector<float> mem(24), enc(24);
  for (size_t i = 0; i < mem.size(); ++i) mem[i] = 0.5f * float(i), enc[i] = -float(i) / 3.0f;
  a.Update(mem, enc);
  a.StartEpisode(1);
  ByteWriter w;
  a.SaveState(w);
  model::AgentMemory b(2, 3, 4, 2);
  ByteReader r(w.bytes(), "memory");
  b.LoadState(r);
  r.ExpectEnd();
  EXPECT_TRUE(SameBytes(Vec(a.memory()), Vec(b.memory())));
  EXPECT_TRUE(SameBytes(Vec(a.history()), Vec(b.history())));
  EXPECT_TRUE(SameBytes(Vec(a.first_step()), Vec(b.first_step())));
  model::AgentMemory other(2, 3, 4, 3);
  ByteReader r2(w.bytes(), "memory");
  EXPECT_THROW(other.LoadState(r2), CheckpointError);
}

// Steps `group` with actions from `rng` (several episode ends on 12-step episodes).
void StepRandomly(env::EnvPool& group, util::Rng& rng, int steps) {
  std::vector<int32_t> actions(size_t(group.num_envs() * group.num_agents()));
  for (int t = 0; t < steps; ++t) {
    for (auto& x : actions) x = int32_t(rng.Below(5));
    group.Step(actions);
  }
}

void ExpectSameOutputs(const env::EnvPool& a, const env::EnvPool& b) {
  EXPECT_TRUE(SameBytes(Vec(a.observations()), Vec(b.observations())));
  EXPECT_TRUE(SameBytes(Vec(a.rewards()), Vec(b.rewards())));
  EXPECT_TRUE(SameBytes(Vec(a.terminated()), Vec(b.terminated())));
  EXPECT_TRUE(SameBytes(Vec(a.truncated()), Vec(b.truncated())));
  EXPECT_TRUE(SameBytes(Vec(a.active()), Vec(b.active())));
  EXPECT_TRUE(SameBytes(Vec(a.episode_done()), Vec(b.episode_done())));
  EXPECT_TRUE(SameBytes(Vec(a.episodes()), Vec(b.episodes())));
  for (int i = 0; i < a.num_envs(); ++i) {
    EXPECT_EQ(a.episode_seed(i), b.episode_seed(i));
    EXPECT_EQ(a.last_metrics()[size_t(i)].soc, b.last_metrics()[size_t(i)].soc);
    EXPECT_EQ(a.last_metrics()[size_t(i)].csr, b.last_metrics()[size_t(i)].csr);
  }
}

TEST(EnvPoolState, RestoredGroupReplaysAndContinuesIdentically) {
  const auto source = TinyEpisodes(12);
  env::EnvPool a(env::PoolConfig{3, 1, 77, true}, source);
  util::Rng rng(5);
  StepRandomly(a, rng, 29);  // mid-episode, after two episode ends per env
  EXPECT_GT(a.episodes()[0], 0);
  ByteWriter w;
  a.SaveState(w);
  env::EnvPool b(env::PoolConfig{3, 1, 1234, true},
                 source);  // another seed: everything must come from the state
  ByteReader r(w.bytes(), "envs");
  b.LoadState(r);
  r.ExpectEnd();
  ExpectSameOutputs(a, b);
  util::Rng rng_a(9), rng_b(9);
  for (int t = 0; t < 40; ++t) {
    StepRandomly(a, rng_a, 1);
    StepRandomly(b, rng_b, 1);
    ExpectSameOutputs(a, b);
    for (int i = 0; i < a.num_envs(); ++i)
      ASSERT_EQ(a.env(i).metrics().goals_reached, b.env(i).metrics().goals_reached);
  }
}

// Two agents in an open 6x6 room (the Bottleneck's agent count and window).
class OpenRoom : public env::EpisodeSource {
 public:
  env::Episode Make(uint64_t seed) const override {
    env::Episode ep{env::Grid(6, 6), {}};
    ep.config.obs_radius = 2;
    ep.config.observation_type = env::ObservationType::kSrmt;
    ep.config.reward_type = env::RewardType::kDirectional;
    ep.config.max_episode_steps = 12;
    ep.config.seed = seed;
    ep.config.agents_xy = {{0, 0}, {5, 5}};
    ep.config.targets_xy = {{{5, 0}}, {{0, 5}}};
    return ep;
  }
};

TEST(EnvPoolState, StateThatDoesNotReplayIsRefused) {
  env::EnvPool a(env::PoolConfig{2, 1, 77, true}, TinyEpisodes(12, {3}));
  util::Rng rng(5);
  StepRandomly(a, rng, 5);
  ByteWriter w;
  a.SaveState(w);
  // Another map source (an open room): the same seeds make other episodes.
  env::EnvPool b(env::PoolConfig{2, 1, 77, true}, std::make_shared<OpenRoom>());
  const auto before = Vec(b.observations());
  ByteReader r(w.bytes(), "envs");
  try {
    b.LoadState(r);
    FAIL() << "a state of other maps was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("does not replay"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(SameBytes(before, Vec(b.observations())));  // unchanged
  env::EnvPool c(env::PoolConfig{3, 1, 77, true}, TinyEpisodes(12, {3}));
  ByteReader r2(w.bytes(), "envs");
  EXPECT_THROW(c.LoadState(r2), CheckpointError);  // another env count
  ByteReader r3(std::string_view(w.bytes()).substr(0, w.bytes().size() - 3), "envs");
  EXPECT_THROW(b.LoadState(r3), CheckpointError);  // truncated
}

struct WorkerRig {
  explicit WorkerRig(int64_t rollouts_per_version, uint64_t seed = 3, int inference_threads = 0) {
    RolloutWorkerConfig wc;
    wc.inference_threads = inference_threads;
    wc.num_envs = 2;
    wc.rollout = 4;
    wc.seed = seed;
    wc.rollouts_per_version = rollouts_per_version;
    worker = std::make_unique<RolloutWorker>(wc, TinyModel(), TinyEpisodes(10), &sink, &weights);
  }
  void Publish(int64_t version) {
    model::SrmtModel<float> m(TinyModel());
    m.InitWeights(uint64_t(100 + version));
    auto snap = std::make_shared<rollout::WeightsSnapshot>();
    snap->version = version;
    snap->params = m.params();
    weights.Publish(snap);
  }
  srmt::testing::CollectingSink sink;
  rollout::InProcessWeights weights;
  std::unique_ptr<RolloutWorker> worker;
};

// sampling.inference_threads splits a worker's rows into that many shares: the same count
// makes bitwise the same chunks; another count the same values up to rounding (the kernels'
// blocking follows the share's rows), which is why it is a config key, not a machine fact.
TEST(RolloutWorkerState, InferenceThreadsAreReproducible) {
  std::atomic<bool> stop{false};
  WorkerRig one(0, 3, 1), three(0, 3, 3), again(0, 3, 3);
  for (WorkerRig* w : {&one, &three, &again}) w->Publish(0);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(three.worker->CollectRollout(stop));
    ASSERT_TRUE(again.worker->CollectRollout(stop));
  }
  ASSERT_TRUE(one.worker->CollectRollout(stop));
  ASSERT_EQ(three.sink.chunks.size(), again.sink.chunks.size());
  ASSERT_FALSE(three.sink.chunks.empty());
  for (size_t i = 0; i < three.sink.chunks.size(); ++i)
    ExpectSameChunk(three.sink.chunks[i], again.sink.chunks[i]);
  // The first step of the first chunk: the same observations, so logits within rounding.
  const auto& a = one.sink.chunks.front().logits;
  const auto& b = three.sink.chunks.front().logits;
  ASSERT_EQ(a.size(), b.size());
  const size_t first_step = a.size() / size_t(one.sink.chunks.front().shape.rollout);
  for (size_t k = 0; k < first_step; ++k) EXPECT_NEAR(a[k], b[k], 1e-4f) << k;
}

void ExpectSameContinuation(int64_t rollouts_per_version) {
  std::atomic<bool> stop{false};
  WorkerRig a(rollouts_per_version);
  a.Publish(0);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(a.worker->CollectRollout(stop));
  ByteWriter w;
  a.worker->SaveState(w);
  WorkerRig b(rollouts_per_version, /*seed=*/999);
  ByteReader r(w.bytes(), "worker");
  b.worker->LoadState(r);
  r.ExpectEnd();
  EXPECT_EQ(b.worker->weights_version(), 0);
  EXPECT_EQ(b.worker->timings().agent_steps, a.worker->timings().agent_steps);
  a.sink.chunks.clear();
  if (rollouts_per_version > 0) {
    a.Publish(1);
    b.Publish(1);
  }                              // else both go on with version 0, which b has only from the state
  for (int i = 0; i < 3; ++i) {  // (synchronous: 3 rollouts per version)
    ASSERT_TRUE(a.worker->CollectRollout(stop));
    ASSERT_TRUE(b.worker->CollectRollout(stop));
  }
  ASSERT_EQ(a.sink.chunks.size(), b.sink.chunks.size());
  for (size_t i = 0; i < a.sink.chunks.size(); ++i)
    ExpectSameChunk(a.sink.chunks[i], b.sink.chunks[i]);
  EXPECT_EQ(a.worker->timings().agent_steps, b.worker->timings().agent_steps);
}

// Synchronous: the saved worker has used up its rollouts on version 0 and waits for 1.
TEST(RolloutWorkerState, SynchronousWorkerContinuesBitwise) { ExpectSameContinuation(3); }

// Asynchronous: the next rollout runs on the current weights, which the state then carries.
TEST(RolloutWorkerState, AsynchronousWorkerContinuesBitwise) { ExpectSameContinuation(0); }

// Blocks the worker inside a rollout (in Push) until released.
class GateSink : public rollout::ChunkSink {
 public:
  bool Push(rollout::TrajectoryChunk) override {
    entered.store(true);
    while (!open.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return true;
  }
  std::atomic<bool> entered{false}, open{false};
};

TEST(RolloutWorkerState, SaveStateWaitsForTheRolloutInProgress) {
  GateSink sink;
  rollout::InProcessWeights weights;
  RolloutWorkerConfig wc;
  wc.num_envs = 1;
  wc.rollout = 2;
  RolloutWorker worker(wc, TinyModel(), TinyEpisodes(10), &sink, &weights);
  auto snap = std::make_shared<rollout::WeightsSnapshot>();
  snap->version = 0;
  snap->params.assign(model::SrmtModel<float>(TinyModel()).params().size(), 0.0f);
  weights.Publish(snap);
  std::atomic<bool> stop{false};
  std::thread t([&] { worker.CollectRollout(stop); });
  while (!sink.entered.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  auto saved = std::async(std::launch::async, [&] {
    ByteWriter w;
    worker.SaveState(w);
    return w.Take();
  });
  EXPECT_EQ(saved.wait_for(std::chrono::milliseconds(150)), std::future_status::timeout);
  sink.open.store(true);
  t.join();
  const std::string state = saved.get();
  // The state is of after the rollout: its chunk counted.
  srmt::testing::CollectingSink sink2;
  RolloutWorker restored(wc, TinyModel(), TinyEpisodes(10), &sink2, &weights);
  ByteReader r(state, "worker");
  restored.LoadState(r);
  EXPECT_EQ(restored.timings().chunks, 1);
}

}  // namespace
}  // namespace srmt::actor
