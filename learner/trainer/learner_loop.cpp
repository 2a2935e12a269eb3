// The learner loop: chunks in, updates, weights out, progress, metrics and the run folder.
#include "learner/trainer/learner_loop.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "common/checkpoint/atomic_file.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/checkpoint/run_lock.hpp"
#include "common/config/loader.hpp"
#include "common/config/resolve.hpp"
#include "common/srmt/checkpoint.hpp"
#include "learner/trainer/ppo_learner.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace srmt::learner {
namespace {

using Clock = std::chrono::steady_clock;

std::string Duration(double s) {
  if (s < 0 || s > 1e8) return "-";
  const int64_t t = int64_t(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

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

// A resumed run keeps the lines of metrics.jsonl up to its checkpoint's version: later ones
// (written after that checkpoint by a run that then died) are written again.
void TruncateMetrics(const std::filesystem::path& path, int64_t version) {
  std::ifstream in(path);
  if (!in) return;
  std::string kept, line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.value("version", int64_t(-1)) > version) break;
    kept += line + '\n';
  }
  in.close();
  checkpoint::WriteFileAtomic(path, kept);
}

}  // namespace

LearnerLoopResult RunLearnerLoop(const LearnerLoopOptions& options, rollout::ChunkSource& chunks,
                                 rollout::WeightsPublisher& weights,
                                 rollout::EpisodeReports* reports) {
  const config::Config& cfg = options.config;
  config::Validate(cfg);
  const model::ModelConfig model_cfg = config::ModelConfigFrom(cfg);
  const int64_t max_steps =
      options.max_env_steps > 0 ? options.max_env_steps : cfg.experiment.train_for_env_steps;
  const double max_seconds =
      options.max_seconds > 0 ? options.max_seconds : double(cfg.experiment.train_for_seconds);
  const PpoLearnerConfig learner_cfg = PpoLearnerConfigFrom(cfg);
  const int64_t per_chunk = cfg.env.num_agents * cfg.sampling.rollout;
  if (learner_cfg.experience_size() % per_chunk != 0) {
    throw std::invalid_argument(fmt::format(
        "sampling.batch_size * sampling.num_batches_per_epoch = {} must be a multiple of "
        "sampling.rollout * env.num_agents = {}",
        learner_cfg.experience_size(), per_chunk));
  }
  // One trainer per run folder, for the whole run (a second one would interleave checkpoints).
  std::optional<checkpoint::RunFolderLock> run_lock;
  if (!options.run_dir.empty()) run_lock.emplace(options.run_dir);
  PpoLearner learner(model_cfg, learner_cfg);
  if (!options.init_weights.empty() && !options.resume) {
    learner.model().params() =
        model::LoadParamsFor<float>(options.init_weights, model_cfg, "--init-weights");
    if (options.progress) *options.progress << "initial weights: " << options.init_weights << "\n";
  }

  LearnerLoopResult result;
  result.model = model_cfg;
  EpisodeWindow window(options.csr_window);
  double elapsed_before = 0.0;  // of the run before its resumption
  const ResumePoint* resume = options.resume.get();
  if (resume) {
    const TrainingCheckpoint& ck = resume->checkpoint;
    CheckCheckpointModel(ck, model_cfg, resume->checkpoint_dir);
    try {
      learner.ImportState(ck.learner);
    } catch (const std::invalid_argument& e) {
      throw checkpoint::CheckpointError(resume->checkpoint_dir.string() + ": " + e.what());
    }
    try {
      const nlohmann::json& p = ck.progress;
      result.received_samples = p.at("received_samples").get<int64_t>();
      result.received_chunks = p.at("received_chunks").get<int64_t>();
      result.trained_samples = p.at("trained_samples").get<int64_t>();
      result.learning_seconds = p.at("learning_seconds").get<double>();
      elapsed_before = p.at("seconds").get<double>();
      for (const auto& c : p.at("curve")) {
        result.curve.push_back({c.at(0).get<int64_t>(), c.at(1).get<double>(),
                                c.at(2).get<double>(), c.at(3).get<double>(),
                                c.at(4).get<int64_t>()});
      }
      for (const auto& m : p.at("window")) window.Add(MetricsFromJson(m));
      window.total = p.at("episodes").get<int64_t>();
    } catch (const nlohmann::json::exception& e) {
      throw checkpoint::CheckpointError((resume->checkpoint_dir / kCheckpointStateFile).string() +
                                        ": malformed progress: " + e.what());
    }
  }

  if (resume && (result.received_samples >= max_steps || elapsed_before >= max_seconds)) {
    result.budget_already_reached = true;
    result.version = learner.version();
    result.seconds = elapsed_before;
    result.episodes = window.total;
    result.params = learner.model().params();
    if (options.progress) {
      *options.progress << fmt::format(
          "nothing to train: the run ({}) already has {} agent-steps in {:.0f} s, and its budget "
          "is {} agent-steps or {:.0f} s; give a larger --max-env-steps or --max-seconds to go "
          "on (summary.json and final.safetensors are left as they are)\n",
          resume->checkpoint_dir.string(), result.received_samples, elapsed_before, max_steps,
          max_seconds);
    }
    return result;
  }

  std::ofstream metrics_file;
  if (!options.run_dir.empty()) {
    const std::filesystem::path dir(options.run_dir);
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "config.yaml") << config::ToYaml(cfg);
    if (resume) TruncateMetrics(dir / "metrics.jsonl", learner.version());
    metrics_file.open(dir / "metrics.jsonl", resume ? std::ios::app : std::ios::trunc);
    if (!metrics_file) throw std::runtime_error("cannot write metrics.jsonl in " + options.run_dir);
  }

  TrainStats last;
  bool have_stats = false;
  const auto t0 = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(elapsed_before));
  auto next_progress = std::chrono::time_point_cast<Clock::duration>(
      Clock::now() + std::chrono::duration<double>(options.progress_every_s));
  auto progress_line = [&](double elapsed, int64_t steps) {
    if (!options.progress) return;
    const double rate = elapsed > 0 ? double(steps) / elapsed : 0.0;
    const double eta = rate > 0 ? double(max_steps - steps) / rate : -1.0;
    std::string losses = "no update yet";
    if (have_stats) {
      losses = fmt::format("loss {:.4f} (pol {:.4f} val {:.4f} ent {:.3f}) kl {:.5f} lr {:.2e}",
                           last.loss.loss, last.loss.policy_loss, last.loss.value_loss,
                           last.loss.entropy, last.kl_mean, last.lr);
    }
    // Lifelong episodes never end with every agent done: their measure is the throughput.
    const std::string quality =
        cfg.env.on_target == "restart"
            ? fmt::format("throughput {:.3f} goals/step",
                          window.Mean(&rollout::EpisodeMetrics::avg_throughput))
            : fmt::format("CSR {:.3f} ISR {:.3f}", window.Mean(&rollout::EpisodeMetrics::csr),
                          window.Mean(&rollout::EpisodeMetrics::isr));
    fmt::print(*options.progress,
               "[{:>7}] steps {:>11} | {:>8.0f} agent-steps/s | ETA {:>7} | v{} | {} | {} ({} ep) "
               "| dropped {}\n",
               Duration(elapsed), steps, rate, Duration(eta), learner.version(), losses, quality,
               window.total, learner.dropped_chunks());
    options.progress->flush();
  };
  auto drain_reports = [&] {
    if (!reports) return;
    for (const auto& m : reports->DrainEpisodes()) window.Add(m);
  };
  auto next_refusal_log = std::chrono::steady_clock::now();
  auto receive = [&](rollout::TrajectoryChunk chunk) {
    ++result.received_chunks;
    result.received_samples += chunk.num_samples();
    const int64_t refused = learner.refused_chunks();
    learner.Add(std::move(chunk));
    if (learner.refused_chunks() > refused && options.progress &&
        (refused == 0 || std::chrono::steady_clock::now() >= next_refusal_log)) {
      *options.progress << fmt::format("warning: chunk refused ({} so far): {}\n",
                                       learner.refused_chunks(), learner.last_refusal());
      next_refusal_log = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    }
  };

  // Checkpoints: the state right after an update, before its weights go out.
  const bool checkpoints = options.checkpoints && !options.run_dir.empty();
  const double checkpoint_every = options.checkpoint_every_s >= 0
                                      ? options.checkpoint_every_s
                                      : double(cfg.experiment.save_every_sec);
  const std::string config_yaml = config::ToYaml(cfg);
  struct Snapshot {
    PpoLearnerState learner;
    std::optional<std::string> actors;
    nlohmann::json progress;
  };
  std::optional<Snapshot> unsaved;  // the last update's state, when not written yet
  int64_t written_version = resume ? learner.version() : -1;
  auto last_write = Clock::now();
  auto progress_json = [&](double seconds) {
    nlohmann::json curve = nlohmann::json::array(), episodes = nlohmann::json::array();
    for (const CurvePoint& c : result.curve)
      curve.push_back({c.agent_steps, c.seconds, c.csr, c.isr, c.episodes});
    for (const auto& m : window.window) episodes.push_back(MetricsToJson(m));
    return nlohmann::json{{"received_samples", result.received_samples},
                          {"received_chunks", result.received_chunks},
                          {"trained_samples", result.trained_samples},
                          {"learning_seconds", result.learning_seconds},
                          {"seconds", seconds},
                          {"episodes", window.total},
                          {"curve", std::move(curve)},
                          {"window", std::move(episodes)}};
  };
  auto write_checkpoint = [&](Snapshot s) {
    TrainingCheckpoint ck;
    ck.model = model_cfg;
    ck.learner = std::move(s.learner);
    ck.config_yaml = config_yaml;
    ck.progress = std::move(s.progress);
    ck.actors = std::move(s.actors);
    const int64_t version = ck.learner.version;
    result.last_checkpoint =
        WriteTrainingCheckpoint(options.run_dir, ck, int(cfg.experiment.keep_checkpoints)).string();
    ++result.checkpoints_written;
    written_version = version;
    last_write = Clock::now();
  };

  weights.Publish(learner.version(), learner.model().params());
  bool stop = false;
  while (!stop) {
    if (options.stop && options.stop->load()) break;
    auto chunk = chunks.Pop(std::chrono::milliseconds(100));
    if (chunk) receive(std::move(*chunk));
    drain_reports();
    const int64_t steps = result.received_samples;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const bool over_budget = steps >= max_steps || elapsed >= max_seconds;
    if (!over_budget && learner.Ready()) {
      last = learner.Train();
      have_stats = true;
      if (last.refused || last.skipped_minibatches > 0) {
        result.refused_updates += last.refused ? 1 : 0;
        result.skipped_minibatches += last.skipped_minibatches;
        if (options.progress) {
          *options.progress << fmt::format(
              "warning: {} not applied, {} not finite; the weights keep their last good values "
              "(refused updates {}, skipped minibatches {})\n",
              last.refused ? "update"
                           : fmt::format("{} minibatch step(s)", last.skipped_minibatches),
              last.refusal, result.refused_updates, result.skipped_minibatches);
        }
      }
      result.learning_seconds += last.seconds;
      result.trained_samples += last.samples;
      if (options.after_update) options.after_update(learner);
      std::optional<std::string> actors;
      if (checkpoints && options.save_actors) {
        actors = options.save_actors();  // waits until every worker is between rollouts
        // What the workers sent after the batch was complete (chunks of the previous weights,
        // which the next update drops anyway) and the episodes they finished are taken now,
        // so that nothing is in flight at the checkpoint.
        while (auto extra = chunks.Pop(std::chrono::milliseconds(0))) receive(std::move(*extra));
        drain_reports();
      }
      const double csr = window.Mean(&rollout::EpisodeMetrics::csr);
      const double isr = window.Mean(&rollout::EpisodeMetrics::isr);
      const double now = std::chrono::duration<double>(Clock::now() - t0).count();
      result.curve.push_back({steps, now, csr, isr, window.total});
      if (metrics_file || options.on_update_metrics) {
        nlohmann::json j = {
            {"version", last.version},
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
            {"csr", csr},
            {"isr", isr},
            {"soc", window.MeanSoc()},
            {"avg_throughput", window.Mean(&rollout::EpisodeMetrics::avg_throughput)},
            {"episodes", window.total},
            {"dropped_chunks", learner.dropped_chunks()},
            {"refused_chunks", learner.refused_chunks()},
            {"refused_updates", result.refused_updates},
            {"skipped_minibatches", result.skipped_minibatches}};
        if (metrics_file) {
          metrics_file << j.dump() << '\n';
          metrics_file.flush();
        }
        if (options.on_update_metrics) {
          std::vector<std::pair<std::string, double>> values;
          for (const auto& [name, value] : j.items()) {
            if (value.is_number()) values.emplace_back(name, value.get<double>());
          }
          options.on_update_metrics(values);
        }
      }
      if (int64_t(window.window.size()) >= options.csr_window && csr >= options.stop_at_csr) {
        stop = true;
      }
      if (checkpoints) {
        const bool due =
            std::chrono::duration<double>(Clock::now() - last_write).count() >= checkpoint_every;
        if (due || options.save_actors) {
          Snapshot snap{learner.ExportState(), std::move(actors), progress_json(now)};
          unsaved.reset();
          if (due) {
            try {
              write_checkpoint(std::move(snap));
            } catch (const checkpoint::CheckpointError& e) {
              // A failed periodic checkpoint (disk full) does not end the run; the next try
              // comes save_every_sec later.
              last_write = Clock::now();
              if (options.progress) *options.progress << "checkpoint failed: " << e.what() << "\n";
            }
          } else {
            unsaved = std::move(snap);
          }
        }
      }
      weights.Publish(learner.version(), learner.model().params());
    }
    if (Clock::now() >= next_progress) {
      progress_line(elapsed, steps);
      next_progress = std::chrono::time_point_cast<Clock::duration>(
          Clock::now() + std::chrono::duration<double>(options.progress_every_s));
    }
    if (over_budget) stop = true;
  }
  drain_reports();
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  result.episodes = window.total;
  result.version = learner.version();
  result.dropped_chunks = learner.dropped_chunks();
  result.params = learner.model().params();
  progress_line(result.seconds, result.received_samples);
  // The run's last checkpoint: of its last update (in-process actors are past it by now), or,
  // without actor states, of the learner as it is.
  std::string checkpoint_error;
  if (checkpoints) {
    try {
      if (unsaved) {
        write_checkpoint(std::move(*unsaved));
      } else if (!options.save_actors && learner.version() > 0 &&
                 learner.version() != written_version) {
        write_checkpoint({learner.ExportState(), std::nullopt, progress_json(result.seconds)});
      }
    } catch (const checkpoint::CheckpointError& e) {
      checkpoint_error = e.what();
    }
  }
  if (!options.run_dir.empty()) {
    model::SaveCheckpoint(learner.model(),
                          (std::filesystem::path(options.run_dir) / "final.safetensors").string(),
                          {{"weights_version", std::to_string(result.version)},
                           {"agent_steps", std::to_string(result.received_samples)}});
    nlohmann::json summary = {
        {"agent_steps", result.received_samples},
        {"seconds", result.seconds},
        {"agent_steps_per_s", result.seconds > 0 ? result.received_samples / result.seconds : 0.0},
        {"version", result.version},
        {"episodes", result.episodes},
        {"received_chunks", result.received_chunks},
        {"trained_samples", result.trained_samples},
        {"dropped_chunks", result.dropped_chunks},
        {"refused_updates", result.refused_updates},
        {"skipped_minibatches", result.skipped_minibatches},
        {"learning_seconds", result.learning_seconds}};
    checkpoint::WriteFileAtomic(std::filesystem::path(options.run_dir) / "summary.json",
                                summary.dump(2) + "\n");
  }
  if (!checkpoint_error.empty())
    throw checkpoint::CheckpointError("the run's last checkpoint failed: " + checkpoint_error);
  return result;
}

}  // namespace srmt::learner
