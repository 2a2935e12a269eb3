// srmt_monitor --http: a web page of the run, served while the monitor listens to DDS. The
// monitor loop publishes each snapshot and the learner's new curve points; the page
// (learner/monitor/web/) polls GET /api/state?since=N once a second for the snapshot and the
// points after the first N, and draws them with the vendored uPlot. Read-only: no request
// changes anything, in the monitor or on the domain.
#pragma once

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "learner/monitor/fleet_view.hpp"

namespace httplib {
class Server;
}

namespace srmt::monitor {

// What the page reads: the latest snapshot and every curve point so far.
class DashboardState {
 public:
  // Replaces the snapshot and appends the points of `curve` not published yet.
  void Publish(const Snapshot& snapshot, const std::vector<CurveSample>& curve);
  // {"snapshot": ..., "curve_total": M, "curve_from": N, "curve": [point N, ..., point M-1]};
  // a point is {"wall_s": ..., name: value, ...} (non-finite values as null).
  nlohmann::json State(size_t since) const;

 private:
  mutable std::mutex mutex_;
  nlohmann::json snapshot_;
  std::vector<nlohmann::json> curve_;
};

class Dashboard {
 public:
  // Listens on `bind`:`port` (0: a free port) in a thread of its own; throws naming the
  // address when it cannot.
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
