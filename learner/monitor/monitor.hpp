// srmt_monitor's run: join an experiment's DDS domain with readers only (status and metrics),
// keep a FleetView, redraw it every second, record every sample as JSON Lines, serve it as a
// live web page (--http, learner/monitor/dashboard.hpp), and draw the learner's curves as SVG
// at the end. It writes nothing to the domain.
#pragma once

#include <atomic>
#include <ostream>
#include <string>

namespace srmt::monitor {

struct MonitorOptions {
  std::string profiles_file;  // empty: $SRMT_DDS_PROFILES
  int domain_id = 0;
  std::string experiment;    // only this experiment's processes ("" = all in the domain)
  std::string jsonl_file;    // every status, metrics and liveliness sample ("" = none)
  std::string plot_dir;      // learning-curve SVGs written at the end ("" = none)
  bool once = false;         // one snapshot after `once_wait_s`, then exit
  double once_wait_s = 3.0;  // how long --once listens before printing
  bool json = false;         // snapshots as JSON (one line each) instead of the text view
  double refresh_s = 1.0;
  double stale_after_s = 1.5;   // a process silent this long (heartbeats every 0.5 s) is dead
  double duration_s = 0.0;      // > 0: exit after this long
  bool until_finished = false;  // exit once the learner reports "finished"
  bool clear_screen = false;    // redraw in place (ANSI) instead of appending views
  std::string dds_statistics;   // Fast DDS statistics topics of the monitor's own participant
  int http_port = -1;           // >= 0: serve the dashboard on this port (0: a free one)
  std::string http_bind = "127.0.0.1";  // the address it listens on (0.0.0.0: every interface)
  std::ostream* out = nullptr;          // the view; nullptr: nothing printed
  std::ostream* notes = nullptr;        // one-off lines (the dashboard's address); nullptr: none
  const std::atomic<bool>* stop = nullptr;
};

struct MonitorResult {
  int processes_seen = 0;
  int curve_points = 0;
  int plots_written = 0;
  int64_t samples = 0;  // status + metrics samples received
};

MonitorResult RunMonitor(const MonitorOptions& options);

}  // namespace srmt::monitor
