// RunMonitor: readers only; one loop drains the status and metrics readers every 50 ms.
#include "learner/monitor/monitor.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <thread>

#include "common/transport/metrics_channel.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/status_channel.hpp"
#include "env_server/render/learning_curves.hpp"
#include "learner/monitor/dashboard.hpp"
#include "learner/monitor/fleet_view.hpp"

namespace srmt::monitor {
namespace {

using Clock = std::chrono::steady_clock;
namespace tr = srmt::transport;

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

int WritePlots(const std::vector<CurveSample>& curve, const std::string& dir) {
  env::RunCurves run;
  for (const CurveSample& c : curve) run.lines.push_back(c.values);
  return env::WriteLearningCurves(std::span<const env::RunCurves>(&run, 1), dir);
}

}  // namespace

MonitorResult RunMonitor(const MonitorOptions& o) {
  tr::ParticipantConfig pc;
  pc.profiles_file = o.profiles_file;
  pc.domain_id = o.domain_id;
  pc.name = "srmt-monitor";
  pc.statistics = o.dds_statistics;
  tr::Participant participant(pc);
  tr::StatusReader status(participant);
  tr::MetricsReader metrics(participant);
  if (!o.dds_statistics.empty() && o.out) {
    fmt::print(*o.out, "monitor: {} Fast DDS statistics topic(s) published by this participant\n",
               participant.statistics_topics());
  }

  std::ofstream jsonl;
  if (!o.jsonl_file.empty()) {
    const auto parent = std::filesystem::path(o.jsonl_file).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    jsonl.open(o.jsonl_file);
    if (!jsonl) throw std::runtime_error("monitor: cannot write " + o.jsonl_file);
  }
  auto record = [&](const nlohmann::json& j) {
    if (jsonl) jsonl << DumpJson(j) << '\n';
  };

  if (o.http_port >= 0 && o.once) throw std::invalid_argument("--http and --once: pick one");
  std::unique_ptr<Dashboard> dashboard;
  if (o.http_port >= 0) {
    dashboard = std::make_unique<Dashboard>(o.http_bind, o.http_port);
    if (o.notes) fmt::print(*o.notes, "srmt_monitor: dashboard at {}\n", dashboard->url());
    if (o.notes && o.http_bind != "127.0.0.1" && o.http_bind != "localhost") {
      fmt::print(*o.notes,
                 "srmt_monitor: warning: --http-bind {}: plain HTTP without authentication, "
                 "readable by every host that reaches this address\n",
                 o.http_bind);
    }
    if (o.notes) o.notes->flush();
  }
  constexpr auto kPublishEvery = std::chrono::milliseconds(200);
  auto next_publish = Clock::now();

  FleetView view(o.experiment, o.stale_after_s);
  view.set_keep_curve(!o.plot_dir.empty() || dashboard);
  MonitorResult result;
  const auto t0 = Clock::now();
  auto next_view = t0 + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(o.once ? o.once_wait_s : o.refresh_s));
  auto show = [&](const Snapshot& s) {
    if (!o.out) return;
    if (o.json) {
      *o.out << DumpJson(SnapshotJson(s)) << '\n';
    } else {
      if (o.clear_screen) *o.out << "\x1b[H\x1b[2J";
      *o.out << RenderText(s);
      if (!o.clear_screen) *o.out << '\n';
    }
    o.out->flush();
  };
  bool finished = false;
  while (!(o.stop && o.stop->load())) {
    bool any = false;
    while (auto s = status.Take(std::chrono::milliseconds(0))) {
      const double now = WallNow();
      view.OnStatus(*s, now);
      if (view.Accepts(s->from)) {
        record(StatusRecord(*s, now));
        ++result.samples;
      }
      finished |= s->from.role == "learner" && s->state == "finished" && view.Accepts(s->from);
      any = true;
    }
    while (auto m = metrics.Take(std::chrono::milliseconds(0))) {
      const double now = WallNow();
      view.OnMetrics(*m, now);
      if (view.Accepts(m->from)) {
        record(MetricsRecord(*m, now));
        ++result.samples;
      }
      any = true;
    }
    view.OnLiveliness(status.writers());
    for (const ProcessView& p : view.Refresh(WallNow())) record(LivelinessRecord(p));
    if (any && jsonl) jsonl.flush();
    const auto now = Clock::now();
    if (dashboard && now >= next_publish) {
      dashboard->state().Publish(view.Take(WallNow()), view.curve());
      next_publish = now + kPublishEvery;
    }
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    if (now >= next_view) {
      show(view.Take(WallNow()));
      if (o.once) break;
      next_view = now + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(o.refresh_s));
    }
    if (o.duration_s > 0 && elapsed >= o.duration_s) break;
    if (o.until_finished && finished) {
      show(view.Take(WallNow()));
      break;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const Snapshot last = view.Take(WallNow());
  result.processes_seen =
      int(last.workers.size() + last.others.size()) + (last.has_learner ? 1 : 0);
  result.curve_points = int(view.curve().size());
  if (!o.plot_dir.empty()) result.plots_written = WritePlots(view.curve(), o.plot_dir);
  if (jsonl) {
    record({{"kind", "snapshot"}, {"t", last.wall_s}, {"snapshot", SnapshotJson(last)}});
    jsonl.flush();
  }
  return result;
}

}  // namespace srmt::monitor
