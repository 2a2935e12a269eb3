// The in-process actor-learner loop, its progress lines, metrics and run folder.
#include "learner/trainer/local_training.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "actor/episodes.hpp"
#include "actor/rollout/in_process.hpp"
#include "actor/rollout_worker.hpp"
#include "common/config/loader.hpp"
#include "common/srmt/checkpoint.hpp"
#include "env_server/map/rng.hpp"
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

LocalTrainingResult RunLocalTraining(const LocalTrainingOptions& options) {
  const config::Config& cfg = options.config;
  config::Validate(cfg);
  const model::ModelConfig model_cfg = ModelConfigFrom(cfg);
  const int64_t max_steps =
      options.max_env_steps > 0 ? options.max_env_steps : cfg.experiment.train_for_env_steps;
  const double max_seconds =
      options.max_seconds > 0 ? options.max_seconds : double(cfg.experiment.train_for_seconds);
  const int num_actors =
      options.num_actors > 0 ? options.num_actors : int(cfg.sampling.num_workers);
  const int num_envs = int(cfg.sampling.num_envs_per_worker);
  const int T = int(cfg.sampling.rollout);

  std::shared_ptr<const actor::EpisodeSource> episodes = actor::EpisodeSourceFrom(cfg.env);
  const PpoLearnerConfig learner_cfg = PpoLearnerConfigFrom(cfg);
  PpoLearner learner(model_cfg, learner_cfg);

  std::ofstream metrics_file;
  if (!options.run_dir.empty()) {
    std::filesystem::create_directories(options.run_dir);
    std::ofstream(std::filesystem::path(options.run_dir) / "config.yaml") << config::ToYaml(cfg);
    metrics_file.open(std::filesystem::path(options.run_dir) / "metrics.jsonl");
    if (!metrics_file) throw std::runtime_error("cannot write metrics.jsonl in " + options.run_dir);
  }

  rollout::ChunkQueue queue(size_t(std::max(4, 2 * num_actors * num_envs)));
  rollout::InProcessWeights weights;
  auto publish = [&] {
    auto snap = std::make_shared<rollout::WeightsSnapshot>();
    snap->version = learner.version();
    snap->params = learner.model().params();
    weights.Publish(std::move(snap));
  };

  const int agents = int(cfg.env.num_agents);
  const int64_t per_rollout = int64_t(num_envs) * agents * T;
  const int64_t experience = learner_cfg.experience_size();
  if (experience % (int64_t(agents) * T) != 0) {
    throw std::invalid_argument(fmt::format(
        "sampling.batch_size * sampling.num_batches_per_epoch = {} must be a multiple of "
        "sampling.rollout * env.num_agents = {}",
        experience, int64_t(agents) * T));
  }
  actor::RolloutWorkerConfig wc;
  wc.num_envs = num_envs;
  wc.rollout = T;
  wc.reward_scale = cfg.ppo.reward_scale;
  wc.reward_clip = cfg.ppo.reward_clip;
  // Synchronous sampling: together the workers collect one experience batch per version.
  wc.rollouts_per_version = cfg.sampling.async_rl ? 0
                                                  : (experience + per_rollout * num_actors - 1) /
                                                        (per_rollout * num_actors);
  std::vector<std::unique_ptr<actor::RolloutWorker>> workers;
  for (int i = 0; i < num_actors; ++i) {
    wc.worker_id = i;
    wc.seed = env::DeriveSeed(uint64_t(cfg.experiment.seed), uint64_t(1000 + i));
    workers.push_back(
        std::make_unique<actor::RolloutWorker>(wc, model_cfg, episodes, &queue, &weights));
  }
  publish();

  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  std::exception_ptr worker_error;
  std::mutex error_mu;
  const auto t0 = Clock::now();
  for (auto& w : workers) {
    threads.emplace_back([&, wp = w.get()] {
      try {
        wp->Run(stop);
      } catch (...) {
        std::lock_guard lock(error_mu);
        if (!worker_error) worker_error = std::current_exception();
        stop.store(true);
      }
    });
  }

  LocalTrainingResult result;
  result.model = model_cfg;
  result.num_actors = num_actors;
  EpisodeWindow window(options.csr_window);
  TrainStats last;
  bool have_stats = false;
  auto next_progress = std::chrono::time_point_cast<Clock::duration>(
      t0 + std::chrono::duration<double>(options.progress_every_s));
  auto collected = [&] {
    int64_t n = 0;
    for (auto& w : workers) n += w->timings().agent_steps;
    return n;
  };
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

  auto shut_down = [&] {
    stop.store(true);
    queue.Close();
    weights.NotifyAll();
    for (auto& t : threads)
      if (t.joinable()) t.join();
  };
  try {
    while (!stop.load()) {
      auto chunk = queue.Pop(std::chrono::milliseconds(100));
      if (chunk) learner.Add(std::move(*chunk));
      for (auto& w : workers)
        for (const auto& m : w->DrainEpisodes()) window.Add(m);
      const int64_t steps = collected();
      const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
      const bool over_budget = steps >= max_steps || elapsed >= max_seconds;
      if (!over_budget && learner.Ready()) {
        last = learner.Train();
        have_stats = true;
        result.learning_seconds += last.seconds;
        result.trained_samples += last.samples;
        publish();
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
          stop.store(true);
        }
      }
      if (Clock::now() >= next_progress) {
        progress_line(elapsed, steps);
        next_progress = std::chrono::time_point_cast<Clock::duration>(
            Clock::now() + std::chrono::duration<double>(options.progress_every_s));
      }
      if (over_budget) stop.store(true);
    }
  } catch (...) {
    shut_down();
    throw;
  }
  shut_down();
  if (worker_error) std::rethrow_exception(worker_error);

  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  for (auto& w : workers) {
    const actor::RolloutTimings tm = w->timings();
    result.agent_steps += tm.agent_steps;
    result.env_steps += tm.env_steps;
    result.env_seconds += tm.env;
    result.inference_seconds += tm.inference;
    result.assembly_seconds += tm.assembly;
    result.waiting_seconds += tm.waiting;
    result.pushing_seconds += tm.pushing;
    for (const auto& m : w->DrainEpisodes()) window.Add(m);
  }
  result.episodes = window.total;
  result.version = learner.version();
  result.dropped_chunks = learner.dropped_chunks();
  result.params = learner.model().params();
  progress_line(result.seconds, result.agent_steps);
  if (!options.run_dir.empty()) {
    model::SaveCheckpoint(learner.model(),
                          (std::filesystem::path(options.run_dir) / "final.safetensors").string(),
                          {{"weights_version", std::to_string(result.version)},
                           {"agent_steps", std::to_string(result.agent_steps)}});
    nlohmann::json summary = {{"agent_steps", result.agent_steps},
                              {"env_steps", result.env_steps},
                              {"seconds", result.seconds},
                              {"agent_steps_per_s", result.agent_steps_per_second()},
                              {"version", result.version},
                              {"episodes", result.episodes},
                              {"dropped_chunks", result.dropped_chunks},
                              {"num_actors", result.num_actors},
                              {"env_seconds", result.env_seconds},
                              {"inference_seconds", result.inference_seconds},
                              {"assembly_seconds", result.assembly_seconds},
                              {"waiting_seconds", result.waiting_seconds},
                              {"pushing_seconds", result.pushing_seconds},
                              {"learning_seconds", result.learning_seconds}};
    std::ofstream(std::filesystem::path(options.run_dir) / "summary.json")
        << summary.dump(2) << '\n';
  }
  return result;
}

void PrintThroughputSplit(std::ostream& os, const LocalTrainingResult& r) {
  // Worker-side seconds are summed over workers; shares are of all accounted time.
  const double busy = r.env_seconds + r.inference_seconds + r.assembly_seconds;
  const double total = busy + r.learning_seconds;
  auto pct = [&](double x) { return total > 0 ? 100.0 * x / total : 0.0; };
  fmt::print(os,
             "throughput: {:.0f} agent-steps/s ({} agent-steps, {} env steps in {:.1f} s, {} "
             "actors, {} updates, {} chunks dropped for policy lag)\n",
             r.agent_steps_per_second(), r.agent_steps, r.env_steps, r.seconds, r.num_actors,
             r.version, r.dropped_chunks);
  fmt::print(os,
             "time split (of {:.1f} busy s): env {:.1f}% ({:.1f} s), inference {:.1f}% ({:.1f} "
             "s), actor assembly {:.1f}% ({:.1f} s), learning {:.1f}% ({:.1f} s); actors also "
             "waited {:.1f} s for weights and {:.1f} s on the queue\n",
             total, pct(r.env_seconds), r.env_seconds, pct(r.inference_seconds),
             r.inference_seconds, pct(r.assembly_seconds), r.assembly_seconds,
             pct(r.learning_seconds), r.learning_seconds, r.waiting_seconds, r.pushing_seconds);
}

}  // namespace srmt::learner
