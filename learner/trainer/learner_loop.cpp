// The learner loop: chunks in, updates, weights out, progress, metrics and the run folder.
#include "learner/trainer/learner_loop.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/config/loader.hpp"
#include "common/srmt/checkpoint.hpp"
#include "learner/trainer/ppo_learner.hpp"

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
  void Add(const env::EpisodeMetrics& m) {
    window.push_back(m);
    if (window.size() > capacity) window.pop_front();
    ++total;
  }
  double Mean(double env::EpisodeMetrics::*field) const {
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
  std::deque<env::EpisodeMetrics> window;
  int64_t total = 0;
};

}  // namespace

model::ModelConfig ModelConfigFrom(const config::Config& c) {
  model::ModelConfig m = model::Preset(c.model.preset, model::ParseCore(c.model.core));
  m.num_filters = int(c.model.num_filters);
  m.num_res_blocks = int(c.model.num_res_blocks);
  m.hidden_size = int(c.model.hidden_size);
  m.num_heads = int(c.model.num_heads);
  m.history_len = int(c.model.history_len);
  m.max_position_embeddings = int(c.model.max_position_embeddings);
  m.dropout = c.model.dropout;
  m.obs_size = int(2 * c.env.obs_radius + 1);
  m.Validate();
  return m;
}

LearnerLoopResult RunLearnerLoop(const LearnerLoopOptions& options, ChunkSource& chunks,
                                 WeightsPublisher& weights, EpisodeReports* reports) {
  const config::Config& cfg = options.config;
  config::Validate(cfg);
  const model::ModelConfig model_cfg = ModelConfigFrom(cfg);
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
  PpoLearner learner(model_cfg, learner_cfg);

  std::ofstream metrics_file;
  if (!options.run_dir.empty()) {
    std::filesystem::create_directories(options.run_dir);
    std::ofstream(std::filesystem::path(options.run_dir) / "config.yaml") << config::ToYaml(cfg);
    metrics_file.open(std::filesystem::path(options.run_dir) / "metrics.jsonl");
    if (!metrics_file) throw std::runtime_error("cannot write metrics.jsonl in " + options.run_dir);
  }

  LearnerLoopResult result;
  result.model = model_cfg;
  EpisodeWindow window(options.csr_window);
  TrainStats last;
  bool have_stats = false;
  const auto t0 = Clock::now();
  auto next_progress = std::chrono::time_point_cast<Clock::duration>(
      t0 + std::chrono::duration<double>(options.progress_every_s));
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
    fmt::print(*options.progress,
               "[{:>7}] steps {:>11} | {:>8.0f} agent-steps/s | ETA {:>7} | v{} | {} | CSR {:.3f} "
               "ISR {:.3f} ({} ep) | dropped {}\n",
               Duration(elapsed), steps, rate, Duration(eta), learner.version(), losses,
               window.Mean(&env::EpisodeMetrics::csr), window.Mean(&env::EpisodeMetrics::isr),
               window.total, learner.dropped_chunks());
    options.progress->flush();
  };
  auto drain_reports = [&] {
    if (!reports) return;
    for (const auto& m : reports->DrainEpisodes()) window.Add(m);
  };

  weights.Publish(learner.version(), learner.model().params());
  bool stop = false;
  while (!stop) {
    if (options.stop && options.stop->load()) break;
    auto chunk = chunks.Pop(std::chrono::milliseconds(100));
    if (chunk) {
      ++result.received_chunks;
      result.received_samples += chunk->num_samples();
      learner.Add(std::move(*chunk));
    }
    drain_reports();
    const int64_t steps = result.received_samples;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const bool over_budget = steps >= max_steps || elapsed >= max_seconds;
    if (!over_budget && learner.Ready()) {
      last = learner.Train();
      have_stats = true;
      result.learning_seconds += last.seconds;
      result.trained_samples += last.samples;
      if (options.after_update) options.after_update(learner);
      weights.Publish(learner.version(), learner.model().params());
      const double csr = window.Mean(&env::EpisodeMetrics::csr);
      const double isr = window.Mean(&env::EpisodeMetrics::isr);
      const double now = std::chrono::duration<double>(Clock::now() - t0).count();
      result.curve.push_back({steps, now, csr, isr, window.total});
      if (metrics_file) {
        nlohmann::json j = {{"version", last.version},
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
                            {"avg_throughput", window.Mean(&env::EpisodeMetrics::avg_throughput)},
                            {"episodes", window.total},
                            {"dropped_chunks", learner.dropped_chunks()}};
        metrics_file << j.dump() << '\n';
        metrics_file.flush();
      }
      if (int64_t(window.window.size()) >= options.csr_window && csr >= options.stop_at_csr) {
        stop = true;
      }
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
        {"learning_seconds", result.learning_seconds}};
    std::ofstream(std::filesystem::path(options.run_dir) / "summary.json")
        << summary.dump(2) << '\n';
  }
  return result;
}

}  // namespace srmt::learner
