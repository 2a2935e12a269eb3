// srmt_eval's evaluation of a checkpoint: loads it, runs every length and seed, reproducibly.
#include "actor/eval/policy_eval.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/model/checkpoint.hpp"

namespace srmt::actor {
namespace {

std::string SavedBottleneckModel() {
  const auto path = std::filesystem::temp_directory_path() /
                    ("srmt_policy_eval_" + std::to_string(::getpid()) + ".safetensors");
  model::SrmtModel<float> m(model::Preset("bottleneck", model::CoreKind::kSrmt));
  m.InitWeights(7);
  model::SaveCheckpoint(m, path.string());
  return path.string();
}

TEST(PolicyEval, CheckpointOnBottleneckLengthsIsReproducible) {
  const std::string ckpt = SavedBottleneckModel();
  PolicyEvalOptions o;
  o.checkpoint = ckpt;
  o.lengths = {3, 5};
  o.num_seeds = 3;
  o.num_threads = 2;
  const auto a = EvaluatePolicy(o);
  const auto b = EvaluatePolicy(o);
  std::filesystem::remove(ckpt);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].group, "L=3");
  EXPECT_EQ(a[1].group, "L=5");
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].episodes, 3);
    EXPECT_GE(a[i].isr.mean, 0.0);
    EXPECT_LE(a[i].isr.mean, 1.0);
    EXPECT_EQ(a[i].soc.mean, b[i].soc.mean);
    EXPECT_EQ(a[i].isr.mean, b[i].isr.mean);
  }
}

TEST(PolicyEval, BaselineAndBadInput) {
  PolicyEvalOptions o;
  o.baseline = "shortest-path";
  o.lengths = {4};
  o.num_seeds = 2;
  const auto g = EvaluatePolicy(o);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].isr.mean, 0.0);  // the corridor deadlocks the shortest-path strategy
  PolicyEvalOptions none;
  EXPECT_THROW(EvaluatePolicy(none), std::invalid_argument);
  PolicyEvalOptions missing;
  missing.checkpoint = "/nonexistent/weights.safetensors";
  EXPECT_ANY_THROW(EvaluatePolicy(missing));
}

}  // namespace
}  // namespace srmt::actor
