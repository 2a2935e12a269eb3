// Data-parallel PpoLearner over in-process ranks (threads): N ranks train to the same weights,
// bit for bit, as one process whose thread count is the sum of the ranks' workers, on the same
// chunks; the protocol's messages round-trip and refuse damaged ones; ranks whose weights part
// are caught after the update.
#include "learner/trainer/data_parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "actor/rollout_worker.hpp"
#include "common/nn/tensor.hpp"
#include "common/rollout/in_process.hpp"
#include "learner/trainer/ppo_learner.hpp"

namespace srmt::learner {
namespace {

PpoLearnerConfig Config() {
  PpoLearnerConfig c;
  c.batch_size = 64;
  c.num_batches_per_epoch = 2;  // 128 samples = 8 chunks of 8 steps x 2 agents
  c.num_epochs = 2;
  c.shuffle_minibatches = true;
  c.lr.learning_rate = 1e-3;
  c.advantages.gamma = 0.97;
  c.advantages.value_bootstrap = true;
  return c;
}

// 8 chunks of a Bottleneck rollout with the learner's current weights.
std::vector<rollout::TrajectoryChunk> Chunks(const PpoLearner& learner, uint64_t seed) {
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
  rollout::CollectingSink sink;
  actor::RolloutWorkerConfig wc;
  wc.num_envs = 4;
  wc.rollout = 8;
  wc.seed = seed;
  actor::RolloutWorker w(wc, learner.model().config(), episodes, &sink, &weights);
  std::atomic<bool> stop{false};
  for (int i = 0; i < 2; ++i) EXPECT_TRUE(w.CollectRollout(stop));
  return std::move(sink.chunks);
}

struct Reference {
  std::vector<std::vector<rollout::TrajectoryChunk>> batches;  // one per update
  std::vector<float> params;
  std::vector<double> kl;
};

// One process with `threads` threads, `updates` updates on fresh chunks of its own weights.
Reference TrainAlone(const model::ModelConfig& model, int threads, int updates) {
  nn::SetNumThreads(threads);
  PpoLearner learner(model, Config());
  Reference ref;
  for (int u = 0; u < updates; ++u) {
    ref.batches.push_back(Chunks(learner, 100 + uint64_t(u)));
    for (const auto& c : ref.batches.back()) learner.Add(c);
    ref.kl.push_back(learner.Train().kl_mean);
  }
  ref.params = learner.model().params();
  nn::SetNumThreads(1);
  return ref;
}

// The same batches over ranks with `workers[r]` workers each; every rank's final weights.
std::vector<std::vector<float>> TrainParallel(const model::ModelConfig& model,
                                              const std::vector<int>& workers, const Reference& ref,
                                              std::vector<double>* kl) {
  auto group = InProcessGroup(int(workers.size()));
  std::vector<std::vector<float>> params(workers.size());
  std::vector<std::thread> followers;
  for (size_t r = 1; r < workers.size(); ++r) {
    followers.emplace_back([&, r] {
      PpoLearner learner(model, Config());
      learner.SetDataParallel(group[r].get(), workers[r]);
      EXPECT_EQ(learner.Follow(), int64_t(ref.batches.size()));
      params[r] = learner.model().params();
    });
  }
  PpoLearner lead(model, Config());
  lead.SetDataParallel(group[0].get(), workers[0]);
  lead.ShareState();
  for (const auto& batch : ref.batches) {
    for (const auto& c : batch) lead.Add(c);
    kl->push_back(lead.Train().kl_mean);
  }
  lead.ReleaseFollowers();
  for (auto& t : followers) t.join();
  params[0] = lead.model().params();
  return params;
}

void ExpectSameAsAlone(model::ModelConfig model, const std::vector<int>& workers) {
  int total = 0;
  for (int w : workers) total += w;
  const Reference ref = TrainAlone(model, total, 3);
  nn::SetNumThreads(2);
  std::vector<double> kl;
  const auto params = TrainParallel(model, workers, ref, &kl);
  nn::SetNumThreads(1);
  EXPECT_EQ(kl, ref.kl);
  for (size_t r = 0; r < params.size(); ++r) {
    ASSERT_EQ(params[r].size(), ref.params.size());
    EXPECT_EQ(BitsDigest(params[r]), BitsDigest(ref.params)) << "rank " << r;
    size_t differ = 0;
    for (size_t i = 0; i < ref.params.size(); ++i) differ += params[r][i] != ref.params[i];
    EXPECT_EQ(differ, 0u) << "rank " << r << " of " << workers.size();
  }
}

TEST(DataParallel, TwoRanksTrainAsOneProcessWithTheirThreads) {
  ExpectSameAsAlone(model::Preset("bottleneck"), {1, 1});
}

TEST(DataParallel, UnevenRanksOfAGruCoreToo) {
  model::ModelConfig gru = model::Preset("bottleneck");
  gru.core = model::CoreKind::kGru;
  ExpectSameAsAlone(gru, {2, 1});
  ExpectSameAsAlone(model::Preset("bottleneck"), {1, 2, 1});
}

TEST(DataParallel, AnotherThreadCountIsNotTheSameRun) {
  // The comparison can fail: a process with 1 thread sums the gradients in another order.
  const model::ModelConfig model = model::Preset("bottleneck");
  const Reference one = TrainAlone(model, 1, 2);
  const Reference two = TrainAlone(model, 2, 2);
  EXPECT_NE(BitsDigest(one.params), BitsDigest(two.params));
}

TEST(DataParallel, RanksWhoseWeightsPartAreCaught) {
  const model::ModelConfig model = model::Preset("bottleneck");
  auto group = InProcessGroup(2);
  std::atomic<int> caught{0};
  std::thread follower([&] {
    PpoLearnerConfig other = Config();
    other.adam.eps = 1e-3;  // not the lead's optimiser
    PpoLearner learner(model, other);
    learner.SetDataParallel(group[1].get(), 1);
    try {
      learner.Follow();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("weights differ"), std::string::npos) << e.what();
      ++caught;
    }
  });
  PpoLearner lead(model, Config());
  lead.SetDataParallel(group[0].get(), 1);
  lead.ShareState();
  for (const auto& c : Chunks(lead, 7)) lead.Add(c);
  try {
    lead.Train();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("weights differ"), std::string::npos) << e.what();
    ++caught;
  }
  follower.join();
  EXPECT_EQ(caught.load(), 2);
}

TEST(DataParallel, MessagesRoundTripAndRefuseDamage) {
  PpoLearner learner(model::Preset("bottleneck"), Config());
  const auto chunks = Chunks(learner, 3);
  const auto message = EncodeChunks(chunks);
  EXPECT_EQ(CommandOf(message), ParallelCommand::kChunks);
  const auto back = DecodeChunks(message);
  ASSERT_EQ(back.size(), chunks.size());
  for (size_t i = 0; i < chunks.size(); ++i) {
    EXPECT_EQ(back[i].sequence, chunks[i].sequence);
    EXPECT_EQ(back[i].shape, chunks[i].shape);
    EXPECT_EQ(back[i].obs, chunks[i].obs);
    EXPECT_EQ(back[i].shared_memory, chunks[i].shared_memory);
    EXPECT_EQ(back[i].valids, chunks[i].valids);
  }
  auto cut = message;
  cut.resize(cut.size() - 3);
  EXPECT_THROW(DecodeChunks(cut), std::invalid_argument);
  auto longer = message;
  longer.push_back(0);
  EXPECT_THROW(DecodeChunks(longer), std::invalid_argument);
  EXPECT_THROW(DecodeState(message), std::invalid_argument);  // another command
  EXPECT_THROW(CommandOf({}), std::invalid_argument);
  EXPECT_THROW(CommandOf({uint8_t(9)}), std::invalid_argument);

  for (const auto& c : chunks) learner.Add(c);
  learner.Train();
  const PpoLearnerState s = learner.ExportState();
  const PpoLearnerState t = DecodeState(EncodeState(s));
  EXPECT_EQ(t.params, s.params);
  EXPECT_EQ(t.adam_v, s.adam_v);
  EXPECT_EQ(t.adam_step, s.adam_step);
  EXPECT_EQ(t.scheduler, s.scheduler);
  EXPECT_EQ(t.rng, s.rng);
  EXPECT_EQ(t.version, s.version);
  EXPECT_EQ(t.returns_normalizer.count, s.returns_normalizer.count);
}

}  // namespace
}  // namespace srmt::learner
