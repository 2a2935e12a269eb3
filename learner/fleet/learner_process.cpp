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

// One learner process's run: its channels, the fleet thread (heartbeats, the actors heard,
// a rival learner, the deaf reader's heal, fleet metrics) and the learner loop on the calling
// thread. RunLearnerProcess builds one and runs it.
class LearnerRun {
 public:
  explicit LearnerRun(const LearnerProcessOptions& o)
      : o_(o),
        cfg_(o.config),
        member_(fleet::ResolveFleetMember(o, cfg_, "srmt-learner")),
        experiment_(member_.experiment),
        participant_(member_.participant),
        weights_(participant_, experiment_, member_.model),
        chunks_(participant_, ExpectationOf(cfg_, member_), &weights_.version(),
                member_.participant),
        // Episodes count only from workers whose chunks the learner takes.
        reports_(participant_, experiment_, &chunks_.standing()),
        status_writer_(participant_),
        // The same status for the actors, on their own topic (topics.hpp, kLearnerStatusTopic).
        actors_status_writer_(participant_, {.topic = tr::kLearnerStatusTopic}),
        metrics_writer_(participant_),
        peers_(participant_),
        me_(tr::ThisProcess(experiment_, "learner")),
        deaf_(std::chrono::duration<double>(o.heal_deaf_after_s), Clock::now()) {
    if (o.on_chunk_source) o.on_chunk_source(chunks_);
  }

  LearnerProcessResult Run() {
    ProbeForRivals();
    started_at_ms_ = std::chrono::duration_cast<std::chrono::milliseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
    t0_ = Clock::now();
    std::thread fleet([&] { RunFleetThread(); });
    LearnerProcessResult result;
    try {
      result.loop = RunLearnerLoop(LoopOptions(), chunks_, weights_, &reports_);
    } catch (...) {
      done_.store(true);
      fleet.join();
      PublishStatus("failed", -1);
      throw;
    }
    done_.store(true);
    fleet.join();
    if (!rival_learner_.empty()) {
      PublishStatus("failed", -1);
      throw std::runtime_error(rival_learner_);
    }
    // Actors that see "finished" end their runs; give the sample a moment to reach them.
    PublishStatus("finished", -1);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    result.chunks = chunks_.stats();
    result.reader = chunks_.reader_stats();
    result.reader_heals = chunks_.heals();
    result.malformed_episode_samples = reports_.malformed();
    result.refused_episodes = reports_.refused();
    if (!o_.run_dir.empty()) {
      std::ofstream(std::filesystem::path(o_.run_dir) / "fleet.json")
          << ChunkStatsJson(result.chunks, result.reader, result.reader_heals,
                            result.refused_episodes)
                 .dump(2)
          << '\n';
    }
    return result;
  }

 private:
  static ChunkExpectation ExpectationOf(const config::Config& cfg,
                                        const fleet::FleetMember& member) {
    ChunkExpectation expected;
    expected.experiment = member.experiment;
    expected.shape = config::ChunkShapeFrom(cfg, member.model);
    return expected;
  }

  // Another live learner of this experiment, heard within rival_probe_s, is an error.
  void ProbeForRivals() {
    if (o_.rival_probe_s <= 0) return;
    const auto rival = tr::FindRival(
        peers_, me_,
        [&](const tr::StatusMessage& st) {
          return st.from.role == "learner" && st.from.experiment == experiment_ &&
                 st.state != "finished";
        },
        std::chrono::milliseconds(int64_t(o_.rival_probe_s * 1000)));
    if (rival) {
      throw std::runtime_error(fmt::format(
          "another learner ({}:{}) already trains experiment '{}' on DDS domain {}: two learners "
          "would take the same chunks and the actors would switch between them; stop it, or give "
          "this one another --experiment or --domain",
          rival->from.host, rival->from.pid, experiment_, o_.domain_id));
    }
  }

  void PublishStatus(const std::string& state, int64_t heartbeat) {
    const ChunkSourceStats s = chunks_.stats();
    tr::StatusMessage st;
    st.from = me_;
    st.state = state;
    st.heartbeat = heartbeat;
    st.counters = {{"weights_version", weights_.version().load()},
                   {"accepted_chunks", s.accepted},
                   {"rejected_chunks", s.rejected},
                   {"reader_heals", chunks_.heals()},
                   {"started_at_ms", started_at_ms_}};
    // The live workers: status lease held and a heartbeat (every 0.5 s) in the last 1.5 s
    // (Fast DDS 2.9 did not always report a SIGKILLed writer's lease lost with several status
    // writers matched). live_worker.<host>:<pid> = worker id.
    int64_t live = 0;
    std::vector<std::pair<std::string, int64_t>> workers;
    // worker id -> its live actors (started_at_ms, host:pid), for the duplicates below.
    std::map<int64_t, std::vector<std::pair<int64_t, std::string>>> by_id;
    for (const tr::StatusWriterLiveliness& w : peers_.writers()) {
      if (!w.alive || w.from.role != "actor" || w.from.experiment != experiment_) continue;
      const std::string key = tr::ProcessKey(w.from);
      const auto h = heard_.find(key);
      if (h == heard_.end() || Clock::now() - h->second.at > std::chrono::milliseconds(1500)) {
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
    AddDuplicateWorkers(heard_, by_id, for_actors.counters);
    st.counters.insert(st.counters.end(), workers.begin(), workers.end());
    for (auto [w, message] :
         {std::pair{&status_writer_, &st}, {&actors_status_writer_, &for_actors}}) {
      try {
        w->Publish(*message);
      } catch (const std::exception& e) {
        spdlog::warn("learner: status not published: {}", e.what());
      }
    }
  }

  // The fleet thread: until the loop is done, heartbeats every 0.5 s, the peers' status, the
  // deaf reader's heal and the fleet metrics.
  void RunFleetThread() {
    int64_t heartbeat = 0;
    auto next_heartbeat = Clock::now();
    next_metrics_ = Clock::now() + Seconds(o_.metrics_every_s);
    next_line_ = Clock::now() + Seconds(o_.progress_every_s);
    prev_t_ = Clock::now();
    while (!done_.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (o_.stop && o_.stop->load()) stop_all_.store(true);
      while (auto peer = peers_.Take(std::chrono::milliseconds(0))) NotePeer(*peer);
      const auto now = Clock::now();
      if (o_.heal_deaf_after_s > 0 && deaf_.DueToHeal(chunks_.reader_stats().deliveries, now)) {
        spdlog::warn(
            "learner: deaf for {:.0f} s (no chunk delivered while the actors' heartbeats say "
            "they keep collecting): replacing the trajectory reader with one on a new "
            "participant (heal {})",
            deaf_.deaf_for().count(), chunks_.heals() + 1);
        chunks_.RequestHeal();
      }
      if (now >= next_heartbeat) {
        PublishStatus("training", heartbeat++);
        next_heartbeat = now + std::chrono::milliseconds(500);
      }
      if (now >= next_metrics_ || now >= next_line_) PublishFleetMetrics(now);
    }
  }

  // A peer's status: a rival learner started before this one stops this one; an actor's
  // heartbeat updates what the learner heard of it.
  void NotePeer(const tr::StatusMessage& peer) {
    if (peer.from.role == "learner" && peer.from.experiment == experiment_ &&
        peer.state != "finished" && (peer.from.host != me_.host || peer.from.pid != me_.pid)) {
      const int64_t started = tr::Counter(peer, "started_at_ms").value_or(0);
      if (rival_learner_.empty() && std::tie(started, peer.from.host, peer.from.pid) <
                                        std::tie(started_at_ms_, me_.host, me_.pid)) {
        rival_learner_ = fmt::format(
            "another learner ({}:{}), started before this one, trains experiment '{}' on DDS "
            "domain {}: this one stops (two learners would take the same chunks)",
            peer.from.host, peer.from.pid, experiment_, o_.domain_id);
        spdlog::error("{}", rival_learner_);
        stop_all_.store(true);
      }
      return;
    }
    if (peer.from.role != "actor") return;
    const std::string key = tr::ProcessKey(peer.from);
    HeardActor& h = heard_[key];
    h.at = Clock::now();
    h.sent_s = std::max(h.sent_s, peer.wall_time_s);
    if (h.first_sent_s == 0.0) h.first_sent_s = peer.wall_time_s;
    if (const auto worker = tr::Counter(peer, "worker_id")) h.worker_id = *worker;
    if (const auto since = tr::Counter(peer, "started_at_ms")) h.started_at_ms = *since;
    if (const auto steps = tr::Counter(peer, "agent_steps")) {
      deaf_.Heard(key, *steps + tr::Counter(peer, "chunks_dropped").value_or(0), h.at);
    }
  }

  // The fleet's metrics (per worker rate and silence, policy lag) and, when due, its line.
  void PublishFleetMetrics(Clock::time_point now) {
    const ChunkSourceStats s = chunks_.stats();
    const double dt = std::chrono::duration<double>(now - prev_t_).count();
    const int64_t accepted = s.accepted - prev_.accepted;
    const double lag = accepted > 0 ? double(s.lag_sum - prev_.lag_sum) / double(accepted) : 0.0;
    const double elapsed = std::chrono::duration<double>(now - t0_).count();
    tr::MetricsMessage m;
    m.from = me_;
    m.step = weights_.version().load();
    m.values = {{"weights_version", double(weights_.version().load())},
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
    for (const auto& [id, w] : s.workers) newest_chunk_s = std::max(newest_chunk_s, w.last_chunk_s);
    for (const auto& [id, w] : s.workers) {
      const auto p = prev_.workers.find(id);
      const int64_t before = p == prev_.workers.end() ? 0 : p->second.agent_steps;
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
      metrics_writer_.Publish(m);
    } catch (const std::exception& e) {
      spdlog::warn("learner: metrics not published: {}", e.what());
    }
    if (now >= next_line_ && o_.progress) {
      fmt::print(*o_.progress,
                 "[fleet {:>6.0f}s] workers sending {} |{} | policy lag {:.2f} (max {}) | "
                 "version={} accepted={} rejected={} writers={}\n",
                 elapsed, alive, per_worker.empty() ? " -" : per_worker, lag, s.lag_max,
                 weights_.version().load(), s.accepted, s.rejected, chunks_.matched_writers());
      o_.progress->flush();
      next_line_ = now + Seconds(o_.progress_every_s);
    }
    next_metrics_ = now + Seconds(o_.metrics_every_s);
    prev_ = s;
    prev_t_ = now;
  }

  // The loop's options: this process's settings, its stop, and every update's losses, KL, lr
  // and episode window on the metrics topic (for srmt_monitor).
  LearnerLoopOptions LoopOptions() {
    LearnerLoopOptions lo;
    static_cast<LearnerRunSettings&>(lo) = o_;
    lo.stop = &stop_all_;
    const double agents = double(std::max<int64_t>(1, cfg_.env.num_agents));
    lo.on_update_metrics = [this,
                            agents](const std::vector<std::pair<std::string, double>>& values) {
      tr::MetricsMessage m;
      m.from = me_;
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
        metrics_writer_.Publish(m);
      } catch (const std::exception& e) {
        spdlog::warn("learner: update metrics not published: {}", e.what());
      }
    };
    return lo;
  }

  static Clock::duration Seconds(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }

  const LearnerProcessOptions& o_;
  const config::Config& cfg_;
  const fleet::FleetMember member_;
  const std::string& experiment_;
  tr::Participant participant_;
  DdsWeightsPublisher weights_;
  DdsChunkSource chunks_;
  DdsEpisodeReports reports_;
  tr::StatusWriter status_writer_;
  tr::StatusWriter actors_status_writer_;
  tr::MetricsWriter metrics_writer_;
  tr::StatusReader peers_;  // the actors' heartbeats: which workers are alive
  const tr::ProcessIdentity me_;
  int64_t started_at_ms_ = 0;
  Clock::time_point t0_;

  // Set by the fleet thread: a learner of the experiment that started before this one (the
  // probe missed it), or the signal handler's stop; ends the loop.
  std::atomic<bool> stop_all_{false};
  std::atomic<bool> done_{false};  // the loop ended: the fleet thread ends
  // The fleet thread's own.
  std::string rival_learner_;  // read after the thread is joined
  // host:pid -> the actor's worker id, start and heartbeats, from its status.
  std::map<std::string, HeardActor> heard_;
  DeafWatch deaf_;
  Clock::time_point next_metrics_, next_line_, prev_t_;
  ChunkSourceStats prev_;
};

}  // namespace

LearnerProcessResult RunLearnerProcess(const LearnerProcessOptions& o) {
  return LearnerRun(o).Run();
}

}  // namespace srmt::learner
