// srmt_eval --decentralised against the centralised evaluation: the env server here, one
// srmt_agent process per agent; same checkpoint, seeds and greedy actions give the same
// actions at every step and the same episode metrics. A killed agent stands still and is
// counted while the episode goes on.
#include "actor/eval/decentralised_eval.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "actor/srmt_policy.hpp"
#include "common/model/checkpoint.hpp"

namespace srmt::actor {
namespace {

std::string SavedModel(const char* tag) {
  const auto path = std::filesystem::temp_directory_path() /
                    fmt::format("srmt_decent_{}_{}.safetensors", tag, ::getpid());
  model::SrmtModel<float> m(model::Preset("bottleneck", model::CoreKind::kSrmt));
  m.InitWeights(7);
  model::SaveCheckpoint(m, path.string());
  return path.string();
}

// The centralised policy, recording every step's actions.
class Recording : public env::EpisodePolicy {
 public:
  Recording(std::unique_ptr<env::EpisodePolicy> p, std::vector<int32_t>& log)
      : p_(std::move(p)), log_(log) {}
  void BeginEpisode(const env::Environment& e, uint64_t seed) override {
    p_->BeginEpisode(e, seed);
  }
  void Act(const env::Environment& e, const env::StepOutput& o, std::span<int32_t> a) override {
    p_->Act(e, o, a);
    log_.insert(log_.end(), a.begin(), a.end());
  }

 private:
  std::unique_ptr<env::EpisodePolicy> p_;
  std::vector<int32_t>& log_;
};

struct Central {
  std::vector<env::EpisodeResult> episodes;
  std::vector<int32_t> actions;
};

Central RunCentral(const std::string& ckpt, const std::vector<env::EvalInstance>& instances) {
  const auto m = model::LoadCheckpoint<float>(ckpt);
  auto params = std::make_shared<const std::vector<float>>(m.params());
  Central c;
  auto inner = actor::SrmtPolicyFactory(m.config(), params, /*greedy=*/true, 0);
  env::EvalOptions eval;
  eval.num_threads = 1;
  c.episodes = env::RunEvaluation(
      instances,
      [&]() -> std::unique_ptr<env::EpisodePolicy> {
        return std::make_unique<Recording>(inner(), c.actions);
      },
      eval);
  return c;
}

DecentralisedEvalOptions Options(const std::string& ckpt) {
  DecentralisedEvalOptions d;
  d.eval.checkpoint = ckpt;
  d.eval.greedy = true;
  d.agent_binary = SRMT_AGENT_BINARY;
  d.profiles = std::string(SRMT_DDS_PROFILES_DIR) + "/local.xml";
  d.deadline_ms = 20000;  // exactness: no agent may miss a step on a loaded machine
  d.record_actions = true;
  return d;
}

// The first instance with `agents` agents of the benchmark's Mazes LMAPF set.
std::vector<env::EvalInstance> MazesLmapfInstance(int agents, env::PathPlanner planner) {
  std::vector<env::EvalInstance> instances;
  for (auto& inst : env::SrmtEvalInstances(
           {.set = std::string(SRMT_DATA_DIR) + "/pogema-benchmark/02-mazes-lmapf.yaml",
          .lengths = {},
          .num_seeds = 1,
          .limit = 1,
          .obs_size = 5,
          .path_planner = planner})) {
    if (inst.config.ResolvedNumAgents() == agents) instances.push_back(std::move(inst));
  }
  return instances;
}

void ExpectSameEpisodes(const Central& c, const DecentralisedEvalResult& d) {
  EXPECT_EQ(d.served.stats.missed, 0);
  ASSERT_EQ(c.actions.size(), d.served.stats.actions.size());
  EXPECT_TRUE(c.actions == d.served.stats.actions) << "actions differ";
  ASSERT_EQ(c.episodes.size(), d.served.episodes.size());
  for (size_t i = 0; i < c.episodes.size(); ++i) {
    const auto& a = c.episodes[i].metrics;
    const auto& b = d.served.episodes[i].metrics;
    EXPECT_EQ(c.episodes[i].instance, d.served.episodes[i].instance);
    EXPECT_EQ(c.episodes[i].seed, d.served.episodes[i].seed);
    EXPECT_EQ(a.isr, b.isr) << i;
    EXPECT_EQ(a.csr, b.csr) << i;
    EXPECT_EQ(a.soc, b.soc) << i;
    EXPECT_EQ(a.makespan, b.makespan) << i;
    EXPECT_EQ(a.ep_length, b.ep_length) << i;
    EXPECT_EQ(a.goals_reached, b.goals_reached) << i;
    EXPECT_EQ(a.steps, b.steps) << i;
  }
}

TEST(DecentralisedEval, BottleneckLengthsEqualCentralised) {
  const std::string ckpt = SavedModel("bn");
  auto d = Options(ckpt);
  d.eval.lengths = {3, 5, 8};
  d.eval.num_seeds = 2;
  const auto central_groups = EvaluatePolicy(d.eval);  // srmt_eval's own path
  const auto instances = env::SrmtEvalInstances(
      {.set = "bottleneck", .lengths = d.eval.lengths, .num_seeds = 2, .obs_size = 5});
  const Central c = RunCentral(ckpt, instances);
  const auto r = RunDecentralisedEvaluation(d);
  std::filesystem::remove(ckpt);
  ExpectSameEpisodes(c, r);
  // The served episodes replayed from their actions end as served, and render.
  const auto dir =
      std::filesystem::temp_directory_path() / fmt::format("srmt_decent_svg_{}", ::getpid());
  const auto files = env::RenderServedEpisodes(instances, r.served, dir.string());
  EXPECT_EQ(files.size(), c.episodes.size());
  for (const auto& f : files) EXPECT_GT(std::filesystem::file_size(f), 1000u) << f;
  std::filesystem::remove_all(dir);
  ASSERT_EQ(central_groups.size(), r.served.groups.size());
  for (size_t g = 0; g < central_groups.size(); ++g) {
    EXPECT_EQ(central_groups[g].group, r.served.groups[g].group);
    EXPECT_EQ(central_groups[g].episodes, r.served.groups[g].episodes);
    EXPECT_EQ(central_groups[g].isr.mean, r.served.groups[g].isr.mean);
    EXPECT_EQ(central_groups[g].csr.mean, r.served.groups[g].csr.mean);
    EXPECT_EQ(central_groups[g].soc.mean, r.served.groups[g].soc.mean);
    EXPECT_EQ(central_groups[g].makespan.mean, r.served.groups[g].makespan.mean);
  }
}

// Two environments served at once (instance i in environment i % 2, each with its own two
// agent processes): every episode's actions and metrics and the table equal the centralised
// evaluation's, and every episode replays from its environment's actions.
TEST(DecentralisedEval, TwoEnvironmentsAtOnceEqualCentralised) {
  const std::string ckpt = SavedModel("envs");
  auto d = Options(ckpt);
  d.eval.lengths = {3, 5, 8};
  d.eval.num_seeds = 2;
  d.num_envs = 2;
  const auto instances = env::SrmtEvalInstances(
      {.set = "bottleneck", .lengths = d.eval.lengths, .num_seeds = 2, .obs_size = 5});
  const Central c = RunCentral(ckpt, instances);
  const auto r = RunDecentralisedEvaluation(d);
  std::filesystem::remove(ckpt);
  EXPECT_EQ(r.agents.size(), 4u);
  EXPECT_EQ(r.served.stats.missed, 0);
  ASSERT_EQ(r.served.env_stats.size(), 2u);
  ASSERT_EQ(c.episodes.size(), r.served.episodes.size());
  size_t central_at = 0;
  std::vector<size_t> served_at(2, 0);
  std::vector<int> per_env(2, 0);
  for (size_t i = 0; i < c.episodes.size(); ++i) {
    const auto& ep = r.served.episodes[i];
    EXPECT_EQ(c.episodes[i].instance, ep.instance);
    EXPECT_EQ(c.episodes[i].seed, ep.seed);
    EXPECT_EQ(c.episodes[i].metrics.soc, ep.metrics.soc) << i;
    EXPECT_EQ(c.episodes[i].metrics.csr, ep.metrics.csr) << i;
    EXPECT_EQ(c.episodes[i].metrics.steps, ep.metrics.steps) << i;
    const int e = r.served.episode_env.at(i);
    EXPECT_EQ(size_t(e), ep.instance % 2);
    ++per_env[size_t(e)];
    const size_t n =
        size_t(ep.metrics.steps) * size_t(instances[ep.instance].config.ResolvedNumAgents());
    const auto& served = r.served.env_stats[size_t(e)].actions;
    ASSERT_LE(central_at + n, c.actions.size());
    ASSERT_LE(served_at[size_t(e)] + n, served.size());
    EXPECT_TRUE(std::equal(c.actions.begin() + ptrdiff_t(central_at),
                           c.actions.begin() + ptrdiff_t(central_at + n),
                           served.begin() + ptrdiff_t(served_at[size_t(e)])))
        << "episode " << i << " actions differ";
    central_at += n;
    served_at[size_t(e)] += n;
  }
  EXPECT_EQ(per_env[0], 3);
  EXPECT_EQ(per_env[1], 3);
  const auto dir =
      std::filesystem::temp_directory_path() / fmt::format("srmt_decent_envs_{}", ::getpid());
  EXPECT_EQ(env::RenderServedEpisodes(instances, r.served, dir.string()).size(), 6u);
  std::filesystem::remove_all(dir);
}

TEST(DecentralisedEval, BenchmarkInstanceWith64AgentsEqualsCentralised) {
  const std::string ckpt = SavedModel("bench");
  std::vector<env::EvalInstance> instances;
  for (auto& inst : env::SrmtEvalInstances(
           {.set = std::string(SRMT_DATA_DIR) + "/pogema-benchmark/01-random-mapf.yaml",
          .lengths = {},
          .num_seeds = 10,
          .limit = 1,
          .obs_size = 5})) {
    if (inst.config.ResolvedNumAgents() == 64) instances.push_back(std::move(inst));
  }
  ASSERT_EQ(instances.size(), 1u);
  auto d = Options(ckpt);
  d.instances = instances;
  const Central c = RunCentral(ckpt, instances);
  const auto r = RunDecentralisedEvaluation(d);
  std::filesystem::remove(ckpt);
  EXPECT_EQ(r.agents.size(), 64u);
  ExpectSameEpisodes(c, r);
}

// Lifelong MAPF: a Mazes instance of the LMAPF benchmark (8 agents, goal sequences, soft
// collisions, 128 steps) served to one srmt_agent per agent equals the centralised run.
TEST(DecentralisedEval, LifelongMazeInstanceEqualsCentralised) {
  const std::string ckpt = SavedModel("lmapf");
  const auto instances = MazesLmapfInstance(8, env::PathPlanner::kShortest);
  ASSERT_EQ(instances.size(), 1u);
  ASSERT_EQ(instances[0].config.on_target, env::OnTarget::kRestart);
  auto d = Options(ckpt);
  d.instances = instances;
  const Central c = RunCentral(ckpt, instances);
  const auto r = RunDecentralisedEvaluation(d);
  std::filesystem::remove(ckpt);
  EXPECT_EQ(r.agents.size(), 8u);
  ExpectSameEpisodes(c, r);
  ASSERT_EQ(r.served.episodes.size(), 1u);
  EXPECT_EQ(r.served.episodes[0].metrics.steps, 128);
}

// SRMT-FlwrPlan: the server's environments run Follower's planner for the path channel, so a
// Mazes LMAPF instance served with --path-planner follower equals the centralised run with it
// (and differs from the shortest-path one: the channel reaches the agents).
TEST(DecentralisedEval, FollowerPlannerLifelongInstanceEqualsCentralised) {
  const std::string ckpt = SavedModel("flwrplan");
  const auto instances = MazesLmapfInstance(16, env::PathPlanner::kFollower);
  ASSERT_EQ(instances.size(), 1u);
  ASSERT_EQ(instances[0].config.path_planner, env::PathPlanner::kFollower);
  auto d = Options(ckpt);
  d.instances = instances;
  const Central c = RunCentral(ckpt, instances);
  const Central shortest = RunCentral(ckpt, MazesLmapfInstance(16, env::PathPlanner::kShortest));
  const auto r = RunDecentralisedEvaluation(d);
  std::filesystem::remove(ckpt);
  EXPECT_EQ(r.agents.size(), 16u);
  ExpectSameEpisodes(c, r);
  EXPECT_FALSE(c.actions == shortest.actions) << "the path planner changed nothing";
}

// Agents that die at once (here: a program that exits) end the evaluation with an error that
// names the agent, within a second or so, not after the 120 s wait for their hello.
TEST(DecentralisedEval, AgentsThatDieBeforeTheirHelloEndItAtOnce) {
  const std::string ckpt = SavedModel("dead");
  auto d = Options(ckpt);
  d.eval.lengths = {3};
  d.eval.num_seeds = 1;
  d.agent_binary = "/bin/false";
  const auto t0 = std::chrono::steady_clock::now();
  try {
    RunDecentralisedEvaluation(d);
    ADD_FAILURE() << "an evaluation without agents succeeded";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("has exited (status 1) before it said hello"),
              std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  std::filesystem::remove(ckpt);
}

TEST(DecentralisedEval, KilledAgentStandsStillAndIsCounted) {
  const std::string ckpt = SavedModel("kill");
  auto d = Options(ckpt);
  d.eval.lengths = {10};
  d.eval.num_seeds = 1;
  // The kill comes late in the (120-step, unsolved by this untrained model) episode, so that
  // a deadline generous enough for the surviving agent on a loaded 2-core CI machine (ctest
  // runs tests in parallel) costs only the remaining steps.
  // The deadline is long (20 s per step, 400 s for the 20 steps after the kill): the server
  // must stop waiting for the dead agent once DDS drops its participant (lease 8 s in
  // local.xml's srmt_small_participant), not wait out a deadline per step.
  constexpr int kKillStep = 100;
  d.deadline_ms = 20000;
  d.record_actions = true;
  bool killed = false;
  std::chrono::steady_clock::time_point killed_at;
  d.on_step = [&](int64_t episode, int32_t step, const std::vector<pid_t>& agents) {
    if (episode == 0 && step == kKillStep && !killed) {
      ::kill(agents[1], SIGKILL);
      killed = true;
      killed_at = std::chrono::steady_clock::now();
    }
  };
  const auto r = RunDecentralisedEvaluation(d);
  const double after_kill_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  std::filesystem::remove(ckpt);
  ASSERT_TRUE(killed);
  std::printf("the episode's last %d steps after the kill took %.1f s\n",
              r.served.episodes.empty() ? 0 : r.served.episodes[0].metrics.steps - kKillStep,
              after_kill_s);
  EXPECT_LT(after_kill_s, 15.0);  // one lease and some slack, below one 20 s deadline
  const auto& s = r.served.stats;
  ASSERT_EQ(r.served.episodes.size(), 1u);
  const int steps = r.served.episodes[0].metrics.steps;
  EXPECT_GT(steps, kKillStep + 1);  // the episode went on
  EXPECT_EQ(s.steps, steps);
  ASSERT_EQ(s.missed_by_agent.size(), 2u);
  EXPECT_EQ(s.missed_by_agent[0], 0);                  // the other agent kept acting
  EXPECT_EQ(s.missed_by_agent[1], steps - kKillStep);  // every step from the kill on
  EXPECT_EQ(s.missed, steps - kKillStep);
  // The step of the kill waited for the lease; every later one did not wait for agent 1.
  EXPECT_GE(s.missed_gone, steps - kKillStep - 1);
  // From the kill on agent 1 stands still (action 0).
  for (int t = kKillStep; t < steps; ++t) EXPECT_EQ(s.actions[size_t(t) * 2 + 1], 0) << t;
  EXPECT_NE(env::DescribeStats(s).find("agent 1: "), std::string::npos);
  EXPECT_NE(env::DescribeStats(s).find("not waited for (agent gone by DDS liveliness)"),
            std::string::npos);
}

}  // namespace
}  // namespace srmt::actor
