// srmt_monitor --http in a real browser: a learner and two actors train over loopback DDS,
// srmt_monitor serves the dashboard, and Debian's headless Chromium, driven over WebDriver by
// chromedriver, opens the page. The page's worker table must list both actors (by pid) alive,
// its learning curves must gain points while the page stays open, and a SIGKILLed actor must
// turn DEAD in the table.
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tests/monitor/fleet_fixture.hpp"

namespace srmt {
namespace {

using nlohmann::json;
using srmt::testing::ChildProcess;
using srmt::testing::Eventually;
using srmt::testing::kActor;
using srmt::testing::kLearner;
using srmt::testing::kMonitor;
using srmt::testing::kProfiles;
using std::chrono::milliseconds;
using std::chrono::seconds;

const std::string kChromium = SRMT_CHROMIUM;
const std::string kChromedriver = SRMT_CHROMEDRIVER;
// A TCP port nobody listens on now (the kernel's pick for port 0).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
    throw std::runtime_error("cannot find a free port");
  }
  close(fd);
  return ntohs(a.sin_port);
}

// The few W3C WebDriver commands the test needs, over chromedriver's HTTP endpoint.
class WebDriver {
 public:
  explicit WebDriver(int port) : http_("127.0.0.1", port) {
    http_.set_read_timeout(60, 0);
    http_.set_connection_timeout(5, 0);
  }
  // The browser goes with the session, also when an assertion ends the test early (killing
  // chromedriver alone would leave Chromium running).
  ~WebDriver() { Close(); }
  WebDriver(const WebDriver&) = delete;
  WebDriver& operator=(const WebDriver&) = delete;
  bool Ready() {
    auto r = http_.Get("/status");
    return r && r->status == 200 && json::parse(r->body)["value"].value("ready", false);
  }
  void Open(const std::filesystem::path& profile) {
    const json caps = {
        {"capabilities",
         {{"alwaysMatch",
           {{"browserName", "chrome"},
            {"goog:chromeOptions",
             {{"binary", kChromium},
              // As root in CI: no sandbox. The network flags keep Chromium from calling out.
              {"args",
               {"--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--disable-quic", "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--window-size=1300,1100",
                "--user-data-dir=" + profile.string()}}}}}}}}};
    session_ = Call("POST", "/session", caps)["sessionId"].get<std::string>();
  }
  void Close() {
    if (!session_.empty()) http_.Delete("/session/" + session_);
    session_.clear();
  }
  void Navigate(const std::string& url) { Call("POST", Path("/url"), {{"url", url}}); }
  json Execute(const std::string& script) {
    return Call("POST", Path("/execute/sync"), {{"script", script}, {"args", json::array()}});
  }

 private:
  std::string Path(const std::string& s) const { return "/session/" + session_ + s; }
  json Call(const std::string& method, const std::string& path, const json& body) {
    auto r = method == "POST" ? http_.Post(path, body.dump(), "application/json") : http_.Get(path);
    if (!r) throw std::runtime_error("chromedriver: no answer to " + method + " " + path);
    const json j = json::parse(r->body);
    if (r->status != 200) throw std::runtime_error("chromedriver: " + path + ": " + r->body);
    return j["value"];
  }
  httplib::Client http_;
  std::string session_;
};

// What the test reads from the page: the worker table's rows and the charts' point counts.
const char* kReadPage = R"js(
  const rows = [...document.querySelectorAll('#workers tbody tr')].map(r => ({
    pid: Number(r.dataset.pid), cells: [...r.cells].map(c => c.textContent)}));
  const points = [...document.querySelectorAll('#charts .chart')].map(c => Number(c.dataset.points));
  return {rows, points, canvases: document.querySelectorAll('#charts canvas').length,
          connection: document.getElementById('connection').className,
          experiment: document.getElementById('experiment').textContent};
)js";

// Domain offset 171: apart from the transport (0), monitor (57) and fleet (115) tests.
class DashboardBrowserTest : public testing::LoopbackFleetTest {
 protected:
  DashboardBrowserTest() : LoopbackFleetTest("dashboard-test", 2, 171) {}
};

TEST_F(DashboardBrowserTest, ListsEveryWorkerAndTheCurvesGrowInChromium) {
  ASSERT_FALSE(kChromium.empty() || kChromedriver.empty())
      << "the browser test needs Debian's chromium and chromium-driver (deploy/install-deps.sh "
         "installs them); reconfigure after installing";

  ChildProcess& learner =
      Start("learner", FleetArgs(kLearner, {"--max-env-steps", "100000000", "--max-seconds", "150",
                                            "--run-dir", (dir_ / "learner").string()}));
  std::vector<ChildProcess*> actors;
  for (int w = 0; w < 2; ++w) {
    const auto a = FleetArgs(kActor, {"--worker-id", std::to_string(w), "--learner-timeout", "30"});
    actors.push_back(&Start("actor" + std::to_string(w), a));
  }
  ChildProcess& monitor =
      Start("monitor", {kMonitor, "--domain", domain_, "--profile", kProfiles, "--experiment",
                        "dashboard-test", "--http", "0", "--duration", "200"});
  ASSERT_TRUE(monitor.WaitForOutput("dashboard at http://", seconds(20))) << monitor.Output();
  std::smatch m;
  const std::string out = monitor.Output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(dashboard at (http://[0-9.]+:[0-9]+/))")));
  const std::string url = m[1];
  std::cout << "dashboard: " << url << "\n";

  const int driver_port = FreePort();
  // Its own process group: the browser it starts goes with it even if the session is not
  // closed.
  Start("chromedriver", {kChromedriver, "--port=" + std::to_string(driver_port)}, true);
  WebDriver browser(driver_port);
  ASSERT_TRUE(Eventually([&] { return browser.Ready(); }, seconds(20)));
  browser.Open(dir_ / "chromium-profile");
  browser.Navigate(url);

  json page;
  auto both_alive = [&] {
    page = browser.Execute(kReadPage);
    if (page["rows"].size() != 2) return false;
    for (size_t i = 0; i < 2; ++i) {
      const json& row = page["rows"][i];
      if (row["pid"] != actors[i]->pid() || row["cells"][0] != std::to_string(i) ||
          row["cells"].back() != "alive")
        return false;
    }
    return true;
  };
  ASSERT_TRUE(Eventually(both_alive, seconds(90))) << page.dump();
  std::cout << "page: " << page.dump() << "\n";
  EXPECT_EQ(page["experiment"], "dashboard-test");
  EXPECT_EQ(page["connection"], "ok");
  EXPECT_EQ(page["canvases"].get<int>(), 4);  // four uPlot charts drawn

  // The curves gain points while the page stays open (no reload).
  ASSERT_TRUE(Eventually([&] { return browser.Execute(kReadPage)["points"][0].get<int>() >= 1; },
                         seconds(60)));
  const int before = browser.Execute(kReadPage)["points"][0].get<int>();
  int after = before;
  EXPECT_TRUE(Eventually(
      [&] {
        after = browser.Execute(kReadPage)["points"][0].get<int>();
        return after > before;
      },
      seconds(60)));
  std::cout << "learning-curve points on the page: " << before << " then " << after << "\n";

  // A SIGKILLed worker turns DEAD in the table.
  const int killed = actors[1]->pid();
  actors[1]->Kill();
  EXPECT_TRUE(Eventually(
      [&] {
        page = browser.Execute(kReadPage);
        for (const json& row : page["rows"]) {
          if (row["pid"] == killed) return row["cells"].back() == "DEAD";
        }
        return false;
      },
      seconds(10)))
      << page.dump();

  browser.Close();
  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
}

}  // namespace
}  // namespace srmt
