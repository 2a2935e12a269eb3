// srmt_monitor --http: a web page of the run, served while the monitor listens to DDS. The
// monitor loop publishes each snapshot and the learner's new curve points; the page
// (learner/monitor/web/) polls GET /api/state?since=N once a second for the snapshot and the
// points after the first N, and draws them with the vendored uPlot. Read-only: no request
// changes anything, in the monitor or on the domain.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "learner/monitor/fleet_view.hpp"

namespace httplib {
class Server;
}

namespace srmt::monitor {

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
  // rebinding.
  Dashboard(const std::string& bind, int port);
  ~Dashboard();
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  int port() const { return port_; }
  std::string url() const;
  DashboardState& state() { return state_; }

 private:
  DashboardState state_;
  std::unique_ptr<httplib::Server> server_;
  std::string bind_;
  int port_ = 0;
  std::thread thread_;
};

}  // namespace srmt::monitor
