// A small Bottleneck fleet over loopback for the monitor's integration tests (monitor_test,
// dashboard_browser_test): a folder of logs per test (their last lines printed on failure),
// a DDS domain of this test process, the learner/actor arguments of the short setup, and
// children killed at the end. Needs SRMT_{LEARNER,ACTOR,MONITOR}_BIN, SRMT_CONFIG_DIR and
// SRMT_DDS_PROFILES_DIR from the test's CMake target.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "tests/transport/child_process.hpp"

namespace srmt::testing {

inline const std::string kLearner = SRMT_LEARNER_BIN;
inline const std::string kActor = SRMT_ACTOR_BIN;
inline const std::string kMonitor = SRMT_MONITOR_BIN;
inline const std::string kConfig =
    std::string(SRMT_CONFIG_DIR) + "/bottleneck-directional-srmt.yaml";
inline const std::string kProfiles = std::string(SRMT_DDS_PROFILES_DIR) + "/local.xml";

class LoopbackFleetTest : public ::testing::Test {
 protected:
  // `experiment` names the run and the log folder; `workers` is sampling.num_workers;
  // `domain_offset` keeps this test's DDS domain apart from the other process tests'.
  LoopbackFleetTest(std::string experiment, int workers, int domain_offset)
      : experiment_(std::move(experiment)), workers_(workers), domain_offset_(domain_offset) {}

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("srmt_" + experiment_ + "_" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    domain_ = std::to_string(TestDomain(domain_offset_));
  }
  void TearDown() override {
    processes_.clear();
    if (HasFailure()) {
      for (const auto& f : std::filesystem::directory_iterator(dir_)) {
        if (f.path().extension() != ".log") continue;
        std::ifstream in(f.path());
        std::cout << "---- " << f.path().filename() << " (last lines)\n";
        std::vector<std::string> lines;
        for (std::string l; std::getline(in, l);) lines.push_back(l);
        for (size_t i = lines.size() > 40 ? lines.size() - 40 : 0; i < lines.size(); ++i)
          std::cout << lines[i] << "\n";
      }
    }
    std::filesystem::remove_all(dir_);
#ifdef SRMT_FASTDDS_TOOL
    // A SIGKILLed actor leaves its shared-memory segments behind.
    const std::string clean = std::string(SRMT_FASTDDS_TOOL) + " shm clean > /dev/null 2>&1";
    EXPECT_EQ(std::system(clean.c_str()), 0);
#endif
  }
  // The learner's and actors' arguments: the short Bottleneck setup on this test's domain.
  std::vector<std::string> Common() const {
    return {"--config",     kConfig,
            "--set",        "env.bottleneck_min_length=3",
            "--set",        "env.bottleneck_max_length=8",
            "--set",        "sampling.batch_size=1024",
            "--set",        "sampling.num_batches_per_epoch=2",
            "--set",        "sampling.num_workers=" + std::to_string(workers_),
            "--set",        "sampling.num_envs_per_worker=16",
            "--experiment", experiment_,
            "--domain",     domain_,
            "--profile",    kProfiles};
  }
  // `program` with Common() and then `extra`.
  std::vector<std::string> FleetArgs(const std::string& program,
                                     std::vector<std::string> extra) const {
    std::vector<std::string> a = {program};
    for (auto& x : Common()) a.push_back(x);
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  ChildProcess& Start(const std::string& log, std::vector<std::string> argv,
                      bool own_process_group = false) {
    processes_.push_back(std::make_unique<ChildProcess>(
        std::move(argv), (dir_ / (log + ".log")).string(), own_process_group));
    return *processes_.back();
  }

  std::string experiment_;
  int workers_;
  int domain_offset_;
  std::filesystem::path dir_;
  std::string domain_;
  std::vector<std::unique_ptr<ChildProcess>> processes_;
};

}  // namespace srmt::testing
