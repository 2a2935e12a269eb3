// `srmt_env replay` end to end: POGEMA's documented examples (tests/assets/replay/*.json, with
// expected lines derived by hand from POGEMA's code) and every class of bad scenario.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kAssets = fs::path(SRMT_TEST_ASSETS) / "replay";

struct Result {
  int exit_code = -1;
  std::string output;
};

// Runs srmt_env with `args`; stderr is captured too when `with_stderr`.
Result RunSrmtEnv(const std::string& args, bool with_stderr) {
  const std::string cmd =
      std::string(SRMT_ENV_BIN) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<json> Lines(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(json::parse(line));
  }
  return out;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ReplayExample : public ::testing::TestWithParam<std::string> {};

TEST_P(ReplayExample, PrintsTheExpectedLines) {
  const fs::path scenario = kAssets / (GetParam() + ".json");
  const Result r = RunSrmtEnv("replay --scenario " + scenario.string(), false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto got = Lines(r.output);
  const auto want = Lines(ReadFile(kAssets / (GetParam() + ".expected.jsonl")));
  ASSERT_EQ(got.size(), want.size()) << r.output;
  for (size_t t = 0; t < want.size(); ++t) EXPECT_EQ(got[t], want[t]) << "line " << t;
}

INSTANTIATE_TEST_SUITE_P(PogemaExamples, ReplayExample,
                         ::testing::Values("issue1_block_both", "issue1_soft",
                                           "pr51_soft_follow_chain", "custom_positions_num_agents",
                                           "lifelong_goal_sequence",
                                           "priority_follow_and_contention"));

// Scenarios with a goal in another component than the agent's start, which POGEMA runs (the
// agent never arrives): every line, observations included, and the final metrics equal
// POGEMA 2.0's, recorded by `tests/env/pogema_crosscheck.py --record` into *.pogema.jsonl.
class ReplayRecordedPogema : public ::testing::TestWithParam<std::string> {};

TEST_P(ReplayRecordedPogema, MatchesEveryLineAndTheMetrics) {
  const fs::path scenario = kAssets / (GetParam() + ".json");
  const Result r =
      RunSrmtEnv("replay --observations --metrics --scenario " + scenario.string(), false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto got = Lines(r.output);
  const auto want = Lines(ReadFile(kAssets / (GetParam() + ".pogema.jsonl")));
  ASSERT_EQ(got.size(), want.size()) << r.output;
  for (size_t t = 0; t + 1 < want.size(); ++t) {
    for (const auto& [key, value] : want[t].items()) {
      if (key == "rewards") {
        ASSERT_EQ(got[t][key].size(), value.size()) << "line " << t;
        for (size_t i = 0; i < value.size(); ++i) {
          EXPECT_NEAR(got[t][key][i].get<double>(), value[i].get<double>(), 1e-6)
              << "line " << t << " agent " << i;
        }
      } else {
        EXPECT_EQ(got[t][key], value) << "line " << t << " " << key;
      }
    }
  }
  const json& metrics = want.back().at("metrics");
  ASSERT_FALSE(metrics.empty());
  for (const auto& [key, value] : metrics.items()) {
    ASSERT_TRUE(got.back().at("metrics").contains(key)) << key;
    EXPECT_NEAR(got.back()["metrics"][key].get<double>(), value.get<double>(), 1e-9) << key;
  }
}

INSTANTIATE_TEST_SUITE_P(UnreachableGoals, ReplayRecordedPogema,
                         ::testing::Values("unreachable_target", "unreachable_target_nothing",
                                           "unreachable_goal_sequence"));

TEST(Replay, ObservationsShowTheWholeFollowChain) {
  const Result r = RunSrmtEnv(
      "replay --observations --scenario " + (kAssets / "pr51_soft_follow_chain.json").string(),
      false);
  ASSERT_EQ(r.exit_code, 0);
  const auto lines = Lines(r.output);
  ASSERT_EQ(lines.size(), 2u);
  const json& obs = lines[1]["obs"];
  ASSERT_EQ(obs.size(), 3u);
  // Agents at (3,2), (3,3), (3,4): each sees all three in its centre row (POGEMA PR #51).
  const std::vector<std::vector<double>> centre_rows = {
      {0, 0, 1, 1, 1}, {0, 1, 1, 1, 0}, {1, 1, 1, 0, 0}};
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(obs[i].size(), 3u);
    EXPECT_EQ(obs[i][1][2].get<std::vector<double>>(), centre_rows[i]) << "agent " << i;
    double agents = 0, obstacles = 0, targets = 0;
    for (int row = 0; row < 5; ++row) {
      for (int c = 0; c < 5; ++c) {
        obstacles += obs[i][0][row][c].get<double>();
        agents += obs[i][1][row][c].get<double>();
        targets += obs[i][2][row][c].get<double>();
      }
    }
    EXPECT_EQ(obstacles, 0.0);  // the window stays inside the 7x7 map
    EXPECT_EQ(agents, 3.0);
    EXPECT_EQ(targets, 1.0);
    EXPECT_EQ(obs[i][2][0][0].get<double>(), 1.0);  // goal up-left, clamped to the corner
  }
  EXPECT_FALSE(lines[0]["obs"].is_null());
}

TEST(Replay, MetricsLineWhenAsked) {
  const Result r = RunSrmtEnv(
      "replay --metrics --scenario " + (kAssets / "issue1_block_both.json").string(), false);
  ASSERT_EQ(r.exit_code, 0);
  const auto lines = Lines(r.output);
  ASSERT_EQ(lines.size(), 4u);
  const json& m = lines.back()["metrics"];
  EXPECT_EQ(m["CSR"].get<double>(), 1.0);
  EXPECT_EQ(m["SoC"].get<int>(), 3);  // agent 0 arrived on step 2, agent 1 on step 1
  EXPECT_EQ(m["makespan"].get<int>(), 2);
}

struct BadCase {
  const char* file;
  const char* message;
};

class ReplayRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(ReplayRejects, ExitsNonZeroNamingTheProblem) {
  const Result r =
      RunSrmtEnv("replay --scenario " + (kAssets / "bad" / GetParam().file).string(), true);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, -1) << "crashed: " << r.output;
  EXPECT_NE(r.output.find(GetParam().message), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    BadScenarios, ReplayRejects,
    ::testing::Values(BadCase{"unknown_key.json", "unknown key 'speed'"},
                      BadCase{"unknown_collision_system.json", "collision_system 'bounce'"},
                      BadCase{"unknown_on_target.json", "on_target 'vanish'"},
                      BadCase{"unknown_pogema_version.json", "pogema_version '1.4'"},
                      BadCase{"too_few_marked_positions.json",
                              "marks only 2 possible starts and 2 possible goals"},
                      BadCase{"letters_and_agents_xy.json", "only once"},
                      BadCase{"ragged_map.json", "map row 1 has 2 cells"},
                      BadCase{"bad_map_character.json", "unknown character '%'"},
                      BadCase{"agent_on_obstacle.json", "agents_xy[0] = [0, 2] is on an obstacle"},
                      BadCase{"action_out_of_range.json", "actions[1][0]"},
                      BadCase{"action_row_length.json", "actions[0]"},
                      BadCase{"goal_count_mismatch.json", "targets_xy has 1"},
                      BadCase{"obs_radius_zero.json", "obs_radius"},
                      BadCase{"not_json.json", "not valid JSON"},
                      BadCase{"duplicate_key.json", "duplicate JSON key 'seed'"},
                      BadCase{"trailing_garbage.json", "not valid JSON"},
                      BadCase{"int_out_of_range.json",
                              "max_episode_steps: 3000000000 is out of range"},
                      BadCase{"position_out_of_range.json", "3000000000 is out of range"},
                      BadCase{"missing_file.json", "missing_file.json"}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      std::string name = param_info.param.file;
      return name.substr(0, name.find('.'));
    });

// JSON nested 100k levels deep (which once overflowed the stack) is refused with a short
// message, by replay and by bench --scenario alike.
TEST(Replay, DeeplyNestedJsonIsRefusedBriefly) {
  const fs::path path =
      fs::temp_directory_path() / ("srmt_deep_" + std::to_string(::getpid()) + ".json");
  {
    std::ofstream out(path);
    out << "{\"grid\": \"...\", \"agents_xy\": " << std::string(100000, '[')
        << std::string(100000, ']') << "}";
  }
  for (const std::string cmd : {"replay --scenario ", "bench --steps 10 --scenario "}) {
    const Result r = RunSrmtEnv(cmd + path.string(), true);
    EXPECT_EQ(r.exit_code, 1) << cmd << r.output;
    EXPECT_NE(r.output.find("nested deeper than 64 levels"), std::string::npos) << r.output;
    EXPECT_LT(r.output.size(), 400u) << r.output;
  }
  fs::remove(path);
}

TEST(Replay, UnknownOptionIsAUsageError) {
  const Result r = RunSrmtEnv("replay --scenario x.json --bogus", true);
  EXPECT_NE(r.exit_code, 0);
}

}  // namespace
