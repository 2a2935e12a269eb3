// RunLearnerProcess: the loop on the calling thread, heartbeat and fleet metrics on another.
#include "learner/fleet/learner_process.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "common/config/config.hpp"
#include "common/config/resolve.hpp"
#include "common/transport/metrics_channel.hpp"
#include "common/transport/status_channel.hpp"
#include "learner/fleet/deaf_watch.hpp"

namespace srmt::learner {
namespace {

using Clock = std::chrono::steady_clock;
namespace tr = srmt::transport;

nlohmann::json ChunkStatsJson(const ChunkSourceStats& s, const tr::TrajectoryReaderStats& r,
                              int64_t heals, int64_t refused_episodes) {
  nlohmann::json rejected = nlohmann::json::object();
  for (size_t f = 1; f < s.rejected_by.size(); ++f) {
    rejected[ChunkFaultName(ChunkFault(f))] = s.rejected_by[f];
  }
  nlohmann::json workers = nlohmann::json::object();
  for (const auto& [id, w] : s.workers) {
    workers[std::to_string(id)] = {{"chunks", w.chunks}, {"agent_steps", w.agent_steps}};
  }
  return {{"accepted_chunks", s.accepted},
          {"rejected_chunks", s.rejected},
          {"rejected_by", rejected},
          {"policy_lag_mean", s.lag_mean()},
          {"policy_lag_max", s.lag_max},
          {"workers", workers},
          {"reader_refused", r.refused},
          {"reader_missing", r.missing},
          {"reader_deliveries", r.deliveries},
          {"reader_heals", heals},
          {"refused_episodes", refused_episodes}};
}

// What the learner heard of one actor process.
struct HeardActor {
  int64_t worker_id = 0, started_at_ms = 0;
  Clock::time_point at;  // when its latest heartbeat came
  // Its first and its latest heartbeat's send time (the sender's wall clock: the order in
  // which heartbeats of two processes are taken says nothing).
  double first_sent_s = 0.0, sent_s = 0.0;
};

// Of two live actors with one worker id (their seeds and chunk sequence numbers would
// collide), the one started later must leave, once the other sent a heartbeat after the later
// one's first (so a SIGKILLed actor, whose last heartbeat is still recent, does not turn its
// successor away):
// duplicate_worker.<host:pid> = worker id, added to `counters`. `by_id`: worker id -> its live
// actors (started_at_ms, host:pid).
void AddDuplicateWorkers(const std::map<std::string, HeardActor>& heard,
                         std::map<int64_t, std::vector<std::pair<int64_t, std::string>>>& by_id,
                         std::vector<std::pair<std::string, int64_t>>& counters) {
  for (auto& [id, actors] : by_id) {
    std::sort(actors.begin(), actors.end());
    for (size_t i = 1; i < actors.size(); ++i) {
      const HeardActor& later = heard.at(actors[i].second);
      const bool other_alive = std::any_of(actors.begin(), actors.begin() + i, [&](auto& a) {
        return heard.at(a.second).sent_s > later.first_sent_s;
      });
      if (other_alive) counters.emplace_back("duplicate_worker." + actors[i].second, id);
    }
  }
}

}  // namespace

LearnerProcessResult RunLearnerProcess(const LearnerProcessOptions& o) {
  const config::Config& cfg = o.config;
  const fleet::FleetMember member = fleet::ResolveFleetMember(o, cfg, "srmt-learner");
  const model::ModelConfig& model_cfg = member.model;
  const std::string& experiment = member.experiment;
  const tr::ParticipantConfig& pc = member.participant;
  tr::Participant participant(pc);
  DdsWeightsPublisher weights(participant, experiment, model_cfg);
  ChunkExpectation expected;
  expected.experiment = experiment;
  expected.shape = config::ChunkShapeFrom(cfg, model_cfg);
  DdsChunkSource chunks(participant, expected, &weights.version(), pc);
  if (o.on_chunk_source) o.on_chunk_source(chunks);
  // Episodes count only from workers whose chunks the learner takes.
  DdsEpisodeReports reports(participant, experiment, &chunks.standing());
  tr::StatusWriter status_writer(participant);
  // The same status for the actors, on their own topic (topics.hpp, kLearnerStatusTopic).
  tr::StatusWriter actors_status_writer(participant, {.topic = tr::kLearnerStatusTopic});
  tr::MetricsWriter metrics_writer(participant);
  tr::StatusReader peers(participant);  // the actors' heartbeats: which workers are alive
  const tr::ProcessIdentity me = tr::ThisProcess(experiment, "learner");
  if (o.rival_probe_s > 0) {
    const auto rival = tr::FindRival(
        peers, me,
        [&](const tr::StatusMessage& st) {
          return st.from.role == "learner" && st.from.experiment == experiment &&
                 st.state != "finished";
        },
        std::chrono::milliseconds(int64_t(o.rival_probe_s * 1000)));
    if (rival) {
      throw std::runtime_error(fmt::format(
          "another learner ({}:{}) already trains experiment '{}' on DDS domain {}: two learners "
          "would take the same chunks and the actors would switch between them; stop it, or give "
          "this one another --experiment or --domain",
          rival->from.host, rival->from.pid, experiment, o.domain_id));
    }
  }

  const int64_t started_at_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
  // Set by the fleet thread: a learner of the experiment that started before this one (the
  // probe above missed it), or the signal handler's stop; ends the loop.
  std::atomic<bool> stop_all{false};
  std::string rival_learner;
  // host:pid -> the actor's worker id, start and heartbeats, from its status (fleet thread
  // only).
  std::map<std::string, HeardActor> heard;
  DeafWatch deaf(std::chrono::duration<double>(o.heal_deaf_after_s), Clock::now());  // fleet thread
  auto status = [&](const std::string& state, int64_t heartbeat) {
    const ChunkSourceStats s = chunks.stats();
    tr::StatusMessage st;
    st.from = me;
    st.state = state;
    st.heartbeat = heartbeat;
    st.counters = {{"weights_version", weights.version().load()},
                   {"accepted_chunks", s.accepted},
                   {"rejected_chunks", s.rejected},
                   {"reader_heals", chunks.heals()},
                   {"started_at_ms", started_at_ms}};
    // The live workers: status lease held and a heartbeat (every 0.5 s) in the last 1.5 s
    // (Fast DDS 2.9 did not always report a SIGKILLed writer's lease lost with several status
    // writers matched). live_worker.<host>:<pid> = worker id.
    int64_t live = 0;
    std::vector<std::pair<std::string, int64_t>> workers;
    // worker id -> its live actors (started_at_ms, host:pid), for the duplicates below.
    std::map<int64_t, std::vector<std::pair<int64_t, std::string>>> by_id;
    for (const tr::StatusWriterLiveliness& w : peers.writers()) {
      if (!w.alive || w.from.role != "actor" || w.from.experiment != experiment) continue;
      const std::string key = tr::ProcessKey(w.from);
      const auto h = heard.find(key);
      if (h == heard.end() || Clock::now() - h->second.at > std::chrono::milliseconds(1500)) {
        continue;
      }
      ++live;
      workers.emplace_back("live_worker." + key, h->second.worker_id);
      by_id[h->second.worker_id].emplace_back(h->second.started_at_ms, key);
    }
    st.counters.emplace_back("live_workers", live);
    // The actors' copy: without the list of live workers (its size grows with the fleet and
    // every actor gets it twice a second), with the actors that must leave.
    tr::StatusMessage for_actors = st;
    AddDuplicateWorkers(heard, by_id, for_actors.counters);
    st.counters.insert(st.counters.end(), workers.begin(), workers.end());
    for (auto [w, message] :
         {std::pair{&status_writer, &st}, {&actors_status_writer, &for_actors}}) {
      try {
        w->Publish(*message);
      } catch (const std::exception& e) {
        spdlog::warn("learner: status not published: {}", e.what());
      }
    }
  };

  std::atomic<bool> done{false};
  const auto t0 = Clock::now();
  std::thread fleet([&] {
    int64_t heartbeat = 0;
    auto next_heartbeat = Clock::now();
    auto next_metrics = Clock::now() + std::chrono::duration<double>(o.metrics_every_s);
    auto next_line = Clock::now() + std::chrono::duration<double>(o.progress_every_s);
    ChunkSourceStats prev;
    auto prev_t = Clock::now();
    while (!done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (o.stop && o.stop->load()) stop_all.store(true);
      while (auto peer = peers.Take(std::chrono::milliseconds(0))) {
        if (peer->from.role == "learner" && peer->from.experiment == experiment &&
            peer->state != "finished" && (peer->from.host != me.host || peer->from.pid != me.pid)) {
          const int64_t started = tr::Counter(*peer, "started_at_ms").value_or(0);
          if (rival_learner.empty() && std::tie(started, peer->from.host, peer->from.pid) <
                                           std::tie(started_at_ms, me.host, me.pid)) {
            rival_learner = fmt::format(
                "another learner ({}:{}), started before this one, trains experiment '{}' on DDS "
                "domain {}: this one stops (two learners would take the same chunks)",
                peer->from.host, peer->from.pid, experiment, o.domain_id);
            spdlog::error("{}", rival_learner);
            stop_all.store(true);
          }
          continue;
        }
        if (peer->from.role != "actor") continue;
        const std::string key = tr::ProcessKey(peer->from);
        HeardActor& h = heard[key];
        h.at = Clock::now();
        h.sent_s = std::max(h.sent_s, peer->wall_time_s);
        if (h.first_sent_s == 0.0) h.first_sent_s = peer->wall_time_s;
        if (const auto worker = tr::Counter(*peer, "worker_id")) h.worker_id = *worker;
        if (const auto since = tr::Counter(*peer, "started_at_ms")) h.started_at_ms = *since;
        if (const auto steps = tr::Counter(*peer, "agent_steps")) {
          deaf.Heard(key, *steps + tr::Counter(*peer, "chunks_dropped").value_or(0), h.at);
        }
      }
      const auto now = Clock::now();
      if (o.heal_deaf_after_s > 0 && deaf.DueToHeal(chunks.reader_stats().deliveries, now)) {
        spdlog::warn(
            "learner: deaf for {:.0f} s (no chunk delivered while the actors' heartbeats say "
            "they keep collecting): replacing the trajectory reader with one on a new "
            "participant (heal {})",
            deaf.deaf_for().count(), chunks.heals() + 1);
        chunks.RequestHeal();
      }
      if (now >= next_heartbeat) {
        status("training", heartbeat++);
        next_heartbeat = now + std::chrono::milliseconds(500);
      }
      if (now < next_metrics && now < next_line) continue;
      const ChunkSourceStats s = chunks.stats();
      const double dt = std::chrono::duration<double>(now - prev_t).count();
      const int64_t accepted = s.accepted - prev.accepted;
      const double lag = accepted > 0 ? double(s.lag_sum - prev.lag_sum) / double(accepted) : 0.0;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      tr::MetricsMessage m;
      m.from = me;
      m.step = weights.version().load();
      m.values = {{"weights_version", double(weights.version().load())},
                  {"policy_lag_mean", lag},
                  {"policy_lag_max", double(s.lag_max)},
                  {"accepted_chunks", double(s.accepted)},
                  {"rejected_chunks", double(s.rejected)}};
      std::string per_worker;
      int alive = 0;
      // A worker is silent when the others sent chunks more than 3 s after its last one (a
      // stopped or dead actor), or when nobody sent any for 10 s; a learner update, which
      // quiets every synchronous actor at once, silences none.
      double newest_chunk_s = 0.0;
      for (const auto& [id, w] : s.workers)
        newest_chunk_s = std::max(newest_chunk_s, w.last_chunk_s);
      for (const auto& [id, w] : s.workers) {
        const auto p = prev.workers.find(id);
        const int64_t before = p == prev.workers.end() ? 0 : p->second.agent_steps;
        const double rate = dt > 0 ? double(w.agent_steps - before) / dt : 0.0;
        m.values.emplace_back(fmt::format("worker.{}.agent_steps_per_s", id), rate);
        m.values.emplace_back(fmt::format("worker.{}.agent_steps", id), double(w.agent_steps));
        const double silent_s = elapsed - w.last_chunk_s;
        const bool recent = newest_chunk_s - w.last_chunk_s <= 3.0 && silent_s < 10.0;
        alive += recent;
        m.values.emplace_back(fmt::format("worker.{}.silent_s", id), silent_s);
        per_worker += fmt::format(" w{} {:.0f}/s{}", id, rate,
                                  recent ? "" : fmt::format(" (silent {:.0f}s)", silent_s));
      }
      m.values.emplace_back("workers_sending", double(alive));
      try {
        metrics_writer.Publish(m);
      } catch (const std::exception& e) {
        spdlog::warn("learner: metrics not published: {}", e.what());
      }
      if (now >= next_line && o.progress) {
        fmt::print(*o.progress,
                   "[fleet {:>6.0f}s] workers sending {} |{} | policy lag {:.2f} (max {}) | "
                   "version={} accepted={} rejected={} writers={}\n",
                   elapsed, alive, per_worker.empty() ? " -" : per_worker, lag, s.lag_max,
                   weights.version().load(), s.accepted, s.rejected, chunks.matched_writers());
        o.progress->flush();
        next_line = now + std::chrono::duration<double>(o.progress_every_s);
      }
      next_metrics = now + std::chrono::duration<double>(o.metrics_every_s);
      prev = s;
      prev_t = now;
    }
  });

  LearnerLoopOptions lo;
  static_cast<LearnerRunSettings&>(lo) = o;
  lo.stop = &stop_all;
  // Every update's losses, KL, lr and episode window on the metrics topic (for srmt_monitor).
  const double agents = double(std::max<int64_t>(1, cfg.env.num_agents));
  lo.on_update_metrics = [&](const std::vector<std::pair<std::string, double>>& values) {
    tr::MetricsMessage m;
    m.from = me;
    m.values.reserve(values.size() + 2);
    m.values.emplace_back("update", 1.0);
    for (const auto& [name, value] : values) {
      if (name == "agent_steps") {
        m.step = int64_t(value);
        m.values.emplace_back("env_steps", value / agents);
      }
      m.values.emplace_back(name, value);
    }
    try {
      metrics_writer.Publish(m);
    } catch (const std::exception& e) {
      spdlog::warn("learner: update metrics not published: {}", e.what());
    }
  };
  LearnerProcessResult result;
  try {
    result.loop = RunLearnerLoop(lo, chunks, weights, &reports);
  } catch (...) {
    done.store(true);
    fleet.join();
    status("failed", -1);
    throw;
  }
  done.store(true);
  fleet.join();
  if (!rival_learner.empty()) {
    status("failed", -1);
    throw std::runtime_error(rival_learner);
  }
  // Actors that see "finished" end their runs; give the sample a moment to reach them.
  status("finished", -1);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  result.chunks = chunks.stats();
  result.reader = chunks.reader_stats();
  result.reader_heals = chunks.heals();
  result.malformed_episode_samples = reports.malformed();
  result.refused_episodes = reports.refused();
  if (!o.run_dir.empty()) {
    std::ofstream(std::filesystem::path(o.run_dir) / "fleet.json")
        << ChunkStatsJson(result.chunks, result.reader, result.reader_heals,
                          result.refused_episodes)
               .dump(2)
        << '\n';
  }
  return result;
}

}  // namespace srmt::learner
