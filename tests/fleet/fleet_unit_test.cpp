// The fleet's plain parts: chunk validation (every fault kind refused, a sound chunk passes),
// the chunk <-> message conversion, and episodes on the metrics topic.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/rollout/chunk_message.hpp"
#include "common/rollout/episode_message.hpp"
#include "learner/dds/chunk_validation.hpp"
#include "learner/fleet/deaf_watch.hpp"

namespace srmt::learner {
namespace {

ChunkExpectation Expectation() {
  // The Bottleneck model: T 8, A 2, 3x5x5 observations, H 16, L 8, N 5.
  return {"exp", {8, 2, 3, 5, 16, 8, 5}};
}

// A sound chunk of the expectation's shape with distinct values in every array.
rollout::TrajectoryChunk SoundChunk() {
  rollout::TrajectoryChunk c;
  c.Allocate(Expectation().shape);
  c.worker_id = 3;
  c.env_index = 1;
  c.sequence = 17;
  c.weights_version = 4;
  for (size_t i = 0; i < c.obs.size(); ++i) c.obs[i] = float(i % 3) - 1.0f;
  for (size_t i = 0; i < c.history.size(); ++i) c.history[i] = -0.001f * float(i);
  for (size_t i = 0; i < c.shared_memory.size(); ++i) c.shared_memory[i] = 0.01f * float(i);
  for (size_t i = 0; i < c.actions.size(); ++i) c.actions[i] = int32_t(i % 5);
  for (size_t i = 0; i < c.log_probs.size(); ++i) c.log_probs[i] = -1.6f;
  for (size_t i = 0; i < c.logits.size(); ++i) c.logits[i] = float(i % 7);
  for (size_t i = 0; i < c.rewards.size(); ++i) c.rewards[i] = 0.005f;
  for (size_t i = 0; i < c.valids.size(); ++i) c.valids[i] = 1;
  c.dones.back() = 1;
  c.first_step[0] = 1;
  return c;
}

transport::TrajectoryMessage SoundMessage() { return rollout::ToMessage(SoundChunk(), "exp", 9); }

TEST(ChunkValidation, SoundChunkPasses) {
  const ChunkVerdict v = ValidateChunk(SoundMessage(), Expectation(), 4);
  EXPECT_TRUE(v.ok()) << ChunkFaultName(v.fault) << ": " << v.detail;
  EXPECT_TRUE(ValidateChunk(SoundMessage(), Expectation(), 100).ok());  // old weights are fine
}

struct Case {
  const char* what;
  ChunkFault fault;
  void (*corrupt)(transport::TrajectoryMessage&);
};

TEST(ChunkValidation, EveryFaultIsRefusedWithItsReason) {
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const Case cases[] = {
      {"other experiment", ChunkFault::kExperiment, [](auto& m) { m.experiment = "other"; }},
      {"empty experiment", ChunkFault::kExperiment, [](auto& m) { m.experiment.clear(); }},
      {"negative worker", ChunkFault::kHeader, [](auto& m) { m.worker_id = -1; }},
      {"negative version", ChunkFault::kHeader, [](auto& m) { m.weights_version = -5; }},
      {"env too large", ChunkFault::kHeader, [](auto& m) { m.env_id = 1 << 20; }},
      {"rollout", ChunkFault::kShape, [](auto& m) { m.rollout = 16; }},
      {"agents", ChunkFault::kShape, [](auto& m) { m.num_agents = 1 << 30; }},
      {"obs shape rank", ChunkFault::kShape, [](auto& m) { m.obs_shape = {75}; }},
      {"obs shape", ChunkFault::kShape,
       [](auto& m) {
         m.obs_shape = {3, 11, 11};
       }},
      {"hidden", ChunkFault::kShape, [](auto& m) { m.hidden_size = 512; }},
      {"history", ChunkFault::kShape, [](auto& m) { m.history_len = 0; }},
      {"shared memory", ChunkFault::kShape, [](auto& m) { m.shared_memory_size = 3; }},
      {"actions count", ChunkFault::kShape, [](auto& m) { m.num_actions = 6; }},
      {"short observations", ChunkFault::kSize, [](auto& m) { m.observations.pop_back(); }},
      {"long history", ChunkFault::kSize, [](auto& m) { m.history.push_back(0); }},
      {"empty shared memory", ChunkFault::kSize, [](auto& m) { m.shared_memory.clear(); }},
      {"short shared memory", ChunkFault::kSize, [](auto& m) { m.shared_memory.resize(3); }},
      {"short first_step", ChunkFault::kSize, [](auto& m) { m.first_step.pop_back(); }},
      {"long actions", ChunkFault::kSize, [](auto& m) { m.actions.push_back(0); }},
      {"short logits", ChunkFault::kSize, [](auto& m) { m.logits.pop_back(); }},
      {"short valids", ChunkFault::kSize, [](auto& m) { m.valids.clear(); }},
      {"done flag 2", ChunkFault::kFlag, [](auto& m) { m.dones[3] = 2; }},
      {"valid flag 255", ChunkFault::kFlag, [](auto& m) { m.valids[0] = 255; }},
      {"first_step flag", ChunkFault::kFlag, [](auto& m) { m.first_step.back() = 7; }},
      {"action 5", ChunkFault::kAction, [](auto& m) { m.actions[2] = 5; }},
      {"action -1", ChunkFault::kAction, [](auto& m) { m.actions[0] = -1; }},
      {"NaN observation", ChunkFault::kNonFinite, [](auto& m) { m.observations[40] = kNan; }},
      {"inf memory", ChunkFault::kNonFinite, [](auto& m) { m.shared_memory[1] = kInf; }},
      {"NaN history", ChunkFault::kNonFinite, [](auto& m) { m.history.back() = kNan; }},
      {"-inf reward", ChunkFault::kNonFinite, [](auto& m) { m.rewards[5] = -kInf; }},
      {"NaN value", ChunkFault::kNonFinite, [](auto& m) { m.values[0] = kNan; }},
      {"NaN logit", ChunkFault::kNonFinite, [](auto& m) { m.logits[9] = kNan; }},
      {"NaN log-prob", ChunkFault::kNonFinite, [](auto& m) { m.log_probs[1] = kNan; }},
      {"positive log-prob", ChunkFault::kLogProb, [](auto& m) { m.log_probs[4] = 0.5f; }},
      {"reward 3e38", ChunkFault::kRange, [](auto& m) { m.rewards[2] = 3e38f; }},
      {"value -3e38", ChunkFault::kRange, [](auto& m) { m.values[1] = -3e38f; }},
      {"log-prob -3e38", ChunkFault::kRange, [](auto& m) { m.log_probs[3] = -3e38f; }},
      {"observation 3e38", ChunkFault::kRange, [](auto& m) { m.observations[7] = 3e38f; }},
      {"memory 1e30", ChunkFault::kRange, [](auto& m) { m.shared_memory[0] = 1e30f; }},
      {"logit -1e20", ChunkFault::kRange, [](auto& m) { m.logits[2] = -1e20f; }},
      {"future weights", ChunkFault::kFutureVersion, [](auto& m) { m.weights_version = 5; }},
  };
  for (const Case& k : cases) {
    transport::TrajectoryMessage m = SoundMessage();
    k.corrupt(m);
    const ChunkVerdict v = ValidateChunk(m, Expectation(), 4);
    EXPECT_EQ(v.fault, k.fault) << k.what << ": got " << ChunkFaultName(v.fault) << " (" << v.detail
                                << ")";
    EXPECT_FALSE(v.detail.empty()) << k.what;
  }
}

TEST(ChunkValidation, LearnerBeforeItsFirstVersionRefusesEverything) {
  transport::TrajectoryMessage m = SoundMessage();
  m.weights_version = 0;
  EXPECT_EQ(ValidateChunk(m, Expectation(), -1).fault, ChunkFault::kFutureVersion);
  EXPECT_TRUE(ValidateChunk(m, Expectation(), 0).ok());
}

TEST(ChunkMessage, RoundTripKeepsEveryFieldAndNumbersPerEnv) {
  const rollout::TrajectoryChunk c = SoundChunk();
  transport::TrajectoryMessage m = rollout::ToMessage(rollout::TrajectoryChunk(c), "exp", 9);
  EXPECT_EQ(m.experiment, "exp");
  EXPECT_EQ(m.sequence_number, 9);
  EXPECT_EQ(m.env_id, 1);
  EXPECT_EQ(m.obs_shape, (std::vector<int32_t>{3, 5, 5}));
  EXPECT_EQ(m.shared_memory_size, 2);
  const rollout::TrajectoryChunk back = rollout::FromMessage(std::move(m));
  EXPECT_EQ(back.shape, c.shape);
  EXPECT_EQ(back.worker_id, c.worker_id);
  EXPECT_EQ(back.env_index, c.env_index);
  EXPECT_EQ(back.sequence, 9 * rollout::kMaxEnvsPerWorker + 1);  // (sequence, env) order
  EXPECT_EQ(back.weights_version, c.weights_version);
  EXPECT_EQ(back.obs, c.obs);
  EXPECT_EQ(back.history, c.history);
  EXPECT_EQ(back.shared_memory, c.shared_memory);
  EXPECT_EQ(back.first_step, c.first_step);
  EXPECT_EQ(back.actions, c.actions);
  EXPECT_EQ(back.log_probs, c.log_probs);
  EXPECT_EQ(back.logits, c.logits);
  EXPECT_EQ(back.values, c.values);
  EXPECT_EQ(back.rewards, c.rewards);
  EXPECT_EQ(back.dones, c.dones);
  EXPECT_EQ(back.time_outs, c.time_outs);
  EXPECT_EQ(back.valids, c.valids);
  EXPECT_NO_THROW(back.CheckSizes());
}

TEST(ChunkMessage, ChunkBytesIsThePayloadTheTransportCounts) {
  const transport::TrajectoryMessage m = SoundMessage();
  // payload_bytes() also counts obs_shape (three int32).
  EXPECT_EQ(rollout::ChunkBytes(Expectation().shape), m.payload_bytes() - 12);
  EXPECT_LT(rollout::ChunkBytes(Expectation().shape), 20'000);  // the Bottleneck's: small profile
}

TEST(EpisodeMetricsMessage, RoundTripAndMalformedSamples) {
  std::vector<rollout::EpisodeMetrics> eps(3);
  for (int i = 0; i < 3; ++i) {
    eps[size_t(i)].isr = 0.5 * i;
    eps[size_t(i)].csr = i == 2;
    eps[size_t(i)].soc = 10 + i;
    eps[size_t(i)].makespan = 7 + i;
    eps[size_t(i)].ep_length = 3.5;
    eps[size_t(i)].goals_reached = i;
    eps[size_t(i)].avg_throughput = 0.01 * i;
    eps[size_t(i)].steps = 20 + i;
  }
  const transport::ProcessIdentity who{"exp", "actor", "host", 42};
  const transport::MetricsMessage m = rollout::EpisodesMessage(who, 1000, {7, eps});
  const auto back = rollout::EpisodesOf(m);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->worker_id, 7);
  ASSERT_EQ(back->episodes.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const rollout::EpisodeMetrics& e = back->episodes[i];
    EXPECT_EQ(e.isr, eps[i].isr);
    EXPECT_EQ(e.csr, eps[i].csr);
    EXPECT_EQ(e.soc, eps[i].soc);
    EXPECT_EQ(e.makespan, eps[i].makespan);
    EXPECT_EQ(e.goals_reached, eps[i].goals_reached);
    EXPECT_EQ(e.avg_throughput, eps[i].avg_throughput);
    EXPECT_EQ(e.steps, eps[i].steps);
  }
  EXPECT_TRUE(rollout::EpisodesOf(rollout::EpisodesMessage(who, 0, {3, {}}))->episodes.empty());
  transport::MetricsMessage bad = m;
  bad.values[0].second = 4;  // count disagrees with the values
  EXPECT_FALSE(rollout::EpisodesOf(bad).has_value());
  bad.values[0].second = 1e300;  // absurd count
  EXPECT_FALSE(rollout::EpisodesOf(bad).has_value());
  for (double id : {-1.0, 2.5, 1e12, std::nan("")}) {  // no worker id an actor can have
    bad = m;
    bad.values[1].second = id;
    EXPECT_FALSE(rollout::EpisodesOf(bad).has_value()) << id;
  }
  bad = m;
  bad.values[1].first = "worker";
  EXPECT_FALSE(rollout::EpisodesOf(bad).has_value());
  bad = m;
  bad.values[4].second = std::nan("");
  EXPECT_FALSE(rollout::EpisodesOf(bad).has_value());
  bad = m;
  bad.values[3].first = "ep.soc";  // names out of order
  EXPECT_FALSE(rollout::EpisodesOf(bad).has_value());
  bad.values = {{"agent_steps_per_s", 5.0}};  // another kind of sample
  EXPECT_FALSE(rollout::EpisodesOf(bad).has_value());
}

// Deaf only while actors work and nothing is delivered: a learner update (actors idle, nothing
// delivered) is not deafness; a heal restarts the watch; heals are at least `after` apart.
TEST(DeafWatch, HealsOnlyWhenActorsWorkAndNothingArrives) {
  using std::chrono::seconds;
  const auto t0 = DeafWatch::Clock::now();
  DeafWatch w(seconds(20), t0);
  w.Heard("h:1", 100, t0);
  EXPECT_FALSE(w.DueToHeal(5, t0));
  // 30 s of a long update: no delivery, and the actor's work does not grow (it waits).
  for (int s = 1; s <= 30; ++s) {
    w.Heard("h:1", 100, t0 + seconds(s));
    EXPECT_FALSE(w.DueToHeal(5, t0 + seconds(s))) << s;
  }
  // Deliveries go on while the actor works: not deaf.
  for (int s = 31; s <= 60; ++s) {
    w.Heard("h:1", 100 + s, t0 + seconds(s));
    EXPECT_FALSE(w.DueToHeal(5 + s, t0 + seconds(s))) << s;
  }
  // The actor works (drops count as work), nothing is delivered: deaf after 20 s, once.
  int heals = 0, at = 0;
  for (int s = 61; s <= 100; ++s) {
    w.Heard("h:1", 1000 + s, t0 + seconds(s));
    if (w.DueToHeal(65, t0 + seconds(s))) {
      ++heals;
      at = s;
    }
  }
  EXPECT_EQ(heals, 1);
  EXPECT_EQ(at, 81);
  EXPECT_DOUBLE_EQ(w.deaf_for().count(), 21.0);
  // Still deaf after the heal: the next one comes a full period later.
  EXPECT_TRUE(w.DueToHeal(65, t0 + seconds(102)));
}

}  // namespace
}  // namespace srmt::learner
