// FleetView: status, metrics and liveliness folded into snapshots; text and JSON views.
#include "learner/monitor/fleet_view.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace srmt::monitor {
namespace {

constexpr double kRateWindowS = 5.0;  // steps/s over the heartbeats of the last 5 s

double Value(const ProcessView& p, const std::string& name, double fallback = NAN) {
  const auto it = p.values.find(name);
  return it == p.values.end() ? fallback : it->second;
}

int64_t Counter(const ProcessView& p, const std::string& name, int64_t fallback = -1) {
  const auto it = p.counters.find(name);
  return it == p.counters.end() ? fallback : it->second;
}

std::string Num(double v, const char* format = "{:.3f}") {
  return std::isnan(v) ? std::string("-") : fmt::format(fmt::runtime(format), v);
}

std::string Ago(double now, double then) {
  if (then <= 0) return "never";
  return fmt::format("{:.1f}s ago", std::max(0.0, now - then));
}

std::string Liveness(const ProcessView& p) {
  if (p.alive) return "alive";
  if (p.state == "finished") return "finished";
  return p.ever_alive ? "DEAD" : "unknown";
}

nlohmann::json ProcessJson(const ProcessView& p, double now) {
  nlohmann::json values = nlohmann::json::object();
  for (const auto& [k, v] : p.values) values[k] = FiniteOrNull(v);
  return {{"role", p.from.role},
          {"host", p.from.host},
          {"pid", p.from.pid},
          {"experiment", p.from.experiment},
          {"state", p.state},
          {"alive", p.alive},
          {"liveliness", Liveness(p)},
          {"last_seen_s_ago", p.last_seen_wall_s > 0 ? now - p.last_seen_wall_s : -1.0},
          {"changed_wall_s", p.changed_wall_s},
          {"steps_per_s", p.steps_per_s},
          {"counters", p.counters},
          {"values", values}};
}

nlohmann::json Identity(const transport::ProcessIdentity& f) {
  return {{"role", f.role}, {"host", f.host}, {"pid", f.pid}, {"experiment", f.experiment}};
}

}  // namespace

nlohmann::json FiniteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

std::string DumpJson(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

FleetView::FleetView(std::string experiment, double stale_after_s)
    : experiment_(std::move(experiment)), stale_after_s_(stale_after_s) {}

bool FleetView::Accepts(const transport::ProcessIdentity& from) const {
  return from.role != "monitor" && (experiment_.empty() || from.experiment == experiment_);
}

ProcessView& FleetView::Process(const transport::ProcessIdentity& from) {
  ProcessView& p = processes_[ProcessKey(from)];
  p.from = from;
  return p;
}

void FleetView::OnStatus(const transport::StatusMessage& s, double now) {
  if (!Accepts(s.from)) return;
  ProcessView& p = Process(s.from);
  p.state = s.state;
  p.last_seen_wall_s = now;
  p.last_status_wall_s = now;
  for (const auto& [k, v] : s.counters) p.counters[k] = v;
  // live_worker.* lists are replaced, not merged: a worker that left must disappear.
  for (auto it = p.counters.begin(); it != p.counters.end();) {
    const bool listed = std::any_of(s.counters.begin(), s.counters.end(),
                                    [&](const auto& c) { return c.first == it->first; });
    it = (!listed && it->first.rfind("live_worker.", 0) == 0) ? p.counters.erase(it) : ++it;
  }
  if (const auto it = p.counters.find("agent_steps"); it != p.counters.end()) {
    p.recent_steps.emplace_back(now, it->second);
    while (p.recent_steps.size() > 2 && now - p.recent_steps.front().first > kRateWindowS) {
      p.recent_steps.erase(p.recent_steps.begin());
    }
    const auto& [t0, n0] = p.recent_steps.front();
    const auto& [t1, n1] = p.recent_steps.back();
    if (t1 - t0 > 0.5 && n1 >= n0) p.steps_per_s = double(n1 - n0) / (t1 - t0);
  }
}

void FleetView::OnMetrics(const transport::MetricsMessage& m, double now) {
  if (!Accepts(m.from)) return;
  ProcessView& p = Process(m.from);
  p.last_seen_wall_s = now;
  // An actor's episode report repeats its names once per episode; the learner's update
  // metrics already carry the episode window's means, so the report is only recorded.
  if (!m.values.empty() && m.values.front().first == "episodes") return;
  bool update = false;
  for (const auto& [k, v] : m.values) {
    p.values[k] = v;
    update |= k == "update";
  }
  if (keep_curve_ && m.from.role == "learner" && update) {
    CurveSample c;
    c.wall_s = now;
    for (const auto& [k, v] : m.values) c.values[k] = v;
    curve_.push_back(std::move(c));
  }
}

void FleetView::OnLiveliness(const std::vector<transport::StatusWriterLiveliness>& writers) {
  for (const transport::StatusWriterLiveliness& w : writers) {
    if (!Accepts(w.from)) continue;
    Process(w.from).lease_alive = w.alive;
  }
}

std::vector<ProcessView> FleetView::Refresh(double now) {
  std::vector<ProcessView> changed;
  for (auto& [key, p] : processes_) {
    const bool alive =
        p.lease_alive && p.last_status_wall_s > 0 && now - p.last_status_wall_s < stale_after_s_;
    if (alive == p.alive) continue;
    p.alive = alive;
    p.ever_alive |= alive;
    p.changed_wall_s = now;
    changed.push_back(p);
  }
  return changed;
}

Snapshot FleetView::Take(double now) const {
  Snapshot s;
  s.wall_s = now;
  s.experiment = experiment_;
  for (const auto& [key, p] : processes_) {
    if (p.from.role == "learner") {
      // The newest learner (a restarted one replaces the old).
      if (!s.has_learner || p.alive ||
          (!s.learner.alive && p.last_seen_wall_s > s.learner.last_seen_wall_s)) {
        s.learner = p;
        s.has_learner = true;
      }
    } else if (p.from.role == "actor") {
      s.workers.push_back(p);
    } else {
      s.others.push_back(p);
    }
    if (s.experiment.empty()) s.experiment = p.from.experiment;
  }
  std::sort(s.workers.begin(), s.workers.end(), [](const ProcessView& a, const ProcessView& b) {
    const int64_t ia = Counter(a, "worker_id"), ib = Counter(b, "worker_id");
    return ia != ib ? ia < ib : ProcessKey(a.from) < ProcessKey(b.from);
  });
  for (const ProcessView& w : s.workers) {
    if (!w.alive) continue;
    ++s.live_workers;
    s.agent_steps_per_s += w.steps_per_s;
  }
  return s;
}

std::string RenderText(const Snapshot& s) {
  std::string out;
  const double now = s.wall_s;
  out +=
      fmt::format("srmt_monitor | experiment {} | {} live worker(s) | {:.0f} agent-steps/s\n",
                  s.experiment.empty() ? "?" : s.experiment, s.live_workers, s.agent_steps_per_s);
  if (s.has_learner) {
    const ProcessView& l = s.learner;
    const int64_t version = Counter(l, "weights_version", int64_t(Value(l, "weights_version", -1)));
    out += fmt::format("learner {}:{} {} ({}), seen {} | weights v{} | lists {} live worker(s)\n",
                       l.from.host, l.from.pid, l.state.empty() ? "?" : l.state, Liveness(l),
                       Ago(now, l.last_seen_wall_s), version, Counter(l, "live_workers", 0));
    out += fmt::format(
        "  steps: env {} agent {} | agent-steps/s {} (run mean) | policy lag {} (max {})\n",
        Num(Value(l, "env_steps"), "{:.0f}"), Num(Value(l, "agent_steps"), "{:.0f}"),
        Num(Value(l, "agent_steps_per_s"), "{:.0f}"), Num(Value(l, "policy_lag_mean"), "{:.2f}"),
        Num(Value(l, "policy_lag_max"), "{:.0f}"));
    out += fmt::format("  loss {} (policy {} value {} entropy {}) | KL {} | lr {}\n",
                       Num(Value(l, "loss"), "{:.4f}"), Num(Value(l, "policy_loss"), "{:.4f}"),
                       Num(Value(l, "value_loss"), "{:.4f}"), Num(Value(l, "entropy"), "{:.3f}"),
                       Num(Value(l, "kl"), "{:.5f}"), Num(Value(l, "lr"), "{:.2e}"));
    out += fmt::format(
        "  episodes {} | ISR {} CSR {} SoC {} throughput {} | chunks accepted {} rejected {}\n",
        Num(Value(l, "episodes"), "{:.0f}"), Num(Value(l, "isr")), Num(Value(l, "csr")),
        Num(Value(l, "soc"), "{:.1f}"), Num(Value(l, "avg_throughput"), "{:.3f}"),
        Num(Value(l, "accepted_chunks"), "{:.0f}"), Num(Value(l, "rejected_chunks"), "{:.0f}"));
  } else {
    out += "learner: not seen yet\n";
  }
  out += fmt::format("  {:>6} {:<24} {:>5} {:>10} {:>12} {:>8} {:>12} {:<9}\n", "worker",
                     "host:pid", "envs", "steps/s", "agent-steps", "weights", "last seen", "state");
  for (const ProcessView& w : s.workers) {
    out += fmt::format("  {:>6} {:<24} {:>5} {:>10.0f} {:>12} {:>8} {:>12} {:<9}\n",
                       Counter(w, "worker_id"), ProcessKey(w.from), Counter(w, "num_envs"),
                       w.alive ? w.steps_per_s : 0.0, Counter(w, "agent_steps", 0),
                       Counter(w, "weights_version"), Ago(now, w.last_seen_wall_s), Liveness(w));
  }
  if (s.workers.empty()) out += "  (no workers seen)\n";
  for (const ProcessView& o : s.others) {
    out += fmt::format("  {} {} {} ({}), seen {}\n", o.from.role, ProcessKey(o.from), o.state,
                       Liveness(o), Ago(now, o.last_seen_wall_s));
  }
  return out;
}

nlohmann::json SnapshotJson(const Snapshot& s) {
  nlohmann::json workers = nlohmann::json::array();
  for (const ProcessView& w : s.workers) workers.push_back(ProcessJson(w, s.wall_s));
  nlohmann::json others = nlohmann::json::array();
  for (const ProcessView& o : s.others) others.push_back(ProcessJson(o, s.wall_s));
  return {{"wall_s", s.wall_s},
          {"experiment", s.experiment},
          {"learner", s.has_learner ? ProcessJson(s.learner, s.wall_s) : nlohmann::json()},
          {"workers", workers},
          {"others", others},
          {"live_workers", s.live_workers},
          {"agent_steps_per_s", s.agent_steps_per_s}};
}

nlohmann::json StatusRecord(const transport::StatusMessage& s, double now) {
  return {{"kind", "status"},
          {"t", now},
          {"from", Identity(s.from)},
          {"state", s.state},
          {"heartbeat", s.heartbeat},
          {"sent_wall_s", s.wall_time_s},
          {"counters",
           nlohmann::json(std::map<std::string, int64_t>(s.counters.begin(), s.counters.end()))}};
}

nlohmann::json MetricsRecord(const transport::MetricsMessage& m, double now) {
  nlohmann::json values = nlohmann::json::object();
  for (const auto& [k, v] : m.values) {
    const nlohmann::json value = FiniteOrNull(v);
    auto it = values.find(k);
    if (it == values.end()) {
      values[k] = value;
    } else {
      if (!it->is_array()) *it = nlohmann::json::array({*it});
      it->push_back(value);
    }
  }
  return {{"kind", "metrics"},
          {"t", now},
          {"from", Identity(m.from)},
          {"step", m.step},
          {"sent_wall_s", m.wall_time_s},
          {"values", values}};
}

nlohmann::json LivelinessRecord(const ProcessView& p) {
  return {{"kind", "liveliness"},
          {"t", p.changed_wall_s},
          {"from", Identity(p.from)},
          {"alive", p.alive},
          {"state", p.state}};
}

}  // namespace srmt::monitor
