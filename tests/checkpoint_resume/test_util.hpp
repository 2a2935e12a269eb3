// Shared helpers of the checkpoint / resume tests: tiny Bottleneck episodes and model, a
// collecting sink, bitwise chunk comparison, a per-test temp folder.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/rollout/in_process.hpp"
#include "common/rollout/seam.hpp"
#include "common/rollout/trajectory.hpp"
#include "common/model/config.hpp"
#include "env_server/env/episodes.hpp"

namespace srmt::testing {

inline std::shared_ptr<const env::EpisodeSource> TinyEpisodes(int max_episode_steps = 24,
                                                              std::vector<int> lengths = {3, 4}) {
  env::EnvConfig base;
  base.obs_radius = 2;
  base.observation_type = env::ObservationType::kSrmt;
  base.reward_type = env::RewardType::kDirectional;
  base.max_episode_steps = max_episode_steps;
  return std::make_shared<env::BottleneckEpisodes>(std::move(lengths), base);
}

inline model::ModelConfig TinyModel() {
  model::ModelConfig m = model::Preset("bottleneck", model::CoreKind::kSrmt);
  m.history_len = 3;
  m.max_position_embeddings = 16;
  return m;
}

using rollout::CollectingSink;

template <typename T>
bool SameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

inline void ExpectSameChunk(const rollout::TrajectoryChunk& a, const rollout::TrajectoryChunk& b) {
  EXPECT_EQ(a.worker_id, b.worker_id);
  EXPECT_EQ(a.env_index, b.env_index);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.weights_version, b.weights_version);
  EXPECT_TRUE(a.shape == b.shape);
  EXPECT_TRUE(SameBytes(a.obs, b.obs));
  EXPECT_TRUE(SameBytes(a.history, b.history));
  EXPECT_TRUE(SameBytes(a.first_step, b.first_step));
  EXPECT_TRUE(SameBytes(a.shared_memory, b.shared_memory));
  EXPECT_TRUE(SameBytes(a.actions, b.actions));
  EXPECT_TRUE(SameBytes(a.log_probs, b.log_probs));
  EXPECT_TRUE(SameBytes(a.logits, b.logits));
  EXPECT_TRUE(SameBytes(a.values, b.values));
  EXPECT_TRUE(SameBytes(a.rewards, b.rewards));
  EXPECT_TRUE(SameBytes(a.dones, b.dones));
  EXPECT_TRUE(SameBytes(a.time_outs, b.time_outs));
  EXPECT_TRUE(SameBytes(a.valids, b.valids));
}

// A fresh folder per test under the system temp folder, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("srmt_resume_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() +
             "_" + info->name() + "_" + std::to_string(counter_++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  static inline int counter_ = 0;  // several folders in one test
};

}  // namespace srmt::testing
