// What srmt_monitor knows about a run: the latest status and metrics of every process of an
// experiment, folded into one snapshot (learner progress, losses, episodes, a row per worker
// with its liveliness) and drawn as a terminal view or JSON. Plain C++ types only; the DDS
// side is learner/monitor/monitor.hpp.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/transport/messages.hpp"
#include "common/transport/status_channel.hpp"

namespace srmt::monitor {

// One process as the monitor sees it.
struct ProcessView {
  transport::ProcessIdentity from;
  std::string state;  // from its last status ("" before any)
  // Alive: its status writer's lease holds and its last heartbeat is recent (heartbeats come
  // every 0.5 s). Fast DDS 2.9 did not always report a SIGKILLed writer's lease as lost when
  // the reader matched several status writers (measured), so the heartbeat age decides too.
  bool alive = false;
  bool lease_alive = false;
  bool ever_alive = false;
  double last_status_wall_s = 0;
  double last_seen_wall_s = 0;  // last status or metrics sample (s since the Unix epoch)
  double changed_wall_s = 0;    // when `alive` last changed
  std::map<std::string, int64_t> counters;  // last status's counters
  std::map<std::string, double> values;     // latest value of every metric name
  // Agent-steps/s over the last few seconds, from the agent_steps counter of its heartbeats.
  double steps_per_s = 0;
  std::vector<std::pair<double, int64_t>> recent_steps;  // (wall s, agent_steps)
};

// One point of the learner's curve (one update).
struct CurveSample {
  double wall_s = 0;
  std::map<std::string, double> values;  // loss, kl, lr, csr, isr, soc, agent_steps, ...
};

struct Snapshot {
  double wall_s = 0;
  std::string experiment;
  bool has_learner = false;
  ProcessView learner;
  std::vector<ProcessView> workers;  // actors, by worker id then host:pid
  std::vector<ProcessView> others;   // env_server, ... (not the monitor itself)
  double agent_steps_per_s = 0;      // sum over live workers
  int live_workers = 0;
};

class FleetView {
 public:
  // `experiment`: only its processes count ("" = every experiment in the domain).
  // A process whose last heartbeat is older than `stale_after_s` counts as dead.
  explicit FleetView(std::string experiment = "", double stale_after_s = 1.5);

  void OnStatus(const transport::StatusMessage& s, double now_wall_s);
  void OnMetrics(const transport::MetricsMessage& m, double now_wall_s);
  // The reader's per-writer liveliness (by lease).
  void OnLiveliness(const std::vector<transport::StatusWriterLiveliness>& w);
  // Decides who is alive at `now`; returns the processes whose liveliness changed since the
  // last call (for the JSONL record; changed_wall_s = now).
  std::vector<ProcessView> Refresh(double now_wall_s);

  Snapshot Take(double now_wall_s) const;
  // The learner's updates are kept for plots only when asked (they grow with the run).
  void set_keep_curve(bool keep) { keep_curve_ = keep; }
  const std::vector<CurveSample>& curve() const { return curve_; }
  bool Accepts(const transport::ProcessIdentity& from) const;

 private:
  ProcessView& Process(const transport::ProcessIdentity& from);
  std::string experiment_;
  double stale_after_s_;
  std::map<std::string, ProcessView> processes_;  // by host:pid
  std::vector<CurveSample> curve_;
  bool keep_curve_ = true;
};

using transport::ProcessKey;

// A number for JSON: NaN and infinities are no JSON numbers and become null.
nlohmann::json FiniteOrNull(double v);
// JSON text of a record built from other processes' strings: bytes that are not UTF-8 are
// replaced (U+FFFD) instead of throwing, so one bad host name cannot stop a view or a record.
std::string DumpJson(const nlohmann::json& j);

// The terminal view (plain text, about 80 columns).
std::string RenderText(const Snapshot& s);
nlohmann::json SnapshotJson(const Snapshot& s);
// One JSONL record of a status or metrics sample (metric names that repeat, such as the
// per-episode values of an actor's episode report, become arrays).
nlohmann::json StatusRecord(const transport::StatusMessage& s, double now_wall_s);
nlohmann::json MetricsRecord(const transport::MetricsMessage& m, double now_wall_s);
nlohmann::json LivelinessRecord(const ProcessView& p);

}  // namespace srmt::monitor
