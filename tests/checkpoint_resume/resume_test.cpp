// Resumed in-process runs (one synchronous actor, fixed seed, a small Bottleneck config) end
// bitwise where an uninterrupted run ends: weights, Adam moments, lr, generators, counters,
// learning curve and metrics; also when the newest checkpoint is damaged and the run goes
// on from an older one. A checkpoint of another model is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "actor/local_actors.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/run_lock.hpp"
#include "common/config/loader.hpp"
#include "learner/trainer/local_training.hpp"
#include "learner/trainer/training_checkpoint.hpp"
#include "tests/checkpoint_resume/test_util.hpp"

namespace srmt::learner {
namespace {

namespace fs = std::filesystem;
using srmt::testing::SameBytes;
using srmt::testing::TempDir;

// 5 envs of 2 agents, rollout 8: a rollout is 5 chunks, an update takes 12 (96 x 2 samples),
// so each version leaves 3 chunks over (dropped for policy lag, as the reference would).
config::Config SmallConfig(std::vector<std::string> extra = {}) {
  std::vector<std::string> o = {"env.bottleneck_min_length=3",
                                "env.bottleneck_max_length=8",
                                "env.max_episode_steps=40",
                                "sampling.num_workers=1",
                                "sampling.num_envs_per_worker=5",
                                "sampling.rollout=8",
                                "sampling.batch_size=96",
                                "sampling.num_batches_per_epoch=2",
                                "sampling.num_epochs=2",
                                "sampling.shuffle_minibatches=true",
                                "experiment.seed=3",
                                "experiment.keep_checkpoints=2"};
  o.insert(o.end(), extra.begin(), extra.end());
  return config::LoadConfigFile(std::string(SRMT_CONFIG_DIR) + "/bottleneck-directional-srmt.yaml",
                                o);
}

LocalTrainingResult Train(const fs::path& run_dir, int64_t budget,
                          std::shared_ptr<const ResumePoint> resume = nullptr,
                          double checkpoint_every_s = -1.0, std::atomic<bool>* stop = nullptr) {
  LocalTrainingOptions opt;
  opt.stop = stop;
  opt.config = SmallConfig();
  opt.max_env_steps = budget;
  opt.max_seconds = 300;
  opt.run_dir = run_dir.string();
  opt.checkpoint_every_s = checkpoint_every_s;
  opt.resume = std::move(resume);
  opt.make_actors = actor::LocalActorsFor(opt.config);
  return RunLocalTraining(opt);
}

std::vector<nlohmann::json> MetricsLines(const fs::path& run_dir) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(run_dir / "metrics.jsonl");
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

void ExpectSameRun(const LocalTrainingResult& a, const fs::path& dir_a,
                   const LocalTrainingResult& b, const fs::path& dir_b) {
  EXPECT_GT(a.version, 3);
  EXPECT_EQ(a.version, b.version);
  EXPECT_TRUE(SameBytes(a.params, b.params));
  EXPECT_EQ(a.received_samples, b.received_samples);
  EXPECT_EQ(a.trained_samples, b.trained_samples);
  EXPECT_EQ(a.dropped_chunks, b.dropped_chunks);
  EXPECT_GT(a.dropped_chunks, 0);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (size_t i = 0; i < a.curve.size(); ++i) {
    EXPECT_EQ(a.curve[i].agent_steps, b.curve[i].agent_steps) << i;
    EXPECT_EQ(a.curve[i].episodes, b.curve[i].episodes) << i;
    EXPECT_EQ(a.curve[i].csr, b.curve[i].csr) << i;
  }
  // The last checkpoints hold the same learner state.
  ASSERT_FALSE(a.last_checkpoint.empty());
  ASSERT_FALSE(b.last_checkpoint.empty());
  const TrainingCheckpoint ca = ReadTrainingCheckpoint(a.last_checkpoint);
  const TrainingCheckpoint cb = ReadTrainingCheckpoint(b.last_checkpoint);
  EXPECT_EQ(ca.learner.version, cb.learner.version);
  EXPECT_TRUE(SameBytes(ca.learner.params, cb.learner.params));
  EXPECT_TRUE(SameBytes(ca.learner.adam_m, cb.learner.adam_m));
  EXPECT_TRUE(SameBytes(ca.learner.adam_v, cb.learner.adam_v));
  EXPECT_EQ(ca.learner.adam_step, cb.learner.adam_step);
  EXPECT_EQ(ca.learner.scheduler, cb.learner.scheduler);
  EXPECT_EQ(ca.learner.rng, cb.learner.rng);
  EXPECT_EQ(ca.learner.dropped_chunks, cb.learner.dropped_chunks);
  EXPECT_EQ(ca.learner.held_chunks, cb.learner.held_chunks);
  for (const char* k :
       {"received_samples", "received_chunks", "trained_samples", "episodes", "window"})
    EXPECT_EQ(ca.progress.at(k), cb.progress.at(k)) << k;
  // metrics.jsonl: one line per update, the same numbers but for the clock's.
  const auto ma = MetricsLines(dir_a), mb = MetricsLines(dir_b);
  ASSERT_EQ(ma.size(), mb.size());
  for (size_t i = 0; i < ma.size(); ++i) {
    EXPECT_EQ(ma[i].at("version"), int64_t(i + 1));
    for (const char* k : {"version", "agent_steps", "loss", "policy_loss", "value_loss", "kl",
                          "grad_norm", "lr", "csr", "episodes", "dropped_chunks"})
      EXPECT_EQ(ma[i].at(k), mb[i].at(k)) << "line " << i << " " << k;
  }
}

constexpr int64_t kBudget = 1900, kFirstBudget = 900;

TEST(Resume, ContinuesBitwiseAsIfNeverStopped) {
  TempDir straight_dir, split_dir;
  const fs::path straight_run = straight_dir.path() / "run", split_run = split_dir.path() / "run";
  const LocalTrainingResult straight = Train(straight_run, kBudget);
  const LocalTrainingResult first = Train(split_run, kFirstBudget);
  ASSERT_GE(first.version, 2);
  ASSERT_LT(first.version, straight.version);
  std::ostringstream log;
  auto point = std::make_shared<const ResumePoint>(FindResumePoint(split_run, &log));
  EXPECT_EQ(point->checkpoint.learner.version, first.version);
  EXPECT_TRUE(point->checkpoint.actors.has_value());
  const LocalTrainingResult resumed = Train(split_run, kBudget, point);
  ExpectSameRun(straight, straight_run, resumed, split_run);
}

// A resume whose budget the run already reached trains nothing, says so, and rewrites nothing:
// summary.json and final.safetensors keep their bytes.
TEST(Resume, WithABudgetAlreadyReachedChangesNothing) {
  TempDir dir;
  const fs::path run = dir.path() / "run";
  const LocalTrainingResult first = Train(run, kFirstBudget);
  ASSERT_GE(first.version, 2);
  const auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string summary = read(run / "summary.json"), final = read(run / "final.safetensors");
  const std::string metrics = read(run / "metrics.jsonl");
  auto point = std::make_shared<const ResumePoint>(FindResumePoint(run, nullptr));
  std::ostringstream progress;
  LocalTrainingOptions opt;
  opt.config = SmallConfig();
  opt.max_env_steps = kFirstBudget / 2;
  opt.max_seconds = 300;
  opt.run_dir = run.string();
  opt.resume = point;
  opt.progress = &progress;
  opt.make_actors = actor::LocalActorsFor(opt.config);
  const LocalTrainingResult again = RunLocalTraining(opt);
  EXPECT_TRUE(again.budget_already_reached);
  EXPECT_EQ(again.version, first.version);
  EXPECT_NE(progress.str().find("nothing to train"), std::string::npos) << progress.str();
  EXPECT_EQ(read(run / "summary.json"), summary);
  EXPECT_EQ(read(run / "final.safetensors"), final);
  EXPECT_EQ(read(run / "metrics.jsonl"), metrics);
}

// Progress counters that cannot be (a negative agent-step count once made the resumed run
// ignore every budget) are refused by name before anything is trained or written.
TEST(Resume, CountersThatCannotBeAreRefused) {
  TempDir dir;
  const fs::path run = dir.path() / "run";
  const LocalTrainingResult first = Train(run, kFirstBudget);
  ASSERT_GE(first.version, 2);
  for (const char* key : {"received_samples", "seconds"}) {
    ResumePoint point = FindResumePoint(run, nullptr);
    point.checkpoint.progress[key] = -5;
    LocalTrainingOptions opt;
    opt.config = SmallConfig();
    opt.max_env_steps = kFirstBudget * 2;
    opt.max_seconds = 300;
    opt.run_dir = run.string();
    opt.resume = std::make_shared<const ResumePoint>(point);
    try {
      opt.make_actors = actor::LocalActorsFor(opt.config);
      RunLocalTraining(opt);
      ADD_FAILURE() << "resumed with " << key << " = -5";
    } catch (const checkpoint::CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("progress counters that cannot be"), std::string::npos)
          << e.what();
    }
  }
}

// A second trainer on a run folder in use is refused before it writes anything there.
TEST(Resume, ARunFolderInUseIsRefused) {
  TempDir dir;
  const fs::path run = dir.path() / "run";
  checkpoint::RunFolderLock held(run);
  try {
    Train(run, kFirstBudget);
    ADD_FAILURE() << "trained in a run folder held by another trainer";
  } catch (const checkpoint::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("in use by another trainer"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(run / "metrics.jsonl"));
  EXPECT_FALSE(fs::exists(run / "checkpoints"));
}

TEST(Resume, FromAnOlderCheckpointWhenTheNewestIsDamaged) {
  TempDir straight_dir, split_dir;
  const fs::path straight_run = straight_dir.path() / "run", split_run = split_dir.path() / "run";
  const LocalTrainingResult straight = Train(straight_run, kBudget);
  // A checkpoint after every update; keep_checkpoints 2 leaves the last two.
  const LocalTrainingResult first = Train(split_run, kFirstBudget, nullptr, 0.0);
  const auto all = ListCheckpoints(split_run);
  ASSERT_EQ(all.size(), 2u);
  {  // a torn write the manifest does not match
    std::fstream f(all[0] / "learner.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(30);
    f.put('\x5a');
  }
  std::ostringstream log;
  auto point = std::make_shared<const ResumePoint>(FindResumePoint(split_run, &log));
  EXPECT_EQ(point->checkpoint.learner.version, first.version - 1);
  EXPECT_NE(log.str().find("learner.bin"), std::string::npos) << log.str();
  // metrics.jsonl has a line of the lost version; the resumed run writes it again.
  EXPECT_EQ(int64_t(MetricsLines(split_run).size()), first.version);
  const LocalTrainingResult resumed = Train(split_run, kBudget, point);
  ExpectSameRun(straight, straight_run, resumed, split_run);
}

// Stopped from outside at any moment (as srmt_train on SIGINT), between updates or not: the
// run's last checkpoint is of its last update, and resuming it ends like the straight run.
TEST(Resume, AfterAStopAtAnyMoment) {
  TempDir straight_dir, split_dir;
  const fs::path straight_run = straight_dir.path() / "run", split_run = split_dir.path() / "run";
  const int64_t budget = 30000;
  const LocalTrainingResult straight = Train(straight_run, budget);
  std::atomic<bool> stop{false};
  std::thread stopper([&] {  // once a few updates are done (their metrics lines written)
    auto lines = [&] {
      std::ifstream in(split_run / "metrics.jsonl");
      return std::count(std::istreambuf_iterator<char>(in), {}, '\n');
    };
    while (!stop.load() && lines() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    stop.store(true);
  });
  const LocalTrainingResult first = Train(split_run, budget, nullptr, -1.0, &stop);
  stop.store(true);
  stopper.join();
  ASSERT_GE(first.version, 3);
  ASSERT_LT(first.version, straight.version);
  const auto point = std::make_shared<const ResumePoint>(FindResumePoint(split_run, nullptr));
  EXPECT_EQ(point->checkpoint.learner.version, first.version);
  const LocalTrainingResult resumed = Train(split_run, budget, point);
  ExpectSameRun(straight, straight_run, resumed, split_run);
}

TEST(Resume, RefusesAnotherModelConfig) {
  TempDir dir;
  const fs::path run = dir.path() / "run";
  Train(run, 450);
  LocalTrainingOptions opt;
  opt.config = SmallConfig({"model.hidden_size=32"});
  opt.max_env_steps = 900;
  opt.resume = std::make_shared<const ResumePoint>(FindResumePoint(run, nullptr));
  try {
    opt.make_actors = actor::LocalActorsFor(opt.config);
    RunLocalTraining(opt);
    FAIL() << "a checkpoint of another model was resumed";
  } catch (const checkpoint::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("hidden_size"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace srmt::learner
