// Behaviour cloning's mechanics, on a few thousand agent-steps of the training mazes: plain
// cloning is deterministic and only the expert acts; under DAgger the policy takes the share of
// the steps its ramp says (beta falls linearly from 1 to 0 over the ramp), and bad options are
// refused by name.
#include "learner/trainer/behaviour_cloning.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "common/config/loader.hpp"

namespace srmt::learner {
namespace {

BehaviourCloningOptions Options() {
  BehaviourCloningOptions o;
  o.config = config::LoadConfigFile(
      std::string(SRMT_CONFIG_DIR) + "/lifelong-mazes-lite.yaml",
      {"env.map_name_pattern=mazes-s0_.*", "env.num_agents=4", "env.max_episode_steps=64"});
  o.expert = "pibt";
  o.num_envs = 2;
  o.rollout = 16;
  o.max_env_steps = 8192;
  return o;
}

TEST(BehaviourCloning, PlainCloningIsDeterministicAndOnlyTheExpertActs) {
  const BehaviourCloningOptions o = Options();
  const BehaviourCloningResult a = RunBehaviourCloning(o);
  const BehaviourCloningResult b = RunBehaviourCloning(o);
  EXPECT_GE(a.samples, o.max_env_steps);
  EXPECT_EQ(a.policy_share, 0.0);
  EXPECT_EQ(a.loss, b.loss);
  EXPECT_EQ(a.accuracy, b.accuracy);
  EXPECT_GT(a.expert_throughput, 0.0);
}

TEST(BehaviourCloning, DaggerHandsThePolicyTheShareOfStepsItsRampSays) {
  BehaviourCloningOptions o = Options();
  o.dagger = true;
  o.dagger_ramp = 0.5;  // beta 1 -> 0 over the first half, then 0: the policy acts 3/4
  const BehaviourCloningResult half = RunBehaviourCloning(o);
  EXPECT_NEAR(half.policy_share, 0.75, 0.05);
  o.dagger_ramp = 0.0;  // the policy acts from the first step
  const BehaviourCloningResult all = RunBehaviourCloning(o);
  EXPECT_EQ(all.policy_share, 1.0);
  // The states differ from the expert's, the labels do not: a policy that acts on its own
  // collects other episodes than the expert alone.
  const BehaviourCloningResult plain = RunBehaviourCloning(Options());
  EXPECT_NE(all.expert_throughput, plain.expert_throughput);
}

TEST(BehaviourCloning, RefusesARampOutsideZeroToOne) {
  BehaviourCloningOptions o = Options();
  o.dagger = true;
  o.dagger_ramp = 1.5;
  try {
    RunBehaviourCloning(o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dagger_ramp"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace srmt::learner
