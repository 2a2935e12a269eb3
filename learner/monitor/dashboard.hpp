// srmt_monitor --http: a web page of the run, served while the monitor listens to DDS. The
// monitor loop publishes each snapshot and the learner's new curve points; the page
// (learner/monitor/web/) polls GET /api/state?since=N once a second for the snapshot and the
// points after the first N, and draws them with the vendored uPlot. Read-only: no request
// changes anything, in the monitor or on the domain.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "learner/monitor/fleet_view.hpp"

namespace srmt::monitor {

// What one client may take of the dashboard's server. The server is one event loop (Boost.Beast
// on Asio), so a connection that is slow costs a socket and a few kilobytes, never a thread:
// a real client is served while the others hang.
struct DashboardLimits {
  // Open connections at once; one more is closed at accept.
  int max_connections = 128;
  // A request head (request line and headers) must arrive whole within this, counted from the
  // connection or from the previous reply (keep-alive), however slowly it trickles in; then
  // the connection is closed.
  std::chrono::milliseconds request_timeout{10'000};
  // A reply must be taken by the client within this.
  std::chrono::milliseconds write_timeout{30'000};
  // Request line and headers together; more is answered 431 and the connection closed.
  size_t max_header_bytes = 16 * 1024;
};

// What the page reads: the latest snapshot and every curve point so far, each kept as JSON
// text (serialised once, when published), so that a reply only copies the range it needs.
class DashboardState {
 public:
  // The most points one reply carries; the page asks again for the rest.
  static constexpr size_t kMaxPointsPerReply = 5000;

  DashboardState();
  // Replaces the snapshot and appends the points of `curve` not published yet.
  void Publish(const Snapshot& snapshot, const std::vector<CurveSample>& curve);
  // {"server_id": ..., "snapshot": ..., "curve_total": M, "curve_from": N, "curve": [point N,
  // ..., at most `max_points`]}; a point is {"wall_s": ..., name: value, ...} (non-finite values
  // as null). server_id changes when the monitor restarts (the page then starts over).
  std::string State(size_t since, size_t max_points = kMaxPointsPerReply) const;

 private:
  mutable std::mutex mutex_;
  std::string server_id_;
  std::string snapshot_ = "null";
  std::vector<std::string> curve_;
};

class Dashboard {
 public:
  // Listens on `bind`:`port` (0: a free port) in a thread of its own; throws naming the
  // address when it cannot. On a loopback address, requests whose Host header names another
  // host are refused (403), so that a web page elsewhere cannot read the run through DNS
  // rebinding. GET and HEAD only; a request with a body is answered 413 without reading it,
  // Range headers are ignored (the whole resource, 200), and `limits` bound the rest.
  Dashboard(const std::string& bind, int port, DashboardLimits limits = {});
  ~Dashboard();
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  int port() const { return port_; }
  std::string url() const;
  DashboardState& state() { return state_; }
  // Connections closed at accept because max_connections were open (any thread).
  int64_t refused_connections() const;

 private:
  struct Server;
  DashboardState state_;
  std::unique_ptr<Server> server_;
  std::string bind_;
  int port_ = 0;
  std::thread thread_;
};

}  // namespace srmt::monitor
