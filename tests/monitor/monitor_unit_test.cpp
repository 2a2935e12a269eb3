// FleetView folds status, metrics and liveliness into snapshots; the views and records say
// what a user and a script need.
#include <gtest/gtest.h>

#include <cmath>

#include "learner/monitor/fleet_view.hpp"

namespace srmt::monitor {
namespace {

transport::ProcessIdentity Who(const std::string& role, int pid, const std::string& exp = "e") {
  return {exp, role, "host-" + role, pid};
}

transport::StatusMessage Status(const transport::ProcessIdentity& from, const std::string& state,
                                std::vector<std::pair<std::string, int64_t>> counters) {
  transport::StatusMessage s;
  s.from = from;
  s.state = state;
  s.counters = std::move(counters);
  return s;
}

TEST(FleetView, WorkersRatesLearnerValuesAndDeadWorkers) {
  FleetView view("e");
  const auto learner = Who("learner", 10), a0 = Who("actor", 11), a1 = Who("actor", 12);
  view.OnStatus(Status(learner, "training", {{"weights_version", 4}, {"live_workers", 2}}), 100);
  for (int t = 0; t <= 4; ++t) {
    view.OnStatus(
        Status(a0, "collecting", {{"worker_id", 0}, {"num_envs", 8}, {"agent_steps", 1000 * t}}),
        100 + t);
    view.OnStatus(
        Status(a1, "collecting", {{"worker_id", 1}, {"num_envs", 8}, {"agent_steps", 500 * t}}),
        100 + t);
  }
  transport::MetricsMessage m;
  m.from = learner;
  m.values = {{"update", 1}, {"agent_steps", 4000}, {"env_steps", 2000}, {"loss", 0.5},
              {"kl", 0.01},  {"lr", 1e-4},          {"csr", 0.75}};
  view.OnMetrics(m, 104);
  m.values = {{"weights_version", 4}, {"policy_lag_mean", 0.5}};
  view.OnMetrics(m, 104);
  // Another experiment and the monitor itself are not shown.
  view.OnStatus(Status(Who("actor", 99, "other"), "collecting", {}), 104);
  view.OnStatus(Status(Who("monitor", 98), "running", {}), 104);

  view.OnStatus(Status(learner, "training", {{"weights_version", 4}, {"live_workers", 2}}), 104);
  view.OnLiveliness({{learner, true, 100}, {a0, true, 100}, {a1, true, 100}});
  EXPECT_EQ(view.Refresh(104.5).size(), 3u);
  Snapshot s = view.Take(104.5);
  ASSERT_TRUE(s.has_learner);
  ASSERT_EQ(s.workers.size(), 2u);
  EXPECT_EQ(s.live_workers, 2);
  EXPECT_NEAR(s.workers[0].steps_per_s, 1000, 1e-9);
  EXPECT_NEAR(s.workers[1].steps_per_s, 500, 1e-9);
  EXPECT_NEAR(s.agent_steps_per_s, 1500, 1e-9);
  EXPECT_DOUBLE_EQ(s.learner.values.at("kl"), 0.01);
  EXPECT_DOUBLE_EQ(s.learner.values.at("policy_lag_mean"), 0.5);
  EXPECT_EQ(view.curve().size(), 1u);
  const std::string text = RenderText(s);
  EXPECT_NE(text.find("weights v4"), std::string::npos) << text;
  EXPECT_NE(text.find("KL 0.01000"), std::string::npos) << text;
  EXPECT_NE(text.find("host-actor:12"), std::string::npos) << text;
  EXPECT_EQ(text.find("DEAD"), std::string::npos) << text;

  view.OnLiveliness({{a1, false, 105.2}});
  const auto changed = view.Refresh(105.2);
  ASSERT_EQ(changed.size(), 1u);
  EXPECT_FALSE(changed[0].alive);
  const nlohmann::json rec = LivelinessRecord(changed[0]);
  EXPECT_EQ(rec["kind"], "liveliness");
  EXPECT_EQ(rec["from"]["pid"], 12);
  EXPECT_DOUBLE_EQ(rec["t"].get<double>(), 105.2);
  s = view.Take(106);
  EXPECT_EQ(s.live_workers, 1);
  EXPECT_NE(RenderText(s).find("DEAD"), std::string::npos);
  const nlohmann::json j = SnapshotJson(s);
  EXPECT_EQ(j["workers"][1]["liveliness"], "DEAD");
  EXPECT_EQ(j["workers"][0]["counters"]["num_envs"], 8);
  // Heartbeats stop (the lease still holds): dead once they are 1.5 s old, alive again later.
  view.OnStatus(Status(learner, "training", {}), 105.5);
  EXPECT_TRUE(view.Refresh(105.4).empty());
  const auto stale = view.Refresh(105.6);  // a0's last heartbeat was at 104
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0].from.pid, 11);
  view.OnStatus(Status(a0, "collecting", {{"agent_steps", 5000}}), 105.8);
  EXPECT_EQ(view.Refresh(105.8).size(), 1u);
  EXPECT_EQ(view.Take(105.8).live_workers, 1);
}

TEST(FleetView, LiveWorkerListIsReplacedNotMerged) {
  FleetView view;
  const auto learner = Who("learner", 10);
  view.OnStatus(Status(learner, "training",
                       {{"live_workers", 2}, {"live_worker.a:1", 0}, {"live_worker.b:2", 1}}),
                1);
  view.OnStatus(Status(learner, "training", {{"live_workers", 1}, {"live_worker.a:1", 0}}), 2);
  const Snapshot s = view.Take(2);
  EXPECT_EQ(s.learner.counters.count("live_worker.b:2"), 0u);
  EXPECT_EQ(s.learner.counters.at("live_workers"), 1);
}

TEST(FleetView, MetricsRecordKeepsRepeatedNamesAsArrays) {
  transport::MetricsMessage m;
  m.from = Who("actor", 3);
  m.values = {{"episodes", 2}, {"ep.csr", 1}, {"ep.csr", 0}, {"x", NAN}};
  const nlohmann::json r = MetricsRecord(m, 5);
  EXPECT_EQ(r["values"]["ep.csr"], nlohmann::json::array({1.0, 0.0}));
  EXPECT_TRUE(r["values"]["x"].is_null());
  FleetView view;
  view.OnMetrics(m, 5);  // an episode report: recorded, not merged into the latest values
  EXPECT_EQ(view.Take(5).workers.at(0).values.count("ep.csr"), 0u);
}

}  // namespace
}  // namespace srmt::monitor
