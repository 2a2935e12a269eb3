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

// One actor process's run: its channels, the learner watch, the sessions (one per learner
// served) and what it tells the fleet. RunActorProcess builds one and runs it.
class ActorRun {
 public:
  explicit ActorRun(const ActorProcessOptions& o)
      : o_(o),
        cfg_(o.config),
        member_(fleet::ResolveFleetMember(o, cfg_, fmt::format("srmt-actor-{}", o.worker_id))),
        model_cfg_(member_.model),
        experiment_(member_.experiment),
        num_envs_(o.num_envs > 0 ? o.num_envs : int(cfg_.sampling.num_envs_per_worker)),
        num_actors_(o.num_actors > 0 ? o.num_actors : int(cfg_.sampling.num_workers)),
        num_params_(int64_t(model::SrmtModel<float>(model_cfg_).params().size())),
        episodes_(env::EpisodeSourceFrom(cfg_.env)),
        // Synchronous sampling as srmt_train: the fleet's actors together collect one batch per
        // version (the weights source stops waiting when the others fall silent).
        wc_(RolloutWorkerConfigFrom(cfg_, num_envs_, num_actors_)),
        participant_(member_.participant),
        host_participant_(HostParticipantOf(o, member_.participant)),
        sink_(participant_, SinkOptionsOf(o, cfg_, model_cfg_, experiment_), &watch_.session_stop),
        status_writer_(participant_),
        // The learner's status only (topics.hpp, kLearnerStatusTopic): actors never discover
        // each other, so the learner tells an actor whose worker id another live actor had first.
        status_reader_(participant_, {.topic = tr::kLearnerStatusTopic}),
        metrics_writer_(participant_),
        me_(tr::ThisProcess(experiment_, "actor")),
        duplicate_counter_("duplicate_worker." + tr::ProcessKey(me_)),
        started_at_ms_(std::chrono::duration_cast<std::chrono::milliseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count()),
        t0_(Clock::now()) {
    wc_.worker_id = o.worker_id;
  }

  ActorProcessResult Run() {
    ProbeForRivals();
    std::thread watcher([&] { WatchLearner(); });
    next_progress_ = Clock::now() + ProgressPeriod();
    next_metrics_ = Clock::now() + std::chrono::seconds(2);
    try {
      while (!watch_.ended.load()) {
        const int generation = watch_.generation.load();
        watch_.session_stop.store(false);
        if (watch_.ended.load()) break;
        if (watch_.generation.load() != generation) continue;
        RunSession();
      }
    } catch (...) {
      watch_.End("error");
      watcher.join();
      throw;
    }
    watch_.End("stopped");
    watcher.join();
    if (!duplicate_.empty()) throw std::runtime_error(duplicate_);
    return Finish();
  }

 private:
  // The host's weights relay (docs/scale.md): its participant, on this host's loopback only.
  static std::unique_ptr<tr::Participant> HostParticipantOf(const ActorProcessOptions& o,
                                                            const tr::ParticipantConfig& pc) {
    if (o.weights_relay == "none") return nullptr;
    return std::make_unique<tr::Participant>(HostParticipantConfig(pc, o.relay_domain));
  }

  static DdsChunkSinkOptions SinkOptionsOf(const ActorProcessOptions& o, const config::Config& cfg,
                                           const model::ModelConfig& model_cfg,
                                           const std::string& experiment) {
    DdsChunkSinkOptions options;
    options.experiment = experiment;
    options.push_bound = std::chrono::milliseconds(int64_t(o.push_bound_s * 1000));
    // Small chunks (the Bottleneck model's are 17 KB) need more of them in flight.
    const rollout::ChunkShape shape = config::ChunkShapeFrom(cfg, model_cfg);
    if (rollout::ChunkBytes(shape) <= kSmallChunkBytes) {
      options.profile = kTrajectoryWriterSmallProfile;
    }
    return options;
  }

  // Why this actor must leave ("" when it need not): the learner lists it as the later of two
  // live actors with one worker id (their seeds and chunk sequence numbers would collide).
  std::string DuplicateIn(const tr::StatusMessage& st) const {
    if (st.from.role != "learner" || st.from.experiment != experiment_ ||
        !tr::Counter(st, duplicate_counter_)) {
      return "";
    }
    return fmt::format(
        "another actor, started before this one, runs as worker {} of experiment '{}' (the "
        "learner {} hears both): give this one another --worker-id",
        o_.worker_id, experiment_, tr::ProcessKey(st.from));
  }

  void PublishHeartbeat(const char* state) {
    tr::StatusMessage st;
    st.from = me_;
    st.state = state;
    st.heartbeat = heartbeat_++;
    st.counters = {{"agent_steps", agent_steps_.load()},
                   {"chunks_dropped", sink_.stats().dropped},
                   {"weights_version", version_.load()},
                   {"worker_id", o_.worker_id},
                   {"num_envs", num_envs_},
                   {"started_at_ms", started_at_ms_}};
    try {
      status_writer_.Publish(st);
    } catch (const std::exception& e) {
      spdlog::warn("actor {}: status not published: {}", o_.worker_id, e.what());
    }
  }

  // Before collecting: heartbeats for rival_probe_s, so that a learner already there hears this
  // actor and says whether its worker id is taken.
  void ProbeForRivals() {
    const auto probe_end =
        Clock::now() + std::chrono::milliseconds(int64_t(o_.rival_probe_s * 1000));
    for (auto next = Clock::now(); Clock::now() < probe_end && !(o_.stop && o_.stop->load());) {
      if (Clock::now() >= next) {
        PublishHeartbeat("starting");
        next = Clock::now() + std::chrono::milliseconds(500);
      }
      if (auto st = status_reader_.Take(std::chrono::milliseconds(100))) {
        if (const std::string why = DuplicateIn(*st); !why.empty()) throw std::runtime_error(why);
      }
    }
  }

  // The watcher thread: the learner's status (a new learner, finished, gone), the time budget
  // and this actor's heartbeat.
  void WatchLearner() {
    auto last_learner = Clock::now();
    auto next_heartbeat = Clock::now();
    while (!watch_.ended.load()) {
      if (o_.stop && o_.stop->load()) {
        watch_.End("stopped");
        break;
      }
      auto s = status_reader_.Take(std::chrono::milliseconds(100));
      if (const std::string why = s ? DuplicateIn(*s) : ""; !why.empty()) {
        // Started at about the same time as the other one, so the probe missed it.
        duplicate_ = why;
        watch_.End("duplicate worker id");
      } else if (s && s->from.role == "learner" && s->from.experiment == experiment_) {
        NoteLearner(*s);
        last_learner = Clock::now();
      }
      // The time budget holds while the actor waits for weights too (it once waited on
      // weights it refused past --max-seconds).
      if (o_.max_seconds > 0 && Since(t0_) >= o_.max_seconds) watch_.End("time budget");
      if (Since(last_learner) > o_.learner_timeout_s) {
        watch_.End(fmt::format("learner gone (no status for {:.0f} s)", o_.learner_timeout_s));
      }
      if (Clock::now() >= next_heartbeat) {
        next_heartbeat = Clock::now() + std::chrono::milliseconds(500);
        PublishHeartbeat(version_.load() < 0 ? "waiting" : "collecting");
      }
    }
    watch_.session_stop.store(true);
  }

  // A status of this experiment's learner: finished, or a new learner process to start over on.
  void NoteLearner(const tr::StatusMessage& s) {
    const std::string id = tr::ProcessKey(s.from);
    if (s.state == "finished") {
      if (o_.exit_when_learner_finishes) watch_.End("learner finished");
      return;
    }
    std::lock_guard lock(watch_.mu);
    if (!watch_.learner.empty() && watch_.learner != id) {
      spdlog::info("actor {}: a new learner ({}, was {}): starting over on its weights",
                   o_.worker_id, id, watch_.learner);
      watch_.generation.fetch_add(1);
      watch_.session_stop.store(true);
    }
    watch_.learner = id;
  }

  std::string Learner() {
    std::lock_guard lock(watch_.mu);
    return watch_.learner;
  }

  void Publish(const tr::MetricsMessage& m) {
    try {
      metrics_writer_.Publish(m);
    } catch (const std::exception& e) {
      spdlog::warn("actor {}: metrics not published: {}", o_.worker_id, e.what());
    }
  }

  void Report(const rollout::RolloutTimings& now_total, bool progress_line) {
    const double s = Since(t0_);
    const double rate = s > 0 ? double(now_total.agent_steps) / s : 0.0;
    const tr::TrajectoryWriterStats ws = sink_.stats();
    tr::MetricsMessage m;
    m.from = me_;
    m.step = now_total.agent_steps;
    m.values = {{"worker_id", o_.worker_id},        {"agent_steps", double(now_total.agent_steps)},
                {"agent_steps_per_s", rate},        {"weights_version", double(version_.load())},
                {"chunks_sent", double(ws.sent)},   {"chunks_dropped", double(ws.dropped)},
                {"env_s", now_total.env},           {"inference_s", now_total.inference},
                {"assembly_s", now_total.assembly}, {"waiting_s", now_total.waiting},
                {"pushing_s", now_total.pushing}};
    Publish(m);
    if (progress_line && o_.progress) {
      fmt::print(*o_.progress,
                 "[actor {} {:>6.0f}s] agent-steps {:>10} | {:>7.0f}/s | weights v{} | chunks "
                 "{} sent {} dropped | time env {:.0f}s infer {:.0f}s wait {:.0f}s push {:.0f}s\n",
                 o_.worker_id, s, now_total.agent_steps, rate, version_.load(), ws.sent, ws.dropped,
                 now_total.env, now_total.inference, now_total.waiting, now_total.pushing);
      o_.progress->flush();
    }
  }

  // One session: a rollout worker on the weights of the learner served now, until that learner
  // is replaced or the run ends.
  void RunSession() {
    DdsWeightsSourceOptions weights_options{
        experiment_, num_params_, std::chrono::milliseconds(int64_t(o_.sync_patience_s * 1000)),
        model_cfg_.ToJson()};
    weights_options.learner = Learner();  // empty until the learner's status came
    weights_options.on_newest = [&](int64_t v, int64_t published_ns, int64_t arrived_ns) {
      std::lock_guard lock(arrivals_mu_);
      if (result_.weights_arrivals.size() < ActorProcessResult::kMaxWeightsArrivals) {
        result_.weights_arrivals.push_back(
            {v, double(published_ns) * 1e-6, double(arrived_ns) * 1e-6});
      }
    };
    // From the learner, or through the host's relay (this actor's own when it forwards).
    SessionWeights weights(participant_, host_participant_.get(), o_.weights_relay, experiment_,
                           weights_options,
                           std::chrono::milliseconds(int64_t(o_.relay_fallback_s * 1000)));
    wc_.seed = config::WorkerSeed(cfg_, o_.worker_id, result_.sessions);
    RolloutWorker worker(wc_, model_cfg_, episodes_, &sink_, &weights.source());
    ++result_.sessions;
    bool first = true;
    while (!watch_.session_stop.load() && worker.CollectRollout(watch_.session_stop)) {
      version_.store(worker.weights_version());
      if (first && o_.progress) {
        const std::string learner = Learner();
        fmt::print(*o_.progress, "[actor {}] session={} learner={} first_weights={}\n",
                   o_.worker_id, result_.sessions, learner.empty() ? "?" : learner,
                   worker.weights_version());
        o_.progress->flush();
      }
      first = false;
      AfterRollout(worker);
    }
    const std::vector<rollout::EpisodeMetrics> rest = worker.DrainEpisodes();
    result_.episodes += int64_t(rest.size());
    result_.refused_weights += weights.refused();
    if (const std::string why = weights.last_refusal(); !why.empty()) result_.last_refusal = why;
    result_.relay_fallbacks += weights.fell_back();
    result_.versions_forwarded += weights.forwarded();
    total_ += worker.timings();
    steps_before_ = total_.agent_steps;
  }

  // After each rollout: its episodes to the fleet, metrics and progress when due, the budgets.
  void AfterRollout(RolloutWorker& worker) {
    const std::vector<rollout::EpisodeMetrics> done = worker.DrainEpisodes();
    result_.episodes += int64_t(done.size());
    rollout::RolloutTimings now_total = total_;
    now_total += worker.timings();
    agent_steps_.store(now_total.agent_steps);
    if (!done.empty())
      Publish(rollout::EpisodesMessage(me_, now_total.agent_steps, {o_.worker_id, done}));
    if (Clock::now() >= next_metrics_ || Clock::now() >= next_progress_) {
      const bool line = Clock::now() >= next_progress_;
      Report(now_total, line);
      next_metrics_ = Clock::now() + std::chrono::seconds(2);
      if (line) next_progress_ = Clock::now() + ProgressPeriod();
    }
    if (o_.max_env_steps > 0 && now_total.agent_steps >= o_.max_env_steps) {
      watch_.End("agent-step budget");
    } else if (o_.max_seconds > 0 && Since(t0_) >= o_.max_seconds) {
      watch_.End("time budget");
    }
  }

  ActorProcessResult Finish() {
    Report(total_, true);
    const tr::TrajectoryWriterStats ws = sink_.stats();
    result_.agent_steps = steps_before_;
    result_.chunks_sent = ws.sent;
    result_.chunks_dropped = ws.dropped;
    result_.chunks_dropped_at_stop = ws.dropped_at_stop;
    result_.last_version = version_.load();
    result_.seconds = Since(t0_);
    result_.started_at_ms = started_at_ms_;
    {
      std::lock_guard lock(watch_.mu);
      result_.reason = watch_.reason;
    }
    return std::move(result_);
  }

  Clock::duration ProgressPeriod() const {
    return std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(o_.progress_every_s));
  }

  const ActorProcessOptions& o_;
  const config::Config& cfg_;
  const fleet::FleetMember member_;
  const model::ModelConfig& model_cfg_;
  const std::string& experiment_;
  const int num_envs_;
  const int num_actors_;
  const int64_t num_params_;
  const std::shared_ptr<const env::EpisodeSource> episodes_;
  RolloutWorkerConfig wc_;
  tr::Participant participant_;
  std::unique_ptr<tr::Participant> host_participant_;
  LearnerWatch watch_;
  DdsChunkSink sink_;
  tr::StatusWriter status_writer_;
  tr::StatusReader status_reader_;
  tr::MetricsWriter metrics_writer_;
  const tr::ProcessIdentity me_;
  const std::string duplicate_counter_;
  const int64_t started_at_ms_;
  const Clock::time_point t0_;

  ActorProcessResult result_;
  std::mutex arrivals_mu_;  // guards result_.weights_arrivals (the weights listener adds to it)
  std::atomic<int64_t> agent_steps_{0}, version_{-1};
  int64_t heartbeat_ = 0;          // the main thread's during the probe, then the watcher's
  std::string duplicate_;          // set by the watcher (read after it is joined)
  int64_t steps_before_ = 0;       // agent-steps of the sessions before this one
  rollout::RolloutTimings total_;  // of the finished sessions
  Clock::time_point next_progress_, next_metrics_;  // set when collecting starts
};

}  // namespace

ActorProcessResult RunActorProcess(const ActorProcessOptions& o) { return ActorRun(o).Run(); }

}  // namespace srmt::actor
