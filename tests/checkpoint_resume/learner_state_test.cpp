// PpoLearner state export/import and the checkpoint folder: a restored learner trains
// bitwise like the original; a checkpoint reads back exactly; damage of every kind is
// refused naming the file; interrupted writes are ignored; old checkpoints are pruned only
// after a new one is complete; a checkpoint of another model is refused.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "actor/rollout_worker.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/rollout/in_process.hpp"
#include "common/model/checkpoint.hpp"
#include "learner/trainer/ppo_learner.hpp"
#include "learner/trainer/training_checkpoint.hpp"
#include "tests/checkpoint_resume/test_util.hpp"

namespace srmt::learner {
namespace {

namespace fs = std::filesystem;
using checkpoint::CheckpointError;
using srmt::testing::SameBytes;
using srmt::testing::TempDir;

PpoLearnerConfig SmallConfig() {
  PpoLearnerConfig c;
  c.batch_size = 32;
  c.num_batches_per_epoch = 2;  // experience = 64 samples = 8 chunks of 4 steps x 2 agents
  c.num_epochs = 2;
  c.shuffle_minibatches = true;  // exercises the generator
  c.normalize_returns = true;    // exercises the normaliser
  c.lr.lr_schedule = LrSchedule::kKlAdaptiveMinibatch;
  c.lr.learning_rate = 1e-3;
  c.lr.lr_schedule_kl_threshold = 1e-6;  // the lr moves every minibatch
  c.seed = 11;
  return c;
}

// 2 chunks per rollout of the learner's weights version from a rollout worker on tiny envs.
std::vector<rollout::TrajectoryChunk> Chunks(const PpoLearner& learner, int rollouts,
                                             uint64_t seed) {
  rollout::InProcessWeights weights;
  auto snap = std::make_shared<rollout::WeightsSnapshot>();
  snap->version = learner.version();
  snap->params = learner.model().params();
  weights.Publish(snap);
  srmt::testing::CollectingSink sink;
  actor::RolloutWorkerConfig wc;
  wc.num_envs = 2;
  wc.rollout = 4;
  wc.seed = seed;
  actor::RolloutWorker w(wc, learner.model().config(), srmt::testing::TinyEpisodes(), &sink,
                         &weights);
  std::atomic<bool> stop{false};
  for (int i = 0; i < rollouts; ++i) EXPECT_TRUE(w.CollectRollout(stop));
  return std::move(sink.chunks);
}

void Train(PpoLearner& learner, uint64_t seed, int rollouts = 4) {
  for (auto& c : Chunks(learner, rollouts, seed)) learner.Add(std::move(c));
  ASSERT_TRUE(learner.Ready());
  learner.Train();
}

void ExpectSameState(const PpoLearnerState& a, const PpoLearnerState& b) {
  EXPECT_TRUE(SameBytes(a.params, b.params));
  EXPECT_TRUE(SameBytes(a.adam_m, b.adam_m));
  EXPECT_TRUE(SameBytes(a.adam_v, b.adam_v));
  EXPECT_EQ(a.adam_step, b.adam_step);
  EXPECT_EQ(a.scheduler, b.scheduler);
  EXPECT_EQ(a.returns_normalizer.mean, b.returns_normalizer.mean);
  EXPECT_EQ(a.returns_normalizer.var, b.returns_normalizer.var);
  EXPECT_EQ(a.returns_normalizer.count, b.returns_normalizer.count);
  EXPECT_EQ(a.rng, b.rng);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.dropped_chunks, b.dropped_chunks);
  EXPECT_EQ(a.dropped_samples, b.dropped_samples);
}

TEST(PpoLearnerState, ImportedLearnerTrainsBitwiseLikeTheOriginal) {
  const model::ModelConfig m = srmt::testing::TinyModel();
  PpoLearner a(m, SmallConfig());
  Train(a, 1);
  Train(a, 2);
  const PpoLearnerState saved = a.ExportState();
  EXPECT_EQ(saved.version, 2);
  EXPECT_GT(saved.adam_step, 0);
  EXPECT_NE(saved.returns_normalizer.count, 1.0);
  PpoLearnerConfig other = SmallConfig();
  other.seed = 99;  // other initial weights and generator: all must come from the state
  PpoLearner b(m, other);
  b.ImportState(saved);
  ExpectSameState(saved, b.ExportState());
  for (uint64_t s : {3, 4}) {
    Train(a, s);
    Train(b, s);
  }
  ExpectSameState(a.ExportState(), b.ExportState());
  EXPECT_EQ(a.scheduler().lr(), b.scheduler().lr());
}

TEST(PpoLearnerState, HeldChunksCountAsDroppedAndBadStatesAreRefused) {
  const model::ModelConfig m = srmt::testing::TinyModel();
  PpoLearner a(m, SmallConfig());
  auto chunks = Chunks(a, 5, 1);  // 10 chunks: 8 trained, 2 left over
  for (auto& c : chunks) a.Add(std::move(c));
  a.Train();
  PpoLearnerState s = a.ExportState();
  EXPECT_EQ(s.held_chunks, 2);
  PpoLearner b(m, SmallConfig());
  b.ImportState(s);
  EXPECT_EQ(b.dropped_chunks(), 2);
  EXPECT_EQ(b.held_samples(), 0);
  PpoLearnerState bad = s;
  bad.adam_m.pop_back();
  EXPECT_THROW(b.ImportState(bad), std::invalid_argument);
  bad = s;
  bad.rng = "not a generator";
  EXPECT_THROW(b.ImportState(bad), std::invalid_argument);
  PpoLearnerConfig constant = SmallConfig();
  constant.lr.lr_schedule = LrSchedule::kConstant;
  PpoLearner c(m, constant);
  EXPECT_THROW(c.ImportState(s), std::invalid_argument);  // a state of another schedule
}

TrainingCheckpoint MakeCheckpoint(int64_t version, bool actors = true) {
  const model::ModelConfig m = srmt::testing::TinyModel();
  PpoLearner learner(m, SmallConfig());
  Train(learner, 1);
  TrainingCheckpoint ck;
  ck.model = m;
  ck.learner = learner.ExportState();
  ck.learner.version = version;
  ck.config_yaml = "experiment:\n  seed: 11\n";
  ck.progress = {{"received_samples", 1234}, {"curve", {1, 2, 3}}};
  if (actors) ck.actors = std::string("\x01\x02\x00\x03 actor bytes", 16);
  return ck;
}

TEST(TrainingCheckpoint, WritesAFolderThatReadsBackExactly) {
  TempDir dir;
  const TrainingCheckpoint ck = MakeCheckpoint(7);
  const fs::path p = WriteTrainingCheckpoint(dir.path(), ck, 2);
  EXPECT_EQ(p, dir.path() / "checkpoints" / "ckpt-000000007");
  for (const char* f : {"weights.safetensors", "learner.bin", "actors.bin", "state.json",
                        "config.yaml", "MANIFEST"})
    EXPECT_TRUE(fs::exists(p / f)) << f;
  const TrainingCheckpoint back = ReadTrainingCheckpoint(p);
  ExpectSameState(ck.learner, back.learner);
  EXPECT_EQ(back.model.ToJson(), ck.model.ToJson());
  EXPECT_EQ(back.config_yaml, ck.config_yaml);
  EXPECT_EQ(back.progress, ck.progress);
  ASSERT_TRUE(back.actors.has_value());
  EXPECT_EQ(*back.actors, *ck.actors);
  // The weights are an ordinary model checkpoint (what srmt_eval --checkpoint loads).
  const auto model = model::LoadCheckpoint<float>((p / "weights.safetensors").string());
  EXPECT_TRUE(SameBytes(model.params(), ck.learner.params));
  // Without actors.
  TempDir dir2;
  const TrainingCheckpoint no_actors = MakeCheckpoint(3, false);
  EXPECT_FALSE(ReadTrainingCheckpoint(WriteTrainingCheckpoint(dir2.path(), no_actors, 2))
                   .actors.has_value());
}

void ExpectRefusedNaming(const fs::path& dir, const std::string& file) {
  try {
    ReadTrainingCheckpoint(dir);
    ADD_FAILURE() << "a damaged checkpoint was accepted (" << file << ")";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(TrainingCheckpoint, DamageIsRefusedNamingTheFile) {
  TempDir dir;
  const fs::path p = WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(5), 2);
  for (const char* f :
       {"weights.safetensors", "learner.bin", "actors.bin", "state.json", "config.yaml"}) {
    const std::string good = Slurp(p / f);
    std::string flipped = good;
    flipped[flipped.size() / 2] ^= 0x10;
    Spit(p / f, flipped);
    ExpectRefusedNaming(p, f);
    Spit(p / f, good.substr(0, good.size() - 1));  // truncated
    ExpectRefusedNaming(p, f);
    fs::remove(p / f);
    ExpectRefusedNaming(p, f);
    Spit(p / f, good);
    EXPECT_NO_THROW(ReadTrainingCheckpoint(p));
  }
  const std::string manifest = Slurp(p / "MANIFEST");
  fs::remove(p / "MANIFEST");
  ExpectRefusedNaming(p, "MANIFEST");
  std::string bad = manifest;
  bad[bad.size() - 2] ^= 0x01;
  Spit(p / "MANIFEST", bad);
  ExpectRefusedNaming(p, "MANIFEST");
}

TEST(TrainingCheckpoint, ResumeTakesTheNewestThatVerifiesAndIgnoresTempFolders) {
  TempDir dir;
  WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(1), 3);
  WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(2), 3);
  const fs::path newest = WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(3), 3);
  // A crash while writing version 4: a temp folder with some files but no manifest.
  const fs::path tmp = dir.path() / "checkpoints" / ".tmp-ckpt-000000004-1-0";
  fs::create_directories(tmp);
  std::ofstream(tmp / "learner.bin") << "partial";
  EXPECT_EQ(ListCheckpoints(dir.path()).size(), 3u);
  std::ostringstream log;
  EXPECT_EQ(FindResumePoint(dir.path(), &log).checkpoint.learner.version, 3);
  EXPECT_TRUE(log.str().empty()) << log.str();
  // Damage the newest: resume falls back to version 2 and says why.
  std::string w = Slurp(newest / "learner.bin");
  w[40] ^= 0x01;
  Spit(newest / "learner.bin", w);
  const ResumePoint rp = FindResumePoint(dir.path(), &log);
  EXPECT_EQ(rp.checkpoint.learner.version, 2);
  EXPECT_EQ(rp.run_dir, dir.path());
  EXPECT_NE(log.str().find("ckpt-000000003"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("learner.bin"), std::string::npos) << log.str();
  // Named explicitly, the damaged one is an error naming the file.
  try {
    FindResumePoint(newest, &log);
    ADD_FAILURE() << "a damaged checkpoint named explicitly was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("learner.bin"), std::string::npos) << e.what();
  }
  EXPECT_EQ(FindResumePoint(dir.path() / "checkpoints" / "ckpt-000000001", nullptr)
                .checkpoint.learner.version,
            1);
  EXPECT_THROW(FindResumePoint(dir.path() / "nothing", nullptr), CheckpointError);
  // The next write clears the temp folder.
  WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(4), 3);
  EXPECT_FALSE(fs::exists(tmp));
}

TEST(TrainingCheckpoint, KeepsTheNewestAndReplacesTheSameVersion) {
  TempDir dir;
  for (int64_t v : {1, 2, 3, 4}) WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(v), 2);
  auto names = [&] {
    std::vector<std::string> n;
    for (const auto& p : ListCheckpoints(dir.path())) n.push_back(p.filename().string());
    return n;
  };
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-000000004", "ckpt-000000003"}));
  TrainingCheckpoint again = MakeCheckpoint(4);
  again.progress = {{"second", true}};
  WriteTrainingCheckpoint(dir.path(), again, 2);
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-000000004", "ckpt-000000003"}));
  EXPECT_EQ(ReadTrainingCheckpoint(dir.path() / "checkpoints" / "ckpt-000000004").progress,
            again.progress);
  // A run resumed from an older checkpoint abandons the higher versions once it saves.
  WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(2), 2);
  EXPECT_EQ(names(), (std::vector<std::string>{"ckpt-000000002"}));
}

// Retention counts only checkpoints that verify: with keep 2, after a resume from ckpt-2 that
// skipped a damaged ckpt-3, writing ckpt-4 (the resumed run's next) keeps ckpt-4 and the good
// ckpt-2, and sets the damaged one aside instead of deleting ckpt-2. A ckpt-* that is a file
// is named when resuming.
TEST(TrainingCheckpoint, RetentionCountsOnlyVerifiedCheckpoints) {
  TempDir dir;
  for (int64_t v : {1, 2}) WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(v), 3);
  const fs::path third = WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(3), 3);
  std::string w = Slurp(third / "weights.safetensors");
  w[w.size() / 2] ^= 0x01;
  Spit(third / "weights.safetensors", w);
  std::ofstream(dir.path() / "checkpoints" / "ckpt-000000009") << "a file, not a folder";
  std::ostringstream log;
  EXPECT_EQ(FindResumePoint(dir.path(), &log).checkpoint.learner.version, 2);
  EXPECT_NE(log.str().find("ckpt-000000009: not a checkpoint folder"), std::string::npos)
      << log.str();
  // The resumed run goes on past version 2; its next checkpoint is a higher version than the
  // damaged one, which is within the kept range.
  WriteTrainingCheckpoint(dir.path(), MakeCheckpoint(4), 2);
  std::vector<std::string> names;
  for (const auto& p : ListCheckpoints(dir.path())) names.push_back(p.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"ckpt-000000004", "ckpt-000000002"}));
  EXPECT_TRUE(fs::is_directory(dir.path() / "checkpoints" / "damaged-ckpt-000000003"));
  EXPECT_EQ(FindResumePoint(dir.path(), nullptr).checkpoint.learner.version, 4);
}

TEST(TrainingCheckpoint, AnotherModelConfigIsRefused) {
  const TrainingCheckpoint ck = MakeCheckpoint(1);
  EXPECT_NO_THROW(CheckCheckpointModel(ck, ck.model, "ckpt"));
  model::ModelConfig other = ck.model;
  other.hidden_size = 32;
  try {
    CheckCheckpointModel(ck, other, "ckpt");
    ADD_FAILURE() << "another model was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("hidden_size"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace srmt::learner
