// srmt_monitor against a real fleet over loopback (local.xml, a domain of this test process):
// srmt_learner + one srmt_actor train; `srmt_monitor --once --json` shows the learner (weights
// version, losses) and the worker alive; a monitor left running records every sample, and
// after `kill -9` of the actor shows it dead within 2 s while the learner's own status stops
// listing it; at the end the monitor writes learning-curve SVGs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/monitor/fleet_fixture.hpp"

namespace srmt {
namespace {

using srmt::testing::ChildProcess;
using srmt::testing::Eventually;
using srmt::testing::kActor;
using srmt::testing::kLearner;
using srmt::testing::kMonitor;
using srmt::testing::kProfiles;
using std::chrono::milliseconds;
using std::chrono::seconds;

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

int64_t Int(const std::string& s, int64_t fallback = -1) {
  try {
    return s.empty() ? fallback : std::stoll(s);
  } catch (...) {
    return fallback;
  }
}

std::vector<nlohmann::json> ReadJsonl(const std::filesystem::path& file) {
  std::vector<nlohmann::json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::parse_error&) {
      break;  // a line still being written
    }
  }
  return out;
}

// Domain offset 57: apart from the transport (0), fleet (115) and dashboard (171) tests.
class MonitorTest : public testing::LoopbackFleetTest {
 protected:
  MonitorTest() : LoopbackFleetTest("monitor-test", 1, 57) {}
  std::vector<std::string> MonitorArgs(std::vector<std::string> extra) const {
    std::vector<std::string> a = {kMonitor,  "--domain",     domain_,       "--profile",
                                  kProfiles, "--experiment", "monitor-test"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
};

TEST_F(MonitorTest, ShowsTheFleetAndAKilledWorkerDeadWithinTwoSeconds) {
  ChildProcess& learner = Start(
      "learner",
      FleetArgs(kLearner, {"--max-env-steps", "100000000", "--max-seconds", "150", "--run-dir",
                           (dir_ / "learner").string(), "--progress-every", "1"}));
  ChildProcess& actor = Start("actor", FleetArgs(kActor, {"--worker-id", "0", "--learner-timeout",
                                                          "30", "--progress-every", "2"}));
  const auto jsonl = dir_ / "monitor.jsonl";
  ChildProcess& monitor =
      Start("monitor", MonitorArgs({"--jsonl", jsonl.string(), "--plot", (dir_ / "plots").string(),
                                    "--until-finished", "--duration", "200"}));
  auto version = [&] { return Int(learner.Value("version")); };
  ASSERT_TRUE(Eventually([&] { return version() >= 2; }, seconds(90), milliseconds(200)))
      << learner.Output();

  // A snapshot for scripts. The learner's fleet metrics (policy lag) come every 2 s and its
  // training metrics once per update; 6 s covers discovery plus two fleet periods on a busy CI
  // machine (3 s once missed the fleet metrics there).
  ChildProcess& once = Start("once", MonitorArgs({"--once", "--json", "--once-wait", "6"}));
  ASSERT_EQ(once.Wait(seconds(30)), 0) << once.Output();
  // stdout and stderr share the log: the snapshot is the line that starts with '{'.
  nlohmann::json snap;
  {
    std::istringstream lines(once.Output());
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty() && line[0] == '{') snap = nlohmann::json::parse(line);
    }
  }
  std::cout << "snapshot: " << snap.dump() << "\n";
  ASSERT_TRUE(snap["learner"].is_object());
  EXPECT_EQ(snap["learner"]["liveliness"], "alive");
  EXPECT_GE(snap["learner"]["counters"]["weights_version"].get<int64_t>(), 1);
  EXPECT_TRUE(snap["learner"]["values"].contains("loss"));
  EXPECT_TRUE(snap["learner"]["values"].contains("kl"));
  EXPECT_TRUE(snap["learner"]["values"].contains("lr"));
  EXPECT_TRUE(snap["learner"]["values"].contains("policy_lag_mean"));
  ASSERT_EQ(snap["workers"].size(), 1u);
  const nlohmann::json& w = snap["workers"][0];
  EXPECT_EQ(w["liveliness"], "alive");
  EXPECT_EQ(w["counters"]["num_envs"], 16);
  EXPECT_EQ(w["counters"]["worker_id"], 0);
  EXPECT_GT(w["counters"]["agent_steps"].get<int64_t>(), 0);
  const int actor_pid = w["pid"].get<int>();

  // The running monitor has the actor alive and the learner listing it.
  ASSERT_TRUE(Eventually(
      [&] {
        for (const auto& r : ReadJsonl(jsonl)) {
          if (r["kind"] == "status" && r["from"]["role"] == "learner" &&
              r["counters"].value("live_workers", 0) == 1)
            return true;
        }
        return false;
      },
      seconds(10)));

  actor.Kill();
  const double killed_at = WallNow();
  std::optional<double> dead_at, unlisted_at;
  ASSERT_TRUE(Eventually(
      [&] {
        for (const auto& r : ReadJsonl(jsonl)) {
          if (r["kind"] == "liveliness" && r["from"]["pid"] == actor_pid && !r["alive"]) {
            dead_at = r["t"].get<double>();
          }
          if (r["kind"] == "status" && r["from"]["role"] == "learner" &&
              r["t"].get<double>() > killed_at && r["counters"].value("live_workers", -1) == 0 &&
              !unlisted_at) {
            unlisted_at = r["t"].get<double>();
          }
        }
        return dead_at && unlisted_at;
      },
      seconds(15)))
      << "dead seen: " << dead_at.has_value()
      << ", learner stopped listing: " << unlisted_at.has_value();
  std::cout << "actor shown dead " << (*dead_at - killed_at) << " s after kill -9; the learner's "
            << "status stopped listing it after " << (*unlisted_at - killed_at) << " s\n";
  EXPECT_LT(*dead_at - killed_at, 2.0);
  EXPECT_LT(*unlisted_at - killed_at, 3.5);  // lease 1.5 s + one heartbeat period
  EXPECT_TRUE(
      Eventually([&] { return monitor.Output().find("DEAD") != std::string::npos; }, seconds(3)))
      << monitor.Output();

  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
  EXPECT_EQ(monitor.Wait(seconds(20)), 0) << monitor.Output();
  EXPECT_TRUE(std::filesystem::exists(dir_ / "plots" / "loss.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "plots" / "kl.svg"));
  int updates = 0, metrics = 0;
  for (const auto& r : ReadJsonl(jsonl)) {
    metrics += r["kind"] == "metrics";
    updates += r["kind"] == "metrics" && r["values"].contains("update");
  }
  EXPECT_GE(updates, 2);
  std::cout << "monitor recorded " << metrics << " metrics samples (" << updates << " updates)\n";
}

}  // namespace
}  // namespace srmt
