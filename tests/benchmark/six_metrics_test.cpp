// The six high-level metrics on a small hand-made set of results, and the published layout
// round trip.
#include "env_server/benchmark/six_metrics.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "env_server/benchmark/lmapf_suite.hpp"

namespace srmt::env {
namespace {

InstanceResult R(const std::string& algo, std::optional<std::string> map, std::optional<int64_t> n,
                 std::optional<int64_t> seed, std::map<std::string, double> metrics) {
  InstanceResult r;
  r.algorithm = algo;
  r.map_name = std::move(map);
  r.num_agents = n;
  r.seed = seed;
  r.metrics = std::move(metrics);
  return r;
}

SuiteResults HandMade() {
  SuiteResults s;
  s["01-random"]["X"] = {
      R("X", "a", 8, {}, {{"avg_throughput", 1.0}, {"a_collisions", 256}, {"o_collisions", 0}}),
      R("X", "b", 8, {}, {{"avg_throughput", 2.0}, {"a_collisions", 0}, {"o_collisions", 0}})};
  // Y has no collision counts (as RHCR in the published files).
  s["01-random"]["Y"] = {R("Y", "b", 8, {}, {{"avg_throughput", 4.0}}),
                         R("Y", "a", 8, {}, {{"avg_throughput", 2.0}})};
  s["01-random"]["Z"] = {R("Z", "a", 8, {}, {{"avg_throughput", 4.0}})};
  s["02-mazes"]["X"] = {R("X", "m", 16, {}, {{"avg_throughput", 0.0}})};
  s["02-mazes"]["Y"] = {R("Y", "m", 16, {}, {{"avg_throughput", 0.0}})};
  s["02-mazes"]["Z"] = {R("Z", "m", 16, {}, {{"avg_throughput", 0.0}})};
  s["03-warehouse"]["X"] = {R("X", {}, 32, 0, {{"runtime", 3.2}}),
                            R("X", {}, 64, 0, {{"runtime", 12.8}})};
  s["03-warehouse"]["Y"] = {R("Y", {}, 32, 0, {{"runtime", 3.2}}),
                            R("Y", {}, 64, 0, {{"runtime", 3.2}})};
  s["06-pathfinding"]["X"] = {R("X", "city", {}, 0, {{"ep_length", 100}}),
                              R("X", "city", {}, 1, {{"ep_length", 0}})};
  s["06-pathfinding"]["Y"] = {R("Y", "city", {}, 0, {{"ep_length", 200}}),
                              R("Y", "city", {}, 1, {{"ep_length", 50}})};
  return s;
}

TEST(SixMetrics, HandMadeTwoMethods) {
  const std::vector<std::string> methods = {"X", "Y"};
  const SixMetrics m = ComputeSixMetrics(HandMade(), methods);
  // Performance: instance a: X 1/2, Y 1; b: X 2/4, Y 1; the mazes instance (best 0) is left out.
  EXPECT_DOUBLE_EQ(m.value.at("Performance").at("X"), 0.5);
  EXPECT_DOUBLE_EQ(m.value.at("Performance").at("Y"), 1.0);
  EXPECT_EQ(m.instances.at("Performance"), 3u);
  // Coordination: X 256 collisions / (256 * 8) on one of three instances; Y has none recorded.
  EXPECT_DOUBLE_EQ(m.value.at("Coordination").at("X"), 1.0 - 0.125 / 3.0);
  EXPECT_DOUBLE_EQ(m.value.at("Coordination").at("Y"), 1.0);
  // Scalability: runtime per agent X 0.1 then 0.2 (ratio 0.5), Y 0.1 then 0.05 (2, capped at 1).
  EXPECT_DOUBLE_EQ(m.value.at("Scalability").at("X"), 0.5);
  EXPECT_DOUBLE_EQ(m.value.at("Scalability").at("Y"), 1.0);
  // Pathfinding: seed 0: X 100/100, Y 100/200; seed 1: X 0 (no length), Y 50/50.
  EXPECT_DOUBLE_EQ(m.value.at("Pathfinding").at("X"), 0.5);
  EXPECT_DOUBLE_EQ(m.value.at("Pathfinding").at("Y"), 0.75);
  // No results for these sets: no values, nobody compared.
  EXPECT_EQ(m.value.count("Cooperation"), 0u);
  EXPECT_TRUE(m.compared.at("Out-of-Distribution").empty());
}

TEST(SixMetrics, ComparedSetChangesRatiosAndJoin) {
  // Z has only instance a of Random: the join keeps a (and the mazes instance) for everyone.
  const std::vector<std::string> methods = {"X", "Y", "Z"};
  const SixMetrics m = ComputeSixMetrics(HandMade(), methods);
  EXPECT_EQ(m.instances.at("Performance"), 2u);
  EXPECT_DOUBLE_EQ(m.value.at("Performance").at("X"), 0.25);
  EXPECT_DOUBLE_EQ(m.value.at("Performance").at("Y"), 0.5);
  EXPECT_DOUBLE_EQ(m.value.at("Performance").at("Z"), 1.0);
  // Z has no warehouse results: Scalability compares X and Y only.
  EXPECT_EQ(m.compared.at("Scalability"), (std::vector<std::string>{"X", "Y"}));
  EXPECT_EQ(m.value.at("Scalability").count("Z"), 0u);
}

TEST(Results, PublishedLayoutRoundTrip) {
  const std::vector<InstanceResult> in = {
      R("pibt", "validation-mazes-seed-000", 8, {}, {{"avg_throughput", 1.25}, {"runtime", 0.5}}),
      R("pibt", {}, 32, 7, {{"avg_throughput", 2.0}})};
  const auto out = ParseResults(ResultsToJson(in), "round trip");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].Key(), "map_name=validation-mazes-seed-000|num_agents=8");
  EXPECT_EQ(out[1].Key(), "num_agents=32|seed=7");
  EXPECT_DOUBLE_EQ(out[0].Metric("avg_throughput"), 1.25);
  EXPECT_EQ(out[1].algorithm, "pibt");
  EXPECT_THROW(ParseResults("{\"metrics\": 1}", "bad"), std::invalid_argument);
  EXPECT_THROW(ParseResults("[{\"metrics\": {\"x\": \"y\"}}]", "bad"), std::invalid_argument);
}

TEST(Results, PublishedFilesLoadAndJoin) {
  const auto dir = std::filesystem::path(SRMT_DATA_DIR) / "pogema-benchmark/results-lmapf";
  const SetResults random = LoadSetResults(dir / "01-random");
  ASSERT_EQ(random.at("RHCR").size(), 768u);
  const std::vector<std::string> two = {"RHCR", "Follower"};
  EXPECT_EQ(JoinInstances(random, two).size(), 768u);
  const SetResults warehouse = LoadSetResults(dir / "03-warehouse");
  const std::vector<std::string> with_mats = {"RHCR", "MATS-LP"};
  EXPECT_EQ(JoinInstances(warehouse, with_mats).size(), 300u);  // MATS-LP ran seeds 0..49 only
}

TEST(Results, PublishedEpLengthConvention) {
  EXPECT_DOUBLE_EQ(PublishedEpLength(206.0, OnTarget::kNothing), 205.0);
  EXPECT_DOUBLE_EQ(PublishedEpLength(12.5, OnTarget::kFinish), 12.5);
  EXPECT_DOUBLE_EQ(PublishedEpLength(512.0, OnTarget::kRestart), 512.0);
}

// One agent on a city map: the shortest path is optimal, so shortest-path's Pathfinding results
// equal the published RHCR ones (also optimal there) instance by instance, ep_length counted as
// the published files count it (makespan - 1).
TEST(Results, PathfindingShortestPathEqualsPublishedRhcr) {
  const auto data = std::filesystem::path(SRMT_DATA_DIR);
  const auto out = std::filesystem::path(::testing::TempDir()) / "srmt-pathfinding-test";
  std::filesystem::remove_all(out);
  LmapfSuiteOptions options;
  options.sets = {"pathfinding"};
  options.limit = 8;
  options.num_threads = 2;
  options.data_dir = data;
  options.out_dir = out;
  options.method = "shortest-path";
  std::ostringstream log;
  RunLmapfSuite(
      options, BaselinePolicyFactory("shortest-path"), [](EvalInstance&) {}, log);
  const SetResults results = LoadSetResults(out / "06-pathfinding");
  const auto& mine = results.at("shortest-path");
  ASSERT_EQ(mine.size(), 8u);
  const auto rhcr = LoadResults(data / "pogema-benchmark/results-lmapf/06-pathfinding/RHCR.json");
  std::map<std::string, const InstanceResult*> by_key;
  for (const auto& r : rhcr) by_key[r.Key()] = &r;
  for (const auto& r : mine) {
    ASSERT_TRUE(by_key.count(r.Key())) << r.Key();
    const InstanceResult& ref = *by_key.at(r.Key());
    EXPECT_DOUBLE_EQ(r.Metric("CSR"), 1.0) << r.Key();
    EXPECT_DOUBLE_EQ(r.Metric("makespan"), ref.Metric("makespan")) << r.Key();
    EXPECT_DOUBLE_EQ(r.Metric("SoC"), ref.Metric("SoC")) << r.Key();
    EXPECT_DOUBLE_EQ(r.Metric("ep_length"), ref.Metric("ep_length")) << r.Key();
    EXPECT_DOUBLE_EQ(r.Metric("ep_length"), r.Metric("makespan") - 1.0) << r.Key();
  }
  // A second set's results added later: the method's tables file covers both.
  const auto text = [](const std::filesystem::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_NE(text(out / "tables-shortest-path.txt").find("Pathfinding"), std::string::npos);
  EXPECT_EQ(text(out / "tables-shortest-path.txt").find("Puzzles"), std::string::npos);
  std::filesystem::create_directories(out / "05-puzzles");
  std::vector<InstanceResult> puzzles =
      LoadResults(data / "pogema-benchmark/results-lmapf/05-puzzles/RHCR.json");
  for (auto& r : puzzles) r.algorithm = "shortest-path";
  std::ofstream(out / "05-puzzles/shortest-path.json") << ResultsToJson(puzzles);
  SummarizeLmapfResults(data, out, log);
  EXPECT_NE(text(out / "tables-shortest-path.txt").find("Pathfinding"), std::string::npos);
  EXPECT_NE(text(out / "tables-shortest-path.txt").find("Puzzles"), std::string::npos);
  std::filesystem::remove_all(out);
}

TEST(LmapfSets, Names) {
  EXPECT_EQ(FindLmapfSet("mazes").id, "02-mazes");
  EXPECT_EQ(FindLmapfSet("MovingAI").id, "04-movingai");
  EXPECT_EQ(FindLmapfSet("06-pathfinding").config, "06-pathfinding-mapf.yaml");
  EXPECT_THROW(FindLmapfSet("labyrinth"), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::env
