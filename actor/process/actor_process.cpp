// RunActorProcess: the worker loop on the main thread, the learner watch and heartbeat on one
// more.
#include "actor/process/actor_process.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "actor/dds/dds_seam.hpp"
#include "actor/dds/weights_relay.hpp"
#include "actor/rollout_worker.hpp"
#include "common/config/config.hpp"
#include "common/config/resolve.hpp"
#include "common/model/model.hpp"
#include "common/rollout/chunk_message.hpp"
#include "common/rollout/episode_message.hpp"
#include "common/transport/metrics_channel.hpp"
#include "common/transport/status_channel.hpp"
#include "common/util/rng.hpp"
#include "env_server/env/episodes.hpp"

namespace srmt::actor {
namespace {

using Clock = std::chrono::steady_clock;
namespace tr = srmt::transport;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// What the watcher thread knows about the learner, shared with the worker loop.
struct LearnerWatch {
  std::mutex mu;
  std::string learner;             // "host:pid" of the learner served now ("" before one is seen)
  std::atomic<int> generation{0};  // +1 for every new learner process after the first
  std::atomic<bool> ended{false};
  std::string reason;
  std::atomic<bool> session_stop{false};  // the worker's stop flag: ended or a new learner

  void End(const std::string& why) {
    std::lock_guard lock(mu);
    if (!ended.load()) reason = why;
    ended.store(true);
    session_stop.store(true);
  }
};

}  // namespace

ActorProcessResult RunActorProcess(const ActorProcessOptions& o) {
  const config::Config& cfg = o.config;
  const fleet::FleetMember member =
      fleet::ResolveFleetMember(o, cfg, fmt::format("srmt-actor-{}", o.worker_id));
  const model::ModelConfig& model_cfg = member.model;
  const std::string& experiment = member.experiment;
  const int num_envs = o.num_envs > 0 ? o.num_envs : int(cfg.sampling.num_envs_per_worker);
  const int num_actors = o.num_actors > 0 ? o.num_actors : int(cfg.sampling.num_workers);
  const int64_t num_params = int64_t(model::SrmtModel<float>(model_cfg).params().size());
  std::shared_ptr<const env::EpisodeSource> episodes = env::EpisodeSourceFrom(cfg.env);

  // Synchronous sampling as srmt_train: the fleet's actors together collect one batch per
  // version (the weights source stops waiting when the others fall silent).
  RolloutWorkerConfig wc = RolloutWorkerConfigFrom(cfg, num_envs, num_actors);
  wc.worker_id = o.worker_id;

  const tr::ParticipantConfig& pc = member.participant;
  tr::Participant participant(pc);
  // The host's weights relay (docs/scale.md): its participant, on this host's loopback only.
  std::unique_ptr<tr::Participant> host_participant;
  if (o.weights_relay != "none")
    host_participant = std::make_unique<tr::Participant>(HostParticipantConfig(pc, o.relay_domain));
  LearnerWatch watch;
  // Small chunks (the Bottleneck model's are 17 KB) need more of them in flight.
  const rollout::ChunkShape shape = config::ChunkShapeFrom(cfg, model_cfg);
  actor::DdsChunkSinkOptions sink_options;
  sink_options.experiment = experiment;
  sink_options.push_bound = std::chrono::milliseconds(int64_t(o.push_bound_s * 1000));
  if (rollout::ChunkBytes(shape) <= actor::kSmallChunkBytes) {
    sink_options.profile = actor::kTrajectoryWriterSmallProfile;
  }
  actor::DdsChunkSink sink(participant, sink_options, &watch.session_stop);
  tr::StatusWriter status_writer(participant);
  // The learner's status only (topics.hpp, kLearnerStatusTopic): actors never discover each
  // other, so the learner tells an actor whose worker id another live actor had first.
  tr::StatusReader status_reader(participant, {.topic = tr::kLearnerStatusTopic});
  tr::MetricsWriter metrics_writer(participant);
  const tr::ProcessIdentity me = tr::ThisProcess(experiment, "actor");
  const std::string duplicate_counter = "duplicate_worker." + tr::ProcessKey(me);
  const int64_t started_at_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
  // Why this actor must leave ("" when it need not): the learner lists it as the later of two
  // live actors with one worker id (their seeds and chunk sequence numbers would collide).
  auto duplicate_in = [&](const tr::StatusMessage& st) -> std::string {
    if (st.from.role != "learner" || st.from.experiment != experiment ||
        !tr::Counter(st, duplicate_counter)) {
      return "";
    }
    return fmt::format(
        "another actor, started before this one, runs as worker {} of experiment '{}' (the "
        "learner {} hears both): give this one another --worker-id",
        o.worker_id, experiment, tr::ProcessKey(st.from));
  };

  ActorProcessResult result;
  std::mutex arrivals_mu;  // guards result.weights_arrivals (the weights listener adds to it)
  std::atomic<int64_t> agent_steps{0}, version{-1};
  const auto t0 = Clock::now();
  int64_t heartbeat = 0;  // the main thread's during the probe, then the watcher's
  auto publish_heartbeat = [&](const char* state) {
    tr::StatusMessage st;
    st.from = me;
    st.state = state;
    st.heartbeat = heartbeat++;
    st.counters = {{"agent_steps", agent_steps.load()},
                   {"chunks_dropped", sink.stats().dropped},
                   {"weights_version", version.load()},
                   {"worker_id", o.worker_id},
                   {"num_envs", num_envs},
                   {"started_at_ms", started_at_ms}};
    try {
      status_writer.Publish(st);
    } catch (const std::exception& e) {
      spdlog::warn("actor {}: status not published: {}", o.worker_id, e.what());
    }
  };
  // Before collecting: heartbeats for rival_probe_s, so that a learner already there hears this
  // actor and says whether its worker id is taken.
  const auto probe_end = Clock::now() + std::chrono::milliseconds(int64_t(o.rival_probe_s * 1000));
  for (auto next = Clock::now(); Clock::now() < probe_end && !(o.stop && o.stop->load());) {
    if (Clock::now() >= next) {
      publish_heartbeat("starting");
      next = Clock::now() + std::chrono::milliseconds(500);
    }
    if (auto st = status_reader.Take(std::chrono::milliseconds(100))) {
      if (const std::string why = duplicate_in(*st); !why.empty()) throw std::runtime_error(why);
    }
  }

  std::string duplicate;  // set by the watcher (read after it is joined)
  std::thread watcher([&] {
    auto last_learner = Clock::now();
    auto next_heartbeat = Clock::now();
    while (!watch.ended.load()) {
      if (o.stop && o.stop->load()) {
        watch.End("stopped");
        break;
      }
      auto s = status_reader.Take(std::chrono::milliseconds(100));
      if (const std::string why = s ? duplicate_in(*s) : ""; !why.empty()) {
        // Started at about the same time as the other one, so the probe missed it.
        duplicate = why;
        watch.End("duplicate worker id");
      } else if (s && s->from.role == "learner" && s->from.experiment == experiment) {
        const std::string id = tr::ProcessKey(s->from);
        if (s->state == "finished") {
          if (o.exit_when_learner_finishes) watch.End("learner finished");
        } else {
          std::lock_guard lock(watch.mu);
          if (!watch.learner.empty() && watch.learner != id) {
            spdlog::info("actor {}: a new learner ({}, was {}): starting over on its weights",
                         o.worker_id, id, watch.learner);
            watch.generation.fetch_add(1);
            watch.session_stop.store(true);
          }
          watch.learner = id;
        }
        last_learner = Clock::now();
      }
      // The time budget holds while the actor waits for weights too (it once waited on
      // weights it refused past --max-seconds).
      if (o.max_seconds > 0 && Since(t0) >= o.max_seconds) watch.End("time budget");
      if (Since(last_learner) > o.learner_timeout_s) {
        watch.End(fmt::format("learner gone (no status for {:.0f} s)", o.learner_timeout_s));
      }
      if (Clock::now() >= next_heartbeat) {
        next_heartbeat = Clock::now() + std::chrono::milliseconds(500);
        publish_heartbeat(version.load() < 0 ? "waiting" : "collecting");
      }
    }
    watch.session_stop.store(true);
  });

  auto publish = [&](const tr::MetricsMessage& m) {
    try {
      metrics_writer.Publish(m);
    } catch (const std::exception& e) {
      spdlog::warn("actor {}: metrics not published: {}", o.worker_id, e.what());
    }
  };
  int64_t steps_before = 0;       // agent-steps of the sessions before this one
  rollout::RolloutTimings total;  // of the finished sessions
  auto next_progress = Clock::now() + std::chrono::duration<double>(o.progress_every_s);
  auto next_metrics = Clock::now() + std::chrono::seconds(2);
  auto report = [&](const rollout::RolloutTimings& now_total, bool progress_line) {
    const double s = Since(t0);
    const double rate = s > 0 ? double(now_total.agent_steps) / s : 0.0;
    const tr::TrajectoryWriterStats ws = sink.stats();
    tr::MetricsMessage m;
    m.from = me;
    m.step = now_total.agent_steps;
    m.values = {{"worker_id", o.worker_id},         {"agent_steps", double(now_total.agent_steps)},
                {"agent_steps_per_s", rate},        {"weights_version", double(version.load())},
                {"chunks_sent", double(ws.sent)},   {"chunks_dropped", double(ws.dropped)},
                {"env_s", now_total.env},           {"inference_s", now_total.inference},
                {"assembly_s", now_total.assembly}, {"waiting_s", now_total.waiting},
                {"pushing_s", now_total.pushing}};
    publish(m);
    if (progress_line && o.progress) {
      fmt::print(*o.progress,
                 "[actor {} {:>6.0f}s] agent-steps {:>10} | {:>7.0f}/s | weights v{} | chunks "
                 "{} sent {} dropped | time env {:.0f}s infer {:.0f}s wait {:.0f}s push {:.0f}s\n",
                 o.worker_id, s, now_total.agent_steps, rate, version.load(), ws.sent, ws.dropped,
                 now_total.env, now_total.inference, now_total.waiting, now_total.pushing);
      o.progress->flush();
    }
  };

  try {
    while (!watch.ended.load()) {
      const int generation = watch.generation.load();
      watch.session_stop.store(false);
      if (watch.ended.load()) break;
      if (watch.generation.load() != generation) continue;
      actor::DdsWeightsSourceOptions weights_options{
          experiment, num_params, std::chrono::milliseconds(int64_t(o.sync_patience_s * 1000)),
          model_cfg.ToJson()};
      {
        std::lock_guard lock(watch.mu);
        weights_options.learner = watch.learner;  // empty until the learner's status came
      }
      weights_options.on_newest = [&](int64_t v, int64_t published_ns, int64_t arrived_ns) {
        std::lock_guard lock(arrivals_mu);
        if (result.weights_arrivals.size() < ActorProcessResult::kMaxWeightsArrivals) {
          result.weights_arrivals.push_back(
              {v, double(published_ns) * 1e-6, double(arrived_ns) * 1e-6});
        }
      };
      // From the learner, or through the host's relay (this actor's own when it forwards).
      SessionWeights weights(participant, host_participant.get(), o.weights_relay, experiment,
                             weights_options,
                             std::chrono::milliseconds(int64_t(o.relay_fallback_s * 1000)));
      wc.seed = config::WorkerSeed(cfg, o.worker_id, result.sessions);
      RolloutWorker worker(wc, model_cfg, episodes, &sink, &weights.source());
      ++result.sessions;
      bool first = true;
      while (!watch.session_stop.load() && worker.CollectRollout(watch.session_stop)) {
        version.store(worker.weights_version());
        if (first && o.progress) {
          std::string learner;
          {
            std::lock_guard lock(watch.mu);
            learner = watch.learner;
          }
          fmt::print(*o.progress, "[actor {}] session={} learner={} first_weights={}\n",
                     o.worker_id, result.sessions, learner.empty() ? "?" : learner,
                     worker.weights_version());
          o.progress->flush();
        }
        first = false;
        const std::vector<rollout::EpisodeMetrics> done = worker.DrainEpisodes();
        result.episodes += int64_t(done.size());
        rollout::RolloutTimings now_total = total;
        now_total += worker.timings();
        agent_steps.store(now_total.agent_steps);
        if (!done.empty())
          publish(rollout::EpisodesMessage(me, now_total.agent_steps, {o.worker_id, done}));
        if (Clock::now() >= next_metrics || Clock::now() >= next_progress) {
          const bool line = Clock::now() >= next_progress;
          report(now_total, line);
          next_metrics = Clock::now() + std::chrono::seconds(2);
          if (line)
            next_progress = Clock::now() + std::chrono::duration<double>(o.progress_every_s);
        }
        if (o.max_env_steps > 0 && now_total.agent_steps >= o.max_env_steps) {
          watch.End("agent-step budget");
        } else if (o.max_seconds > 0 && Since(t0) >= o.max_seconds) {
          watch.End("time budget");
        }
      }
      const std::vector<rollout::EpisodeMetrics> rest = worker.DrainEpisodes();
      result.episodes += int64_t(rest.size());
      result.refused_weights += weights.refused();
      if (const std::string why = weights.last_refusal(); !why.empty()) result.last_refusal = why;
      result.relay_fallbacks += weights.fell_back();
      result.versions_forwarded += weights.forwarded();
      total += worker.timings();
      steps_before = total.agent_steps;
    }
  } catch (...) {
    watch.End("error");
    watcher.join();
    throw;
  }
  watch.End("stopped");
  watcher.join();
  if (!duplicate.empty()) throw std::runtime_error(duplicate);
  report(total, true);
  const tr::TrajectoryWriterStats ws = sink.stats();
  result.agent_steps = steps_before;
  result.chunks_sent = ws.sent;
  result.chunks_dropped = ws.dropped;
  result.chunks_dropped_at_stop = ws.dropped_at_stop;
  result.last_version = version.load();
  result.seconds = Since(t0);
  result.started_at_ms = started_at_ms;
  {
    std::lock_guard lock(watch.mu);
    result.reason = watch.reason;
  }
  return result;
}

}  // namespace srmt::actor
