// Evaluation runs episodes to the end, aggregates by group and is independent of thread count.
#include "env_server/eval/evaluation.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "env_server/eval/eval_sets.hpp"

namespace srmt::env {
namespace {

TEST(Evaluation, ShortestPathSolvesSingleAgentOptimally) {
  EvalInstance inst;
  inst.group = "open";
  inst.grid = Grid::FromString(".....\n.....\n.....\n.....\n.....");
  inst.config.on_target = OnTarget::kFinish;
  inst.config.agents_xy = {{0, 0}};
  inst.config.targets_xy = {{{4, 4}}};
  inst.config.max_episode_steps = 64;
  const std::vector<EvalInstance> set = {inst};
  EvalOptions opt;
  opt.num_seeds = 3;
  const auto episodes = RunEvaluation(set, BaselinePolicyFactory("shortest-path"), opt);
  ASSERT_EQ(episodes.size(), 3u);
  for (const auto& e : episodes) {
    EXPECT_DOUBLE_EQ(e.metrics.isr, 1.0);
    EXPECT_DOUBLE_EQ(e.metrics.csr, 1.0);
    EXPECT_EQ(e.metrics.soc, 8);
    EXPECT_EQ(e.metrics.makespan, 8);
  }
  const auto groups = Summarize(set, episodes);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].episodes, 3);
  EXPECT_DOUBLE_EQ(groups[0].csr.mean, 1.0);
  EXPECT_DOUBLE_EQ(groups[0].csr.ci95, 0.0);
  // 3 successes of 3 episodes: the Wilson interval [0.44, 1], not the t-interval's [1, 1].
  EXPECT_NEAR(groups[0].csr_wilson.lo, Wilson95(3, 3).lo, 1e-12);
  EXPECT_EQ(groups[0].csr_wilson.hi, 1.0);
}

// CSR over episodes is a success rate: the table prints its Wilson interval, which stays in
// [0, 1] where a t-interval of 19 of 20 runs past 1; the CSV and JSON carry it as csr_lo/csr_hi.
TEST(Evaluation, CsrCarriesItsWilsonInterval) {
  GroupResult g;
  g.group = "L=3";
  g.x = 3;
  g.episodes = 20;
  std::vector<double> csr(20, 1.0);
  csr[7] = 0.0;
  g.csr = MeanWithCi(csr);
  g.csr_wilson = CountSuccesses(csr, 0.5).ci;
  g.isr = g.csr;
  EXPECT_GT(g.csr.mean + g.csr.ci95, 1.0);  // what the t-interval would say
  const std::vector<GroupResult> groups = {g};
  std::ostringstream table, csv;
  PrintTable(table, groups);
  EXPECT_NE(table.str().find("0.950 [0.764, 0.991]"), std::string::npos) << table.str();
  WriteCsv(csv, groups);
  EXPECT_NE(csv.str().find(",seeds,csr_lo,csr_hi\n"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find(",0.763869,0.991119\n"), std::string::npos) << csv.str();
  const std::string json = ToJson(groups);
  const auto doc = nlohmann::json::parse(json);
  EXPECT_NEAR(doc["groups"][0]["csr_lo"].get<double>(), 0.7639, 1e-4);
  const auto back = GroupsFromJson(json, "test");
  EXPECT_NEAR(back[0].csr_wilson.hi, 0.9911, 1e-4);
}

TEST(Evaluation, BottleneckGroupsByLengthAndIsThreadIndependent) {
  const auto set = BottleneckInstances({3, 8}, 6);
  ASSERT_EQ(set.size(), 12u);
  EXPECT_EQ(set[0].config.max_episode_steps, 2 * 3 + 100);
  EXPECT_EQ(set[6].config.max_episode_steps, 2 * 8 + 100);
  EvalOptions one, two;
  one.num_threads = 1;
  two.num_threads = 2;
  const auto a = RunEvaluation(set, BaselinePolicyFactory("random"), one);
  const auto b = RunEvaluation(set, BaselinePolicyFactory("random"), two);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].metrics.soc, b[i].metrics.soc) << i;
    EXPECT_EQ(a[i].metrics.isr, b[i].metrics.isr) << i;
  }
  const auto groups = Summarize(set, a);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].group, "L=3");
  EXPECT_EQ(groups[1].group, "L=8");
  EXPECT_EQ(groups[1].x, 8.0);
  EXPECT_EQ(groups[0].episodes, 6);
}

TEST(Evaluation, ReportsInAllFormats) {
  const auto set = BottleneckInstances({4}, 2);
  const auto groups =
      Summarize(set, RunEvaluation(set, BaselinePolicyFactory("shortest-path"), {}));
  std::ostringstream table, csv;
  PrintTable(table, groups);
  WriteCsv(csv, groups);
  EXPECT_NE(table.str().find("L=4"), std::string::npos);
  EXPECT_EQ(csv.str().rfind("group,x,episodes,isr,", 0), 0u);
  EXPECT_NE(csv.str().find("\nL=4,4,2,"), std::string::npos);
  const auto json = nlohmann::json::parse(ToJson(groups));
  ASSERT_EQ(json.at("groups").size(), 1u);
  EXPECT_EQ(json["groups"][0]["group"], "L=4");
}

// A table says what it was made of; intervals only where there are two episodes or more; a
// column that says nothing for the task (throughput of one-shot episodes, ISR..makespan of
// lifelong ones) is left out.
TEST(Evaluation, TablesCarryTheirContextAndOnlyMeaningfulNumbers) {
  EvalContext context;
  context.policy = "runs/x/final.safetensors";
  context.weights = "weights version 7, 1000 agent-steps";
  context.actions = "sampled at T = 0.7, action seed 3";
  context.set = "bottleneck";
  context.seeds = 1;
  const auto one = BottleneckInstances({4, 5}, 1);
  const auto one_seed =
      Summarize(one, RunEvaluation(one, BaselinePolicyFactory("shortest-path"), {}));
  std::ostringstream table, csv;
  PrintTable(table, one_seed, context);
  const std::string t = table.str();
  EXPECT_EQ(t.rfind("policy runs/x/final.safetensors | weights version 7, 1000 agent-steps | "
                    "actions sampled at T = 0.7, action seed 3 | set bottleneck | 1 seed per "
                    "instance\n",
                    0),
            0u)
      << t;
  EXPECT_EQ(t.find("±"), std::string::npos) << t;           // n = 1: no interval
  EXPECT_EQ(t.find("1.000 ["), std::string::npos) << t;     // nor a Wilson one
  EXPECT_EQ(t.find("throughput"), std::string::npos) << t;  // one-shot: no throughput column
  EXPECT_NE(t.find("makespan"), std::string::npos) << t;
  WriteCsv(csv, one_seed, context);
  EXPECT_NE(csv.str().find(",lifelong,policy,weights,actions,set,seeds,csr_lo,csr_hi\n"), std::string::npos);
  // The CI fields are empty for n = 1; the context's comma-holding fields are quoted.
  EXPECT_NE(csv.str().find(",0,runs/x/final.safetensors,\"weights version 7, 1000 agent-steps\","
                           "\"sampled at T = 0.7, action seed 3\",bottleneck,1,,\n"),
            std::string::npos)
      << csv.str();
  const auto json = nlohmann::json::parse(ToJson(one_seed, context));
  EXPECT_EQ(json["context"]["actions"], "sampled at T = 0.7, action seed 3");
  EXPECT_EQ(json["context"]["seeds"], 1);
  EXPECT_TRUE(json["groups"][0]["csr_ci95"].is_null());
  EXPECT_TRUE(json["groups"][0]["csr_lo"].is_null());

  const auto two = BottleneckInstances({4}, 2);
  std::ostringstream two_table;
  PrintTable(two_table,
             Summarize(two, RunEvaluation(two, BaselinePolicyFactory("shortest-path"), {})));
  EXPECT_NE(two_table.str().find("±"), std::string::npos) << two_table.str();

  // Lifelong: throughput alone.
  auto lifelong = InstancesForSet("bottleneck", 2);
  lifelong.resize(2);
  for (auto& inst : lifelong) {
    inst.config.on_target = OnTarget::kRestart;
    inst.config.max_episode_steps = 32;
  }
  std::ostringstream l;
  PrintTable(
      l, Summarize(lifelong, RunEvaluation(lifelong, BaselinePolicyFactory("shortest-path"), {})));
  EXPECT_NE(l.str().find("throughput"), std::string::npos) << l.str();
  EXPECT_EQ(l.str().find("CSR"), std::string::npos) << l.str();
}

TEST(Evaluation, BenchmarkSetLoadsAndRuns) {
  const auto set =
      BenchmarkInstances(std::string(SRMT_DATA_DIR) + "/pogema-benchmark/05-puzzles-mapf.yaml", 2);
  ASSERT_FALSE(set.empty());
  EvalOptions opt;
  opt.num_threads = 2;
  const auto groups =
      Summarize(set, RunEvaluation(set, BaselinePolicyFactory("shortest-path"), opt));
  ASSERT_FALSE(groups.empty());
  for (const auto& g : groups) {
    EXPECT_GE(g.isr.mean, 0.0);
    EXPECT_LE(g.isr.mean, 1.0);
    EXPECT_GT(g.episodes, 0);
  }
}

TEST(Evaluation, UnknownSetAndPolicyAreRejected) {
  EXPECT_THROW(InstancesForSet("no-such-set.yaml", 1), std::invalid_argument);
  EXPECT_THROW(BaselinePolicyFactory("greedy-ish"), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::env

namespace srmt::env {
namespace {

// POGEMA's wrapper counts: a move that leaves the agent in place is an obstacle collision when
// the target cell is an obstacle or off the map (POGEMA's padding ring), else an agent one.
TEST(WrapperMetrics, CollisionsAndDensityAsPogemaCountsThem) {
  const Grid grid = Grid::FromString("..#\n...\n");
  EnvConfig config;
  config.agents_xy = {{0, 0}, {0, 1}};
  config.targets_xy = {{{1, 2}}, {{1, 0}}};
  config.collision_system = CollisionSystem::kSoft;
  config.on_target = OnTarget::kNothing;
  config.obs_radius = 1;
  config.max_episode_steps = 8;
  Environment env(grid, config);
  EnvBuffers buffers(2, 1);
  env.Reset(buffers.view());
  WrapperMetricsTracker tracker(1);
  tracker.Begin(env);
  // Agent 0 up (off the map), agent 1 right (into '#'): two obstacle collisions.
  env.Step(std::vector<int32_t>{1, 4}, buffers.view());
  tracker.Record(env, std::vector<int32_t>{1, 4});
  // A swap, reverted under soft: two agent collisions.
  env.Step(std::vector<int32_t>{4, 3}, buffers.view());
  tracker.Record(env, std::vector<int32_t>{4, 3});
  // A real move is no collision.
  env.Step(std::vector<int32_t>{2, 0}, buffers.view());
  tracker.Record(env, std::vector<int32_t>{2, 0});
  const WrapperMetrics m = tracker.result();
  EXPECT_EQ(m.o_collisions, 2);
  EXPECT_EQ(m.a_collisions, 2);
  EXPECT_GT(m.avg_agents_density, 0.0);
  WrapperMetricsTracker start_only(1);
  start_only.Begin(env);  // agents now at (1,0) and (0,1)
  // (1,0): window rows 0..2 x cols -1..1: ring column (3 cells) and ring row below (2 more
  // inside cols 0..1): free (0,0),(0,1),(1,0),(1,1) -> 2 agents / 4. (0,1): as above, 2/5.
  EXPECT_DOUBLE_EQ(start_only.result().avg_agents_density, (0.5 + 0.4) / 2);
  // The benchmark's radius 5, though this environment runs with radius 1: each 11 x 11 window
  // holds the whole 4 x 5 ring (14 cells) and the '#', so 2 agents / 106 free cells.
  WrapperMetricsTracker benchmark;
  benchmark.Begin(env);
  EXPECT_DOUBLE_EQ(benchmark.result().avg_agents_density, 2.0 / 106.0);
}

}  // namespace
}  // namespace srmt::env
