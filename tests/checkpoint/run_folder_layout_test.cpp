// TrainingRunDir and FinalWeightsOf on the three layouts: srmt_train's own run folder,
// deploy/launch-local.sh's (train/) and the fleet launchers' (learner/).
#include "common/checkpoint/run_folder_layout.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "temp_dir.hpp"

namespace srmt::checkpoint {
namespace {

namespace fs = std::filesystem;

void Touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "x";
}

TEST(RunFolderLayout, TheRunFolderItselfOrItsTrainOrLearnerFolder) {
  TempDir tmp;
  Touch(tmp / "own/metrics.jsonl");
  Touch(tmp / "local/train/final.safetensors");
  Touch(tmp / "local/learner.log");
  fs::create_directories(tmp / "fleet/learner/checkpoints");
  fs::create_directories(tmp / "fleet/actors");
  EXPECT_EQ(TrainingRunDir(tmp / "own"), tmp / "own");
  EXPECT_EQ(TrainingRunDir(tmp / "local"), tmp / "local/train");
  EXPECT_EQ(TrainingRunDir(tmp / "fleet"), tmp / "fleet/learner");
  // Nothing of a run anywhere: the folder as given, for the caller's own error.
  fs::create_directories(tmp / "empty");
  EXPECT_EQ(TrainingRunDir(tmp / "empty"), tmp / "empty");
}

TEST(RunFolderLayout, FinalWeightsOfAFileAFolderOrAMissingOne) {
  TempDir tmp;
  Touch(tmp / "local/train/final.safetensors");
  EXPECT_EQ(FinalWeightsOf(tmp / "w.safetensors"), tmp / "w.safetensors");  // files as given
  EXPECT_EQ(FinalWeightsOf(tmp / "local"), tmp / "local/train/final.safetensors");
  EXPECT_EQ(FinalWeightsOf(tmp / "local/train"), tmp / "local/train/final.safetensors");
  Touch(tmp / "unfinished/metrics.jsonl");
  try {
    FinalWeightsOf(tmp / "unfinished");
    FAIL() << "a run folder without final weights must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no final.safetensors"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unfinished"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace srmt::checkpoint
