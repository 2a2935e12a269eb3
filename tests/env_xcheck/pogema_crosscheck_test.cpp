// Our environment against POGEMA 1.3's recorded behaviour on 260 random scenarios.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "env_server/cli/replay.hpp"
#include "env_server/cli/scenario.hpp"

namespace srmt::env {
namespace {

using nlohmann::json;

std::vector<json> ReadCases() {
  std::ifstream in(std::string(SRMT_TEST_ASSETS) + "/pogema/crosscheck-pogema-1.3.jsonl");
  EXPECT_TRUE(in.good());
  std::vector<json> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) cases.push_back(json::parse(line));
  }
  return cases;
}

// Soft collisions: POGEMA 1.3 drops agents from the agents channel in follow chains, so ours must
// show every agent POGEMA shows; obstacles and targets must be equal.
void ExpectSoftObservation(const json& ours, const json& pogema, const std::string& where) {
  ASSERT_EQ(ours.size(), pogema.size()) << where;
  for (size_t a = 0; a < ours.size(); ++a) {
    EXPECT_EQ(ours[a][0], pogema[a][0]) << where << " agent " << a << " obstacles";
    EXPECT_EQ(ours[a][2], pogema[a][2]) << where << " agent " << a << " target";
    for (size_t r = 0; r < ours[a][1].size(); ++r) {
      for (size_t c = 0; c < ours[a][1][r].size(); ++c) {
        EXPECT_GE(ours[a][1][r][c].get<double>(), pogema[a][1][r][c].get<double>())
            << where << " agent " << a << " agents channel at " << r << "," << c;
      }
    }
  }
}

TEST(PogemaCrossCheck, ReplayMatchesPogema13) {
  const auto cases = ReadCases();
  ASSERT_EQ(cases.size(), 260u);
  int with_obs = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    const json& sc = cases[i]["scenario"];
    const json& expected = cases[i]["pogema"];
    const bool obs = expected[0].contains("obs");
    with_obs += obs;
    const bool soft = sc["collision_system"] == "soft";
    ReplayOptions options;
    options.observations = obs;
    std::ostringstream out;
    Replay(ParseScenario(sc, "case " + std::to_string(i)), options, out);
    std::istringstream lines(out.str());
    std::vector<json> ours;
    for (std::string l; std::getline(lines, l);) ours.push_back(json::parse(l));
    ASSERT_EQ(ours.size(), expected.size()) << "case " << i;
    for (size_t t = 0; t < ours.size(); ++t) {
      const std::string where = "case " + std::to_string(i) + " t=" + std::to_string(t);
      for (const char* key :
           {"t", "positions", "targets", "active", "rewards", "terminated", "truncated"}) {
        EXPECT_EQ(ours[t][key], expected[t][key]) << where << " key " << key;
      }
      if (!obs) continue;
      if (soft) {
        ExpectSoftObservation(ours[t]["obs"], expected[t]["obs"], where);
      } else {
        EXPECT_EQ(ours[t]["obs"], expected[t]["obs"]) << where << " obs";
      }
    }
    if (HasFailure()) FAIL() << "stopping at the first failing case " << i << ": " << sc.dump();
  }
  EXPECT_EQ(with_obs, 80);
}

}  // namespace
}  // namespace srmt::env
