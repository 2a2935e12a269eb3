// The seam's contract (common/rollout/seam.hpp), run against every implementation of it: the
// in-process queue and weights (srmt_train), DDS with CDR messages over the shared-memory
// transport (deploy/profiles/local.xml) and DDS with zero-copy blocks (local-zero-copy.xml).
// Each DDS case has an actor participant and a learner participant, as two processes would.
//
// The contract:
// - weights: no snapshot before the first publish; WaitNewer returns a newer version with its
//   parameters exact, the newest wins, and a stop ends a wait;
// - chunks: every array and the header (worker, environment, weights version, shape) arrive as
//   pushed; the chunks of one (worker, environment) in push order; none lost when the learner
//   is slower than the actor (Push blocks instead); Pop waits at most its timeout.
//
// A process loads one deployment profiles file (transport/participant.cpp), so each case runs
// as a process of its own: through ctest, or one --gtest_filter=*/DdsCdr at a time.
//
// MPI (learner/mpi) joins learner ranks, not actors and learners, so it implements no part of
// this seam.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "actor/dds/dds_seam.hpp"
#include "common/model/model.hpp"
#include "common/rollout/in_process.hpp"
#include "common/rollout/seam.hpp"
#include "common/transport/participant.hpp"
#include "learner/dds/dds_learner_seam.hpp"

namespace srmt {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

// The Bottleneck model's chunk: T 8, A 2, 3x5x5 observations, H 16, L 8, N 5.
constexpr rollout::ChunkShape kShape{8, 2, 3, 5, 16, 8, 5};
constexpr const char* kExperiment = "seam-conformance";

model::ModelConfig Model() { return model::Preset("bottleneck"); }
int64_t NumParams() { return int64_t(model::SrmtModel<float>(Model()).params().size()); }

// Parameters of `version`: distinct per version and index, exact in float32.
std::vector<float> Params(int64_t version) {
  std::vector<float> p(static_cast<size_t>(NumParams()));
  for (size_t i = 0; i < p.size(); ++i) p[i] = float(int64_t(i % 1000) - 500 + version) / 64.0f;
  return p;
}

// Chunk k of (worker, env): a sound chunk (the learner's validation takes it) whose arrays
// differ with k.
rollout::TrajectoryChunk Chunk(int32_t worker, int32_t env, int64_t k) {
  rollout::TrajectoryChunk c;
  c.Allocate(kShape);
  c.worker_id = worker;
  c.env_index = env;
  c.sequence = k;
  c.weights_version = 0;
  for (size_t i = 0; i < c.obs.size(); ++i) c.obs[i] = float(int64_t(i + k) % 3) - 1.0f;
  for (size_t i = 0; i < c.history.size(); ++i) c.history[i] = -0.001f * float((i + k) % 97);
  for (size_t i = 1; i < c.shared_memory.size(); ++i) c.shared_memory[i] = 0.01f * float(i % 50);
  for (size_t i = 0; i < c.actions.size(); ++i) c.actions[i] = int32_t((i + k) % 5);
  for (size_t i = 0; i < c.log_probs.size(); ++i) c.log_probs[i] = -1.6f;
  for (size_t i = 0; i < c.logits.size(); ++i) c.logits[i] = float((i + k) % 7);
  for (size_t i = 0; i < c.values.size(); ++i) c.values[i] = 0.25f * float(k % 4);
  for (size_t i = 0; i < c.rewards.size(); ++i) c.rewards[i] = 0.005f * float(k % 3);
  for (size_t i = 0; i < c.valids.size(); ++i) c.valids[i] = 1;
  c.dones.back() = 1;
  c.first_step[0] = 1;
  return c;
}

// Empty when `got` carries exactly `want`'s arrays and header (its sequence aside: each
// implementation numbers chunks its own way; the order is checked instead).
std::string Difference(const rollout::TrajectoryChunk& got, const rollout::TrajectoryChunk& want) {
  if (got.worker_id != want.worker_id || got.env_index != want.env_index ||
      got.weights_version != want.weights_version) {
    return "header differs";
  }
  if (!(got.shape == want.shape)) return "shape differs";
  std::string diff;  // the first array (in the layout table's order) that differs
#define SRMT_COMPARE_(k, member, message, input, width) \
  if (diff.empty() && got.member != want.member) diff = #member " differs";
  SRMT_CHUNK_ARRAYS(SRMT_COMPARE_)
#undef SRMT_COMPARE_
  return diff;
}

// One implementation of both halves of the seam.
class Seam {
 public:
  virtual ~Seam() = default;
  virtual rollout::ChunkSink& sink() = 0;
  virtual rollout::ChunkSource& source() = 0;
  virtual rollout::WeightsPublisher& publisher() = 0;
  virtual rollout::WeightsSource& weights() = 0;
  // Ends a Push that blocks (the test is over): it returns false.
  virtual void CloseSink() = 0;
  // What the implementation counted (for a failure's message).
  virtual std::string Counts() const { return ""; }
};

class InProcessSeam : public Seam {
 public:
  rollout::ChunkSink& sink() override { return queue_; }
  rollout::ChunkSource& source() override { return queue_; }
  rollout::WeightsPublisher& publisher() override { return weights_; }
  rollout::WeightsSource& weights() override { return weights_; }
  void CloseSink() override { queue_.Close(); }

 private:
  rollout::ChunkQueue queue_{4};  // small, so that a slow learner blocks the actor
  rollout::InProcessWeights weights_;
};

transport::ParticipantConfig TestParticipant(const std::string& profiles, const char* name) {
  transport::ParticipantConfig pc;
  pc.profiles_file = std::string(SRMT_DDS_PROFILES_DIR) + "/" + profiles;
  // Two participants of one process stand for two processes: no intra-process delivery.
  pc.extra_profiles_files = {SRMT_TEST_DIR "/no_intraprocess.xml"};
  // A domain of this test process (ctest runs the cases as processes of their own).
  pc.domain_id = 100 + int(::getpid() % 120);
  pc.name = name;
  return pc;
}

class DdsSeam : public Seam {
 public:
  explicit DdsSeam(const std::string& profiles)
      : learner_participant_(TestParticipant(profiles, "seam-learner")),
        actor_participant_(TestParticipant(profiles, "seam-actor")),
        publisher_(learner_participant_, kExperiment, Model()),
        source_(learner_participant_, {kExperiment, kShape}, &publisher_.version()),
        sink_(actor_participant_,
              {.experiment = kExperiment,
               .profile = actor::kTrajectoryWriterSmallProfile,
               .push_bound = milliseconds(60000)},
              &stop_),
        weights_(actor_participant_, {.experiment = kExperiment,
                                      .num_params = NumParams(),
                                      .patience = milliseconds(0),
                                      .model_config = Model().ToJson()}) {}
  ~DdsSeam() override { stop_.store(true); }

  rollout::ChunkSink& sink() override { return sink_; }
  rollout::ChunkSource& source() override { return source_; }
  rollout::WeightsPublisher& publisher() override { return publisher_; }
  rollout::WeightsSource& weights() override { return weights_; }
  void CloseSink() override { stop_.store(true); }
  std::string Counts() const override {
    const transport::TrajectoryWriterStats w = sink_.stats();
    const learner::ChunkSourceStats c = source_.stats();
    const transport::TrajectoryReaderStats r = source_.reader_stats();
    return "writer sent " + std::to_string(w.sent) + " dropped " + std::to_string(w.dropped) +
           " retries " + std::to_string(w.retries) + "; reader taken " + std::to_string(r.taken) +
           " refused " + std::to_string(r.refused) + " missing " + std::to_string(r.missing) +
           " deliveries " + std::to_string(r.deliveries) + "; learner accepted " +
           std::to_string(c.accepted) + " rejected " + std::to_string(c.rejected);
  }
  bool zero_copy() const { return sink_.zero_copy() && publisher_.zero_copy(); }

 private:
  std::atomic<bool> stop_{false};
  transport::Participant learner_participant_;
  transport::Participant actor_participant_;
  learner::DdsWeightsPublisher publisher_;
  learner::DdsChunkSource source_;
  actor::DdsChunkSink sink_;
  actor::DdsWeightsSource weights_;
};

std::unique_ptr<Seam> MakeSeam(const std::string& name) {
  if (name == "InProcess") return std::make_unique<InProcessSeam>();
  if (name == "DdsCdr") return std::make_unique<DdsSeam>("local.xml");
  auto seam = std::make_unique<DdsSeam>("local-zero-copy.xml");
  EXPECT_TRUE(seam->zero_copy()) << "local-zero-copy.xml did not choose the zero-copy path";
  return seam;
}

class SeamConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { seam_ = MakeSeam(GetParam()); }

  // WaitNewer(version) with a stop that a watchdog sets after `bound`.
  std::shared_ptr<const rollout::WeightsSnapshot> WaitNewer(int64_t version,
                                                            Clock::duration bound = seconds(30)) {
    std::atomic<bool> stop{false};
    std::thread watchdog([&] {
      const auto end = Clock::now() + bound;
      while (!stop.load() && Clock::now() < end) std::this_thread::sleep_for(milliseconds(10));
      stop.store(true);
    });
    auto snapshot = seam_->weights().WaitNewer(version, stop);
    stop.store(true);
    watchdog.join();
    return snapshot;
  }

  std::unique_ptr<Seam> seam_;
};

TEST_P(SeamConformance, WeightsArriveExactAndTheNewestWins) {
  EXPECT_EQ(seam_->weights().Newest(), nullptr);
  seam_->publisher().Publish(0, Params(0));
  auto first = WaitNewer(-1);
  ASSERT_NE(first, nullptr) << "version 0 never came";
  EXPECT_EQ(first->version, 0);
  EXPECT_EQ(first->params, Params(0));
  for (int64_t v = 1; v <= 3; ++v) seam_->publisher().Publish(v, Params(v));
  std::shared_ptr<const rollout::WeightsSnapshot> s = first;
  const auto end = Clock::now() + seconds(30);
  while (s && s->version < 3 && Clock::now() < end) {
    auto next = WaitNewer(s->version);
    ASSERT_NE(next, nullptr);
    EXPECT_GE(next->version, s->version);
    s = next;
  }
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->version, 3);
  EXPECT_EQ(s->params, Params(3));
  EXPECT_EQ(seam_->weights().Newest()->version, 3);
}

TEST_P(SeamConformance, AStopEndsAWaitForNewerWeights) {
  seam_->publisher().Publish(0, Params(0));
  ASSERT_NE(WaitNewer(-1), nullptr);
  const auto t0 = Clock::now();
  auto s = WaitNewer(0, milliseconds(200));  // nothing newer comes
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_LT(waited, 5.0);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->version, 0);
}

TEST_P(SeamConformance, ChunksArriveWholeAndInOrder) {
  seam_->publisher().Publish(0, Params(0));  // the learner checks chunks against its version
  constexpr int kPerEnv = 6;
  std::thread actor([&] {
    for (int64_t k = 0; k < kPerEnv; ++k) {
      for (int32_t env = 0; env < 2; ++env) {
        if (!seam_->sink().Push(Chunk(3, env, k))) return;
      }
    }
  });
  std::map<int32_t, std::vector<rollout::TrajectoryChunk>> got;  // by env
  const auto end = Clock::now() + seconds(30);
  int n = 0;
  while (n < 2 * kPerEnv && Clock::now() < end) {
    if (auto c = seam_->source().Pop(milliseconds(100))) {
      got[c->env_index].push_back(std::move(*c));
      ++n;
    }
  }
  seam_->CloseSink();
  actor.join();
  ASSERT_EQ(n, 2 * kPerEnv) << seam_->Counts();
  for (int32_t env = 0; env < 2; ++env) {
    ASSERT_EQ(got[env].size(), size_t(kPerEnv)) << "env " << env;
    for (int64_t k = 0; k < kPerEnv; ++k) {
      const rollout::TrajectoryChunk& c = got[env][size_t(k)];
      EXPECT_EQ(Difference(c, Chunk(3, env, k)), "") << "env " << env << " chunk " << k;
      if (k > 0) {
        EXPECT_GT(c.sequence, got[env][size_t(k - 1)].sequence);
      }
    }
  }
}

TEST_P(SeamConformance, NoChunkIsLostWhenTheLearnerIsSlower) {
  seam_->publisher().Publish(0, Params(0));
  constexpr int kChunks = 80;
  std::thread actor([&] {
    for (int64_t k = 0; k < kChunks; ++k) {
      if (!seam_->sink().Push(Chunk(1, 0, k))) return;
    }
  });
  std::vector<int64_t> order;
  const auto end = Clock::now() + seconds(30);
  while (int(order.size()) < kChunks && Clock::now() < end) {
    if (auto c = seam_->source().Pop(milliseconds(100))) {
      EXPECT_EQ(Difference(*c, Chunk(1, 0, int64_t(order.size()))), "");
      order.push_back(c->sequence);
      std::this_thread::sleep_for(milliseconds(5));  // a learner slower than its actor
    }
  }
  seam_->CloseSink();
  actor.join();
  ASSERT_EQ(int(order.size()), kChunks) << seam_->Counts();
  for (size_t i = 1; i < order.size(); ++i) EXPECT_GT(order[i], order[i - 1]);
}

TEST_P(SeamConformance, PopWaitsAtMostItsTimeout) {
  seam_->publisher().Publish(0, Params(0));
  const auto t0 = Clock::now();
  EXPECT_FALSE(seam_->source().Pop(milliseconds(200)).has_value());
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(waited, 0.15);
  EXPECT_LT(waited, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Seams, SeamConformance,
                         ::testing::Values("InProcess", "DdsCdr", "DdsZeroCopy"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace srmt
