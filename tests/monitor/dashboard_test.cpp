// The dashboard's server without a browser: it serves the compiled-in page and vendored chart
// library, and /api/state hands out the snapshot and only the curve points after `since`.
#include "learner/monitor/dashboard.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <vector>

namespace srmt::monitor {
namespace {

CurveSample Point(double steps, double loss) {
  CurveSample c;
  c.wall_s = 100 + steps;
  c.values = {{"agent_steps", steps}, {"loss", loss}, {"update", 1}};
  return c;
}

nlohmann::json Parse(const std::string& body) { return nlohmann::json::parse(body); }

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// A raw TCP client: what a hostile or broken one sends, byte for byte.
class RawClient {
 public:
  explicit RawClient(int port) : fd_(socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = fd_ >= 0 && connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~RawClient() {
    if (fd_ >= 0) close(fd_);
  }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;
  bool connected() const { return connected_; }
  // False once the server has closed (or reset) the connection.
  bool Send(const std::string& bytes) {
    size_t off = 0;
    while (off < bytes.size()) {
      const ssize_t n = send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return false;
      off += size_t(n);
    }
    return true;
  }
  // What arrives within `wait`, until the server closes (closed() then true).
  std::string Receive(milliseconds wait) {
    std::string got;
    const auto until = Clock::now() + wait;
    while (Clock::now() < until && !closed_) {
      pollfd p{fd_, POLLIN, 0};
      const int left = int(std::chrono::duration_cast<milliseconds>(until - Clock::now()).count());
      if (poll(&p, 1, std::max(left, 1)) <= 0) continue;
      char buf[65536];
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        closed_ = true;
        break;
      }
      got.append(buf, size_t(n));
    }
    return got;
  }
  bool closed() const { return closed_; }

 private:
  int fd_;
  bool connected_ = false;
  bool closed_ = false;
};

std::string StatusLine(const std::string& reply) { return reply.substr(0, reply.find("\r\n")); }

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

// Fifty clients that trickle a header line every 300 ms (slowloris) do not keep a real client
// from the page, and each is closed when its head's deadline runs out, however often it sends.
// (With cpp-httplib's thread per connection and per-read timeout, eight such clients took
// every thread for as long as they kept sending.)
TEST(Dashboard, ServesARealClientWhileFiftySlowOnesHangAndClosesThemAtTheDeadline) {
  DashboardLimits limits;
  limits.request_timeout = milliseconds(3000);
  Dashboard d("127.0.0.1", 0, limits);
  std::vector<std::unique_ptr<RawClient>> slow;
  for (int i = 0; i < 50; ++i) {
    slow.push_back(std::make_unique<RawClient>(d.port()));
    ASSERT_TRUE(slow.back()->connected());
    ASSERT_TRUE(slow.back()->Send("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n"));
  }
  const auto t0 = Clock::now();
  std::atomic<bool> done{false};
  std::atomic<int> closed_by_server{0};
  std::thread trickle([&] {
    std::vector<bool> gone(slow.size(), false);
    while (!done.load()) {
      for (size_t i = 0; i < slow.size(); ++i) {
        if (gone[i]) continue;
        if (!slow[i]->Send("X-Slow: 1\r\n") ||
            (slow[i]->Receive(milliseconds(1)), slow[i]->closed())) {
          gone[i] = true;
          closed_by_server.fetch_add(1);
        }
      }
      std::this_thread::sleep_for(milliseconds(300));
    }
  });
  httplib::Client c("127.0.0.1", d.port());
  c.set_read_timeout(1, 0);
  for (int i = 0; i < 10; ++i) {
    const auto start = Clock::now();
    auto page = c.Get("/");
    ASSERT_TRUE(page) << "request " << i << " failed while the slow clients hang";
    EXPECT_EQ(page->status, 200);
    EXPECT_LT(Clock::now() - start, milliseconds(1000)) << "request " << i;
  }
  EXPECT_LT(Clock::now() - t0, milliseconds(2900)) << "the real client ran into the deadline";
  EXPECT_EQ(closed_by_server.load(), 0) << "slow clients closed before their deadline";
  while (closed_by_server.load() < 50 && Clock::now() - t0 < milliseconds(6000)) {
    std::this_thread::sleep_for(milliseconds(50));
  }
  done.store(true);
  trickle.join();
  EXPECT_EQ(closed_by_server.load(), 50) << "slow clients left open past the deadline";
}

// Too many header bytes: 431 and the connection closed, nothing more read. A body (a 256 MB
// POST, or a GET with one): 413 at once, the body never read. Other methods: 405.
TEST(Dashboard, HeaderFloodsBodiesAndOtherMethodsAreRefused) {
  Dashboard d("127.0.0.1", 0);
  {
    RawClient flood(d.port());
    ASSERT_TRUE(flood.connected());
    std::string head = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    for (int i = 0; i < 2000; ++i)
      head += "X-Flood-" + std::to_string(i) + ": aaaaaaaaaaaaaaaa\r\n";
    flood.Send(head);  // may fail part way: the server closes once the limit is passed
    const std::string reply = flood.Receive(milliseconds(3000));
    EXPECT_EQ(StatusLine(reply), "HTTP/1.1 431 Request Header Fields Too Large") << reply;
    EXPECT_TRUE(flood.closed());
  }
  {
    RawClient post(d.port());
    ASSERT_TRUE(post.connected());
    ASSERT_TRUE(
        post.Send("POST /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: "
                  "268435456\r\n\r\n" +
                  std::string(4096, 'x')));
    const auto start = Clock::now();
    const std::string reply = post.Receive(milliseconds(3000));
    EXPECT_EQ(StatusLine(reply), "HTTP/1.1 413 Payload Too Large") << reply;
    EXPECT_TRUE(post.closed());
    EXPECT_LT(Clock::now() - start, milliseconds(1000));
  }
  {
    RawClient get(d.port());
    ASSERT_TRUE(
        get.Send("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\n\r\n"));
    EXPECT_EQ(StatusLine(get.Receive(milliseconds(3000))), "HTTP/1.1 413 Payload Too Large");
  }
  httplib::Client c("127.0.0.1", d.port());
  auto del = c.Delete("/api/state");
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 405);
  EXPECT_EQ(del->get_header_value("Allow"), "GET, HEAD");
  auto head = c.Head("/uPlot.iife.min.js");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_TRUE(head->body.empty());
  auto whole = c.Get("/uPlot.iife.min.js");
  ASSERT_TRUE(whole);
  EXPECT_EQ(head->get_header_value("Content-Length"), std::to_string(whole->body.size()));
  // A malformed request line: 400, closed.
  RawClient junk(d.port());
  ASSERT_TRUE(junk.Send("\x01\x02 garbage\r\n\r\n"));
  EXPECT_EQ(StatusLine(junk.Receive(milliseconds(3000))), "HTTP/1.1 400 Bad Request");
}

// A Range header with a thousand ranges gets the resource once (200, its own size), not a
// multipart reply a thousand times the request (51 MB for a 3 KB request before).
TEST(Dashboard, RangeRequestsGetTheWholeResourceOnce) {
  Dashboard d("127.0.0.1", 0);
  httplib::Client c("127.0.0.1", d.port());
  auto whole = c.Get("/uPlot.iife.min.js");
  ASSERT_TRUE(whole);
  std::string ranges = "bytes=0-";
  for (int i = 0; i < 1000; ++i) ranges += ",0-" + std::to_string(40000 + i);
  auto many = c.Get("/uPlot.iife.min.js", {{"Range", ranges}});
  ASSERT_TRUE(many);
  EXPECT_EQ(many->status, 200);
  EXPECT_EQ(many->body.size(), whole->body.size());
}

// Past max_connections a new connection is closed at accept and counted; the open ones are
// closed at their deadline, and then a real client is served again.
TEST(Dashboard, ConnectionsPastTheCapAreClosedAtAccept) {
  DashboardLimits limits;
  limits.max_connections = 8;
  limits.request_timeout = milliseconds(1000);
  Dashboard d("127.0.0.1", 0, limits);
  std::vector<std::unique_ptr<RawClient>> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(std::make_unique<RawClient>(d.port()));
  std::this_thread::sleep_for(milliseconds(100));  // accepted, in order
  std::vector<std::unique_ptr<RawClient>> extra;
  for (int i = 0; i < 12; ++i) extra.push_back(std::make_unique<RawClient>(d.port()));
  for (auto& e : extra) {
    e->Receive(milliseconds(500));
    EXPECT_TRUE(e->closed()) << "a connection past the cap was kept";
  }
  EXPECT_EQ(d.refused_connections(), 12);
  for (auto& i : idle) {
    i->Receive(milliseconds(2000));
    EXPECT_TRUE(i->closed()) << "an idle connection outlived its deadline";
  }
  httplib::Client c("127.0.0.1", d.port());
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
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
