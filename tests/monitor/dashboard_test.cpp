// The dashboard's server without a browser: it serves the compiled-in page and vendored chart
// library, and /api/state hands out the snapshot and only the curve points after `since`.
#include "learner/monitor/dashboard.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace srmt::monitor {
namespace {

CurveSample Point(double steps, double loss) {
  CurveSample c;
  c.wall_s = 100 + steps;
  c.values = {{"agent_steps", steps}, {"loss", loss}, {"update", 1}};
  return c;
}

nlohmann::json Parse(const std::string& body) { return nlohmann::json::parse(body); }

TEST(DashboardState, HandsOutOnlyThePointsAfterSince) {
  DashboardState state;
  Snapshot s;
  s.experiment = "e";
  s.live_workers = 3;
  std::vector<CurveSample> curve = {Point(10, 0.5), Point(20, std::nan(""))};
  state.Publish(s, curve);
  nlohmann::json j = Parse(state.State(0));
  EXPECT_EQ(j["curve_total"], 2);
  EXPECT_EQ(j["curve_from"], 0);
  ASSERT_EQ(j["curve"].size(), 2u);
  EXPECT_EQ(j["curve"][0]["agent_steps"], 10.0);
  EXPECT_TRUE(j["curve"][1]["loss"].is_null());  // NaN is no JSON number
  EXPECT_EQ(j["snapshot"]["experiment"], "e");
  EXPECT_EQ(j["snapshot"]["live_workers"], 3);

  curve.push_back(Point(30, 0.25));
  state.Publish(s, curve);  // only the new point is added
  j = Parse(state.State(2));
  EXPECT_EQ(j["curve_total"], 3);
  ASSERT_EQ(j["curve"].size(), 1u);
  EXPECT_EQ(j["curve"][0]["agent_steps"], 30.0);
  EXPECT_EQ(Parse(state.State(7))["curve"].size(), 0u);  // past the end: nothing, not an error
  EXPECT_EQ(Parse(state.State(7))["curve_from"], 3);
  // At most max_points a reply: the page asks again from curve_from + size.
  j = Parse(state.State(0, 2));
  EXPECT_EQ(j["curve"].size(), 2u);
  EXPECT_EQ(j["curve_total"], 3);
  EXPECT_FALSE(j["server_id"].get<std::string>().empty());
  EXPECT_NE(j["server_id"], Parse(DashboardState().State(0))["server_id"]);
}

TEST(DashboardState, BytesThatAreNotUtf8DoNotBreakTheReplies) {
  DashboardState state;
  Snapshot s;
  s.experiment = "bad\xff\xfe";
  ProcessView w;
  w.from = {"e", "actor", "host\xff", 7};
  s.workers.push_back(w);
  CurveSample c = Point(1, 2);
  c.values["name\xc3"] = 1;
  state.Publish(s, {c});
  const nlohmann::json j = Parse(state.State(0));  // would throw if the body were not UTF-8
  EXPECT_EQ(j["snapshot"]["experiment"], "bad\xef\xbf\xbd\xef\xbf\xbd");  // U+FFFD twice
  EXPECT_EQ(j["snapshot"]["workers"][0]["host"], "host\xef\xbf\xbd");
  EXPECT_EQ(j["curve"].size(), 1u);
}

TEST(Dashboard, ServesThePageTheLibraryAndTheState) {
  Dashboard d("127.0.0.1", 0);
  ASSERT_GT(d.port(), 0);
  EXPECT_EQ(d.url(), "http://127.0.0.1:" + std::to_string(d.port()) + "/");
  Snapshot s;
  s.experiment = "served";
  d.state().Publish(s, {Point(5, 1.0)});

  httplib::Client c("127.0.0.1", d.port());
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("/uPlot.iife.min.js"), std::string::npos);
  EXPECT_NE(page->body.find("id=\"workers\""), std::string::npos);
  auto lib = c.Get("/uPlot.iife.min.js");
  ASSERT_TRUE(lib);
  EXPECT_EQ(lib->status, 200);
  EXPECT_NE(lib->body.find("uPlot (v1.6.32)"), std::string::npos);
  for (const char* path : {"/dashboard.js", "/dashboard.css", "/uPlot.min.css"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_GT(r->body.size(), 100u) << path;
  }
  auto state = c.Get("/api/state?since=0");
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);
  const auto j = nlohmann::json::parse(state->body);
  // A page elsewhere reaching 127.0.0.1 through DNS rebinding names its own host: refused.
  auto rebound = c.Get("/api/state", {{"Host", "attacker.example:8080"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  auto by_name = c.Get("/api/state", {{"Host", "localhost:" + std::to_string(d.port())}});
  ASSERT_TRUE(by_name);
  EXPECT_EQ(by_name->status, 200);
  EXPECT_EQ(j["snapshot"]["experiment"], "served");
  EXPECT_EQ(j["curve"].size(), 1u);
  auto bad = c.Get("/api/state?since=abc");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  auto missing = c.Get("/nothing-here");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

TEST(Dashboard, APortInUseIsAnErrorThatNamesIt) {
  Dashboard first("127.0.0.1", 0);
  try {
    Dashboard second("127.0.0.1", first.port());
    FAIL() << "a second server bound the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(Dashboard("127.0.0.1", 70000), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::monitor
