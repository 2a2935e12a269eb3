// The learner loop: chunks in, updates, weights out. Its parts: the episode window, the
// run's progress as checkpoints keep it (ResumeProgress / ProgressJson), the progress line
// (ProgressPrinter), one update's metrics line (UpdateMetrics), the checkpoint schedule
// (CheckpointSchedule) and the run folder (run_folder.hpp).
#include "learner/trainer/learner_loop.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <deque>
#include <exception>
#include <functional>
#include <optional>
#include <stdexcept>

#include "common/checkpoint/checkpoint_error.hpp"
#include "common/config/loader.hpp"
#include "common/config/resolve.hpp"
#include "common/model/checkpoint.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/check.hpp"
#include "learner/trainer/data_parallel.hpp"
#include "learner/trainer/ppo_learner.hpp"
#include "learner/trainer/run_folder.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace srmt::learner {

// Updates refused one after another (non-finite inputs, losses or weights) before training
// stops with an error instead of going on unchanged.
constexpr int kMaxRefusedInARow = 20;
namespace {

int RankWorkers(const LearnerRunSettings& s) {
  return s.rank_workers > 0 ? s.rank_workers : nn::NumThreads();
}

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Duration(double s) {
  if (s < 0 || s > 1e8) return "-";
  const int64_t t = int64_t(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

// The last `capacity` training episodes, and how many there were in all.
struct EpisodeWindow {
  explicit EpisodeWindow(int n) : capacity(size_t(std::max(1, n))) {}
  void Add(const rollout::EpisodeMetrics& m) {
    window.push_back(m);
    if (window.size() > capacity) window.pop_front();
    ++total;
  }
  double Mean(double rollout::EpisodeMetrics::*field) const {
    if (window.empty()) return 0.0;
    double s = 0.0;
    for (const auto& m : window) s += m.*field;
    return s / double(window.size());
  }
  double MeanSoc() const {
    if (window.empty()) return 0.0;
    double s = 0.0;
    for (const auto& m : window) s += double(m.soc);
    return s / double(window.size());
  }
  size_t capacity;
  std::deque<rollout::EpisodeMetrics> window;
  int64_t total = 0;
};

nlohmann::json MetricsToJson(const rollout::EpisodeMetrics& m) {
  return {{"isr", m.isr},
          {"csr", m.csr},
          {"soc", m.soc},
          {"makespan", m.makespan},
          {"ep_length", m.ep_length},
          {"goals_reached", m.goals_reached},
          {"avg_throughput", m.avg_throughput},
          {"steps", m.steps},
          {"final", m.final}};
}

rollout::EpisodeMetrics MetricsFromJson(const nlohmann::json& j) {
  rollout::EpisodeMetrics m;
  m.isr = j.at("isr").get<double>();
  m.csr = j.at("csr").get<double>();
  m.soc = j.at("soc").get<int64_t>();
  m.makespan = j.at("makespan").get<int>();
  m.ep_length = j.at("ep_length").get<double>();
  m.goals_reached = j.at("goals_reached").get<int64_t>();
  m.avg_throughput = j.at("avg_throughput").get<double>();
  m.steps = j.at("steps").get<int>();
  m.final = j.at("final").get<bool>();
  return m;
}

// The loop's progress as a checkpoint keeps it (state.json's "progress").
nlohmann::json ProgressJson(const LearnerLoopResult& r, const EpisodeWindow& window,
                            double seconds) {
  nlohmann::json curve = nlohmann::json::array(), episodes = nlohmann::json::array();
  for (const CurvePoint& c : r.curve)
    curve.push_back({c.agent_steps, c.seconds, c.csr, c.isr, c.episodes});
  for (const auto& m : window.window) episodes.push_back(MetricsToJson(m));
  return nlohmann::json{{"received_samples", r.received_samples},
                        {"received_chunks", r.received_chunks},
                        {"trained_samples", r.trained_samples},
                        {"learning_seconds", r.learning_seconds},
                        {"seconds", seconds},
                        {"episodes", window.total},
                        {"curve", std::move(curve)},
                        {"window", std::move(episodes)}};
}

// ProgressJson read back: the counters and curve into `r`, the episode window; returns the
// seconds the run had taken. Throws CheckpointError naming the file when it is malformed.
double ResumeProgress(const ResumePoint& resume, LearnerLoopResult& r, EpisodeWindow& window) {
  try {
    const nlohmann::json& p = resume.checkpoint.progress;
    r.received_samples = p.at("received_samples").get<int64_t>();
    r.received_chunks = p.at("received_chunks").get<int64_t>();
    r.trained_samples = p.at("trained_samples").get<int64_t>();
    r.learning_seconds = p.at("learning_seconds").get<double>();
    for (const auto& c : p.at("curve")) {
      r.curve.push_back({c.at(0).get<int64_t>(), c.at(1).get<double>(), c.at(2).get<double>(),
                         c.at(3).get<double>(), c.at(4).get<int64_t>()});
    }
    for (const auto& m : p.at("window")) window.Add(MetricsFromJson(m));
    window.total = p.at("episodes").get<int64_t>();
    const double seconds = p.at("seconds").get<double>();
    // Counters that cannot be (negative, or time not finite) once made a resumed run ignore
    // every budget.
    if (r.received_samples < 0 || r.received_chunks < 0 || r.trained_samples < 0 ||
        window.total < 0 || !std::isfinite(seconds) || seconds < 0 ||
        !std::isfinite(r.learning_seconds) || r.learning_seconds < 0) {
      throw checkpoint::CheckpointError(fmt::format(
          "{}: progress counters that cannot be (agent-steps {}, chunks {}, trained {}, episodes "
          "{}, seconds {}, learning seconds {}): refusing to resume from it",
          (resume.checkpoint_dir / kCheckpointStateFile).string(), r.received_samples,
          r.received_chunks, r.trained_samples, window.total, seconds, r.learning_seconds));
    }
    return seconds;
  } catch (const nlohmann::json::exception& e) {
    throw checkpoint::CheckpointError((resume.checkpoint_dir / kCheckpointStateFile).string() +
                                      ": malformed progress: " + e.what());
  }
}

// The live progress line, every `every_s` and at the end. The rate is agent-steps received per
// second since the run's start; the ETA is the sooner of the two budgets (agent-steps at that
// rate, seconds) and is shown only once an update has run (before that the rate counts
// collection alone); CSR/ISR or throughput are means over the episode window, whose size is
// shown.
class ProgressPrinter {
 public:
  ProgressPrinter(std::ostream* os, double every_s, int64_t max_steps, double max_seconds,
                  bool lifelong)
      : os_(os),
        every_s_(every_s),
        max_steps_(max_steps),
        max_seconds_(max_seconds),
        lifelong_(lifelong) {
    Schedule();
  }

  bool Due() const { return Clock::now() >= next_; }

  void Print(double elapsed, int64_t steps, const PpoLearner& learner, const TrainStats* last,
             const EpisodeWindow& window) {
    Schedule();
    if (!os_) return;
    const double rate = elapsed > 0 ? double(steps) / elapsed : 0.0;
    std::string losses = "no update yet";
    if (last) {
      losses = fmt::format("loss {:.4f} (pol {:.4f} val {:.4f} ent {:.3f}) kl {:.5f} lr {:.2e}",
                           last->loss.loss, last->loss.policy_loss, last->loss.value_loss,
                           last->loss.entropy, last->kl_mean, last->lr);
    }
    fmt::print(*os_,
               "[{:>7}] steps {:>11} | {:>8.0f} agent-steps/s | ETA {:>7} | v{} | {} | {} "
               "| dropped {}\n",
               Duration(elapsed), steps, rate, Duration(last ? Eta(elapsed, steps, rate) : -1.0),
               learner.version(), losses, Quality(window), learner.dropped_chunks());
    os_->flush();
  }

 private:
  // Seconds left: the sooner budget, the agent-step one at `rate`.
  double Eta(double elapsed, int64_t steps, double rate) const {
    const double by_time = max_seconds_ - elapsed;
    const double by_steps = rate > 0 ? double(max_steps_ - steps) / rate : by_time;
    return std::max(0.0, std::min(by_steps, by_time));
  }

  std::string Quality(const EpisodeWindow& window) const {
    if (window.window.empty()) return "no episode yet";
    // Lifelong episodes never end with every agent done: their measure is the throughput.
    const std::string q =
        lifelong_ ? fmt::format("throughput {:.3f} goals/step",
                                window.Mean(&rollout::EpisodeMetrics::avg_throughput))
                  : fmt::format("CSR {:.3f} ISR {:.3f}", window.Mean(&rollout::EpisodeMetrics::csr),
                                window.Mean(&rollout::EpisodeMetrics::isr));
    return fmt::format("{} (last {} of {} ep)", q, window.window.size(), window.total);
  }

  void Schedule() {
    next_ = std::chrono::time_point_cast<Clock::duration>(Clock::now() +
                                                          std::chrono::duration<double>(every_s_));
  }

  std::ostream* os_;
  double every_s_;
  int64_t max_steps_;
  double max_seconds_;
  bool lifelong_;
  Clock::time_point next_;
};

// One update's line of metrics.jsonl (and of the learner's metrics topic).
nlohmann::json UpdateMetrics(const TrainStats& last, int64_t steps, double now, double csr,
                             double isr, const EpisodeWindow& window, const PpoLearner& learner,
                             const LearnerLoopResult& r) {
  const auto episode_mean = [&](double v) {
    return window.window.empty() ? nlohmann::json(nullptr) : nlohmann::json(v);
  };
  return {{"version", last.version},
          {"agent_steps", steps},
          {"seconds", now},
          {"agent_steps_per_s", now > 0 ? steps / now : 0.0},
          {"loss", last.loss.loss},
          {"policy_loss", last.loss.policy_loss},
          {"value_loss", last.loss.value_loss},
          {"entropy", last.loss.entropy},
          {"kl", last.kl_mean},
          {"kl_max", last.loss.kl_divergence_max},
          {"fraction_clipped", last.loss.fraction_clipped},
          {"grad_norm", last.grad_norm},
          {"lr", last.lr},
          {"valid_samples", last.valid_samples},
          {"value_mean", last.value_mean},
          {"advantage_mean", last.advantage_mean},
          {"update_seconds", last.seconds},
          {"prepare_seconds", last.prepare_seconds},
          // Means over the episode window; null while it holds no episode (not 0).
          {"csr", episode_mean(csr)},
          {"isr", episode_mean(isr)},
          {"soc", episode_mean(window.MeanSoc())},
          {"avg_throughput", episode_mean(window.Mean(&rollout::EpisodeMetrics::avg_throughput))},
          {"episodes_in_window", window.window.size()},
          {"episode_window", window.capacity},
          {"episodes", window.total},
          {"dropped_chunks", learner.dropped_chunks()},
          {"refused_chunks", learner.refused_chunks()},
          {"refused_updates", r.refused_updates},
          {"skipped_minibatches", r.skipped_minibatches}};
}

// When checkpoints are written: always between an update and the publication of its weights,
// every `every_s` seconds (0: after every update); at the end, the last update's state. With
// in-process actors every update's state is kept (`keep_every_update`) so that the run's end
// can write the last one with the actors' states of that moment.
class CheckpointSchedule {
 public:
  struct Snapshot {
    PpoLearnerState learner;
    std::optional<std::string> actors;
    nlohmann::json progress;
  };

  CheckpointSchedule(bool enabled, double every_s, bool keep_every_update, std::string run_dir,
                     int keep, model::ModelConfig model, std::string config_yaml,
                     int64_t written_version, LearnerLoopResult& result)
      : enabled_(enabled),
        every_s_(every_s),
        keep_every_update_(keep_every_update),
        run_dir_(std::move(run_dir)),
        keep_(keep),
        model_(std::move(model)),
        config_yaml_(std::move(config_yaml)),
        written_version_(written_version),
        result_(result) {}

  bool enabled() const { return enabled_; }
  // A period has passed since the last checkpoint.
  bool Due() const {
    return std::chrono::duration<double>(Clock::now() - last_write_).count() >= every_s_;
  }
  // Whether the update just made needs a snapshot (Take), given Due() of that moment.
  bool WantsSnapshot(bool due) const { return enabled_ && (due || keep_every_update_); }

  // After an update: writes the snapshot when `due`, else keeps it for the end. A checkpoint
  // that cannot be written (disk full, a read-only folder) ends the run with an error: training
  // on with nothing to resume from would lose it all at the next crash. The write is atomic,
  // so the last good checkpoint stays as it was.
  void Take(Snapshot snap, bool due, std::ostream* log) {
    unsaved_.reset();
    if (!due) {
      unsaved_ = std::move(snap);
      return;
    }
    const int64_t version = snap.learner.version;
    try {
      Write(std::move(snap));
    } catch (const std::exception& e) {
      const std::string last =
          result_.last_checkpoint.empty()
              ? std::string("none was written; nothing to resume from")
              : "the last good one, " + result_.last_checkpoint + ", is kept: resume from it";
      if (log) *log << "checkpoint of version " << version << " failed: " << e.what() << "\n";
      throw checkpoint::CheckpointError(
          fmt::format("the checkpoint of version {} failed ({}); training stops ({})", version,
                      e.what(), last));
    }
  }

  // The run's last checkpoint: of its last update (in-process actors are past it by now), or,
  // without actor states, of the learner as it is (`now`). Returns the error, if any.
  std::string Finish(const PpoLearner& learner, const std::function<nlohmann::json()>& now) {
    if (!enabled_) return {};
    try {
      if (unsaved_) {
        Write(std::move(*unsaved_));
      } else if (!keep_every_update_ && learner.version() > 0 &&
                 learner.version() != written_version_) {
        Write({learner.ExportState(), std::nullopt, now()});
      }
    } catch (const checkpoint::CheckpointError& e) {
      return e.what();
    }
    return {};
  }

 private:
  void Write(Snapshot s) {
    TrainingCheckpoint ck;
    ck.model = model_;
    ck.learner = std::move(s.learner);
    ck.config_yaml = config_yaml_;
    ck.progress = std::move(s.progress);
    ck.actors = std::move(s.actors);
    const int64_t version = ck.learner.version;
    result_.last_checkpoint = WriteTrainingCheckpoint(run_dir_, ck, keep_).string();
    ++result_.checkpoints_written;
    written_version_ = version;
    last_write_ = Clock::now();
  }

  bool enabled_;
  double every_s_;
  bool keep_every_update_;
  std::string run_dir_;
  int keep_;
  model::ModelConfig model_;
  std::string config_yaml_;
  int64_t written_version_;
  LearnerLoopResult& result_;
  std::optional<Snapshot> unsaved_;  // the last update's state, when not written yet
  Clock::time_point last_write_ = Clock::now();
};

}  // namespace

int64_t RunLearnerFollower(const LearnerRunSettings& settings) {
  SRMT_CHECK(settings.parallel && settings.parallel->rank() > 0,
             "RunLearnerFollower is for ranks > 0 of a data-parallel run");
  const config::Config& cfg = settings.config;
  config::Validate(cfg);
  const nn::ThreadCountScope threads(int(cfg.sampling.learner_threads));
  PpoLearner learner(config::ModelConfigFrom(cfg), PpoLearnerConfigFrom(cfg));
  learner.SetDataParallel(settings.parallel, RankWorkers(settings));
  return learner.Follow();
}

nlohmann::json LoopSummary(const LearnerLoopResult& r) {
  return {{"agent_steps", r.received_samples},
          {"seconds", r.seconds},
          {"agent_steps_per_s", r.seconds > 0 ? r.received_samples / r.seconds : 0.0},
          {"version", r.version},
          {"episodes", r.episodes},
          {"received_chunks", r.received_chunks},
          {"trained_samples", r.trained_samples},
          {"dropped_chunks", r.dropped_chunks},
          {"refused_updates", r.refused_updates},
          {"skipped_minibatches", r.skipped_minibatches},
          {"learning_seconds", r.learning_seconds}};
}

namespace {

// The batch must be whole chunks: sampling.batch_size * num_batches_per_epoch a multiple of
// one chunk's samples.
PpoLearnerConfig CheckedLearnerConfig(const config::Config& cfg) {
  PpoLearnerConfig learner_cfg = PpoLearnerConfigFrom(cfg);
  const int64_t per_chunk = cfg.env.num_agents * cfg.sampling.rollout;
  if (learner_cfg.experience_size() % per_chunk != 0) {
    throw std::invalid_argument(fmt::format(
        "sampling.batch_size * sampling.num_batches_per_epoch = {} must be a multiple of "
        "sampling.rollout * env.num_agents = {}",
        learner_cfg.experience_size(), per_chunk));
  }
  return learner_cfg;
}

model::ModelConfig ValidatedModelConfig(const config::Config& cfg) {
  config::Validate(cfg);
  return config::ModelConfigFrom(cfg);
}

// One run of the learner loop: the learner, its run folder and checkpoints, the episode window,
// and the loop that takes chunks, trains when a batch is ready and publishes the weights.
class LearnerLoop {
 public:
  LearnerLoop(const LearnerLoopOptions& options, rollout::ChunkSource& chunks,
              rollout::WeightsPublisher& weights, rollout::EpisodeReports* reports)
      : options_(options),
        chunks_(chunks),
        weights_(weights),
        reports_(reports),
        cfg_(options.config),
        model_cfg_(ValidatedModelConfig(cfg_)),
        max_steps_(options.max_env_steps > 0 ? options.max_env_steps
                                             : cfg_.experiment.train_for_env_steps),
        max_seconds_(options.max_seconds > 0 ? options.max_seconds
                                             : double(cfg_.experiment.train_for_seconds)),
        learner_cfg_(CheckedLearnerConfig(cfg_)),
        folder_(options.run_dir),  // locked for the whole run
        learner_(model_cfg_, learner_cfg_),
        release_followers_{learner_},
        window_(options.csr_window),
        resume_(options.resume.get()) {
    learner_.SetDataParallel(options.parallel, RankWorkers(options));
    learner_.set_stop(options.stop);  // a stop signal ends an update between minibatches
    if (!options.init_weights.empty() && !options.resume) {
      learner_.model().params() =
          model::LoadParamsFor<float>(options.init_weights, model_cfg_, "--init-weights");
      if (options.progress)
        *options.progress << "initial weights: " << options.init_weights << "\n";
    }
    result_.model = model_cfg_;
  }

  LearnerLoopResult Run() {
    double elapsed_before = 0.0;  // of the run before its resumption
    if (resume_) {
      CheckCheckpointModel(resume_->checkpoint, model_cfg_, resume_->checkpoint_dir);
      try {
        learner_.ImportState(resume_->checkpoint.learner);
      } catch (const std::invalid_argument& e) {
        throw checkpoint::CheckpointError(resume_->checkpoint_dir.string() + ": " + e.what());
      }
      elapsed_before = ResumeProgress(*resume_, result_, window_);
    }
    learner_.ShareState();  // the other ranks start from rank 0's weights, resumed or not
    if (resume_ && (result_.received_samples >= max_steps_ || elapsed_before >= max_seconds_)) {
      return NothingToTrain(elapsed_before);
    }
    folder_.Open(cfg_, resume_ ? std::optional<int64_t>(learner_.version()) : std::nullopt,
                 options_.command_flags);
    t0_ = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(elapsed_before));
    printer_.emplace(options_.progress, options_.progress_every_s, max_steps_, max_seconds_,
                     cfg_.env.on_target == "restart");
    schedule_.emplace(options_.checkpoints && folder_.enabled(),
                      options_.checkpoint_every_s >= 0 ? options_.checkpoint_every_s
                                                       : double(cfg_.experiment.save_every_sec),
                      bool(options_.save_actors), options_.run_dir,
                      int(cfg_.experiment.keep_checkpoints), model_cfg_, config::ToYaml(cfg_),
                      resume_ ? learner_.version() : -1, result_);

    weights_.Publish(learner_.version(), learner_.model().params());
    bool stop = false;
    while (!stop) {
      if (options_.stop && options_.stop->load()) break;
      auto chunk = chunks_.Pop(std::chrono::milliseconds(100));
      if (chunk) Receive(std::move(*chunk));
      DrainReports();
      const int64_t steps = result_.received_samples;
      const double elapsed = Since(t0_);
      const bool over_budget = steps >= max_steps_ || elapsed >= max_seconds_;
      if (!over_budget && learner_.Ready()) {
        const UpdateOutcome outcome = Update(steps);
        if (outcome == UpdateOutcome::kInterrupted) break;
        if (outcome == UpdateOutcome::kTargetReached) stop = true;
      }
      if (printer_->Due())
        printer_->Print(elapsed, steps, learner_, last_ ? &*last_ : nullptr, window_);
      if (over_budget) stop = true;
    }
    return Finish();
  }

 private:
  enum class UpdateOutcome { kApplied, kInterrupted, kTargetReached };

  // A resumed run whose budget is reached already: its result as the checkpoint has it.
  LearnerLoopResult NothingToTrain(double elapsed_before) {
    result_.budget_already_reached = true;
    result_.version = learner_.version();
    result_.seconds = elapsed_before;
    result_.episodes = window_.total;
    result_.params = learner_.model().params();
    if (options_.progress) {
      *options_.progress << fmt::format(
          "nothing to train: the run ({}) already has {} agent-steps in {:.0f} s, and its budget "
          "is {} agent-steps or {:.0f} s; give a larger --max-env-steps or --max-seconds to go "
          "on (summary.json and final.safetensors are left as they are)\n",
          resume_->checkpoint_dir.string(), result_.received_samples, elapsed_before, max_steps_,
          max_seconds_);
    }
    return std::move(result_);
  }

  void DrainReports() {
    if (!reports_) return;
    for (const auto& m : reports_->DrainEpisodes()) window_.Add(m);
  }

  void Receive(rollout::TrajectoryChunk chunk) {
    ++result_.received_chunks;
    result_.received_samples += chunk.num_samples();
    const int64_t refused = learner_.refused_chunks();
    learner_.Add(std::move(chunk));
    if (learner_.refused_chunks() > refused && options_.progress &&
        (refused == 0 || Clock::now() >= next_refusal_log_)) {
      *options_.progress << fmt::format("warning: chunk refused ({} so far): {}\n",
                                        learner_.refused_chunks(), learner_.last_refusal());
      next_refusal_log_ = Clock::now() + std::chrono::seconds(10);
    }
  }

  // One PPO update on the ready batch, then its metrics, checkpoint and the new weights.
  UpdateOutcome Update(int64_t steps) {
    TrainStats update = learner_.Train();
    if (update.interrupted) {  // stopped: nothing applied, the run ends on the last version
      if (options_.progress) {
        *options_.progress << fmt::format(
            "stopped during update {}: it is not applied; the run ends on version {}\n",
            learner_.version() + 1, learner_.version());
      }
      return UpdateOutcome::kInterrupted;
    }
    last_ = std::move(update);
    CountRefusals();
    result_.learning_seconds += last_->seconds;
    result_.trained_samples += last_->samples;
    if (options_.after_update) options_.after_update(learner_);
    std::optional<std::string> actors;
    if (schedule_->enabled() && options_.save_actors) {
      actors = options_.save_actors();  // waits until every worker is between rollouts
      // What the workers sent after the batch was complete (chunks of the previous weights,
      // which the next update drops anyway) and the episodes they finished are taken now,
      // so that nothing is in flight at the checkpoint.
      while (auto extra = chunks_.Pop(std::chrono::milliseconds(0))) Receive(std::move(*extra));
      DrainReports();
    }
    const double csr = window_.Mean(&rollout::EpisodeMetrics::csr);
    const double isr = window_.Mean(&rollout::EpisodeMetrics::isr);
    const double now = Since(t0_);
    result_.curve.push_back({steps, now, csr, isr, window_.total});
    PublishMetrics(steps, now, csr, isr);
    const bool target =
        int64_t(window_.window.size()) >= options_.csr_window && csr >= options_.stop_at_csr;
    if (const bool due = schedule_->Due(); schedule_->WantsSnapshot(due)) {
      schedule_->Take(
          {learner_.ExportState(), std::move(actors), ProgressJson(result_, window_, now)}, due,
          options_.progress);
    }
    weights_.Publish(learner_.version(), learner_.model().params());
    return target ? UpdateOutcome::kTargetReached : UpdateOutcome::kApplied;
  }

  // A refused update or skipped minibatches: counted and said; too many refusals in a row end
  // the run.
  void CountRefusals() {
    refused_in_a_row_ = last_->refused ? refused_in_a_row_ + 1 : 0;
    if (refused_in_a_row_ >= kMaxRefusedInARow) {
      // Training that cannot make a good update any more: stop, non-zero, weights untouched.
      throw std::runtime_error(fmt::format(
          "{} updates in a row were refused (the last: {}): training stops with the weights "
          "of version {} (lower optimizer.learning_rate, or check what the actors send)",
          refused_in_a_row_, last_->refusal, learner_.version()));
    }
    if (!last_->refused && last_->skipped_minibatches == 0) return;
    result_.refused_updates += last_->refused ? 1 : 0;
    result_.skipped_minibatches += last_->skipped_minibatches;
    if (options_.progress) {
      *options_.progress << fmt::format(
          "warning: {} not applied, {} not finite; the weights keep their last good values "
          "(refused updates {}, skipped minibatches {})\n",
          last_->refused ? "update"
                         : fmt::format("{} minibatch step(s)", last_->skipped_minibatches),
          last_->refusal, result_.refused_updates, result_.skipped_minibatches);
    }
  }

  // The update's metrics: a line of the run folder's metrics, and to on_update_metrics.
  void PublishMetrics(int64_t steps, double now, double csr, double isr) {
    if (!folder_.enabled() && !options_.on_update_metrics) return;
    const nlohmann::json j =
        UpdateMetrics(*last_, steps, now, csr, isr, window_, learner_, result_);
    folder_.AppendMetrics(j);
    if (options_.on_update_metrics) {
      std::vector<std::pair<std::string, double>> values;
      for (const auto& [name, value] : j.items()) {
        if (value.is_number()) values.emplace_back(name, value.get<double>());
      }
      options_.on_update_metrics(values);
    }
  }

  LearnerLoopResult Finish() {
    DrainReports();
    result_.seconds = Since(t0_);
    result_.episodes = window_.total;
    result_.version = learner_.version();
    result_.dropped_chunks = learner_.dropped_chunks();
    result_.params = learner_.model().params();
    printer_->Print(result_.seconds, result_.received_samples, learner_, last_ ? &*last_ : nullptr,
                    window_);
    const std::string checkpoint_error = schedule_->Finish(
        learner_, [&] { return ProgressJson(result_, window_, result_.seconds); });
    folder_.WriteFinalWeights(learner_.model(), result_.version, result_.received_samples);
    folder_.WriteCurves();
    if (options_.write_summary || !checkpoint_error.empty())
      folder_.WriteSummary(LoopSummary(result_));
    if (!checkpoint_error.empty())
      throw checkpoint::CheckpointError("the run's last checkpoint failed: " + checkpoint_error);
    return std::move(result_);
  }

  // The other ranks follow until the loop returns (on an exception the command aborts the
  // whole job instead: they may be inside a collective).
  struct ReleaseFollowers {
    PpoLearner& learner;
    ~ReleaseFollowers() {
      if (std::uncaught_exceptions() == 0) learner.ReleaseFollowers();
    }
  };

  const LearnerLoopOptions& options_;
  rollout::ChunkSource& chunks_;
  rollout::WeightsPublisher& weights_;
  rollout::EpisodeReports* reports_;
  const config::Config& cfg_;
  const model::ModelConfig model_cfg_;
  const int64_t max_steps_;
  const double max_seconds_;
  const PpoLearnerConfig learner_cfg_;
  RunFolder folder_;
  PpoLearner learner_;
  ReleaseFollowers release_followers_;
  LearnerLoopResult result_;
  EpisodeWindow window_;
  const ResumePoint* resume_;
  Clock::time_point t0_;
  std::optional<ProgressPrinter> printer_;
  std::optional<CheckpointSchedule> schedule_;
  std::optional<TrainStats> last_;
  int refused_in_a_row_ = 0;
  Clock::time_point next_refusal_log_ = Clock::now();
};

}  // namespace

LearnerLoopResult RunLearnerLoop(const LearnerLoopOptions& options, rollout::ChunkSource& chunks,
                                 rollout::WeightsPublisher& weights,
                                 rollout::EpisodeReports* reports) {
  const nn::ThreadCountScope threads(int(options.config.sampling.learner_threads));
  return LearnerLoop(options, chunks, weights, reports).Run();
}

}  // namespace srmt::learner
