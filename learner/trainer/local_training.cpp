// The in-process actor-learner run: the local actors around the learner loop.
#include "learner/trainer/local_training.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/config/resolve.hpp"
#include "common/rollout/in_process.hpp"
#include "learner/trainer/ppo_learner.hpp"
#include "learner/trainer/run_folder.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace srmt::learner {

LocalTrainingResult RunLocalTraining(const LocalTrainingOptions& options) {
  const config::Config& cfg = options.config;
  config::Validate(cfg);
  const model::ModelConfig model_cfg = config::ModelConfigFrom(cfg);
  const int num_actors = int(cfg.sampling.num_workers);
  const int num_envs = int(cfg.sampling.num_envs_per_worker);
  if (!options.make_actors) {
    throw std::invalid_argument("RunLocalTraining: no make_actors (actor::LocalActorsFor)");
  }

  rollout::ChunkQueue queue(size_t(std::max(4, 2 * num_actors * num_envs)));
  rollout::InProcessWeights weights;
  const std::unique_ptr<rollout::LocalActors> actors = options.make_actors(&queue, &weights);

  if (options.resume)
    CheckCheckpointModel(options.resume->checkpoint, model_cfg, options.resume->checkpoint_dir);
  if (options.resume && options.resume->checkpoint.actors) {
    actors->LoadState(*options.resume->checkpoint.actors,
                      (options.resume->checkpoint_dir / kCheckpointActorsFile).string());
  } else if (options.resume && options.progress) {
    *options.progress << "note: " << options.resume->checkpoint_dir.string()
                      << " holds no actor states; the actors start afresh\n";
  }
  // One flag stops workers and loop: the caller's (a signal handler), set too on a worker error.
  std::atomic<bool> own_stop{false};
  std::atomic<bool>& stop = options.stop ? *options.stop : own_stop;
  actors->Start(stop);
  auto shut_down = [&] {
    stop.store(true);
    queue.Close();
    weights.NotifyAll();
    actors->Join();  // rethrows a worker's error
  };

  LearnerLoopOptions lo;
  static_cast<LearnerRunSettings&>(lo) = options;
  if (options.run_dir.empty() && options.resume) lo.run_dir = options.resume->run_dir.string();
  // Synchronous workers wait for weights after each batch, so their state can be taken then;
  // asynchronous ones may be blocked pushing into the queue the loop is not draining.
  if (!cfg.sampling.async_rl) lo.save_actors = [&] { return actors->SaveState(); };
  lo.stop = &stop;
  lo.write_summary = false;  // written below, with the workers' time split
  LearnerLoopResult loop;
  try {
    loop = RunLearnerLoop(lo, queue, weights, actors.get());
  } catch (...) {
    try {
      shut_down();
    } catch (...) {  // the loop's error is the one to report
    }
    throw;
  }
  shut_down();

  LocalTrainingResult result;
  static_cast<LearnerLoopResult&>(result) = std::move(loop);
  result.num_actors = num_actors;
  result.workers = actors->timings();
  if (!lo.run_dir.empty() && !result.budget_already_reached) {
    // The loop's summary plus the workers' side of the time split.
    nlohmann::json summary = LoopSummary(result);
    summary["collected_agent_steps"] = result.workers.agent_steps;
    summary["env_steps"] = result.workers.env_steps;
    summary["num_actors"] = result.num_actors;
    summary["env_seconds"] = result.workers.env;
    summary["inference_seconds"] = result.workers.inference;
    summary["assembly_seconds"] = result.workers.assembly;
    summary["waiting_seconds"] = result.workers.waiting;
    summary["pushing_seconds"] = result.workers.pushing;
    WriteRunSummary(lo.run_dir, summary);
  }
  return result;
}

void PrintThroughputSplit(std::ostream& os, const LocalTrainingResult& r) {
  // Worker-side seconds are summed over workers; shares are of all accounted time.
  const rollout::RolloutTimings& w = r.workers;
  const double busy = w.env + w.inference + w.assembly;
  const double total = busy + r.learning_seconds;
  auto pct = [&](double x) { return total > 0 ? 100.0 * x / total : 0.0; };
  fmt::print(os,
             "throughput: {:.0f} agent-steps/s ({} agent-steps, {} env steps in {:.1f} s, {} "
             "actors, {} updates, {} chunks dropped for policy lag)\n",
             r.agent_steps_per_second(), w.agent_steps, w.env_steps, r.seconds, r.num_actors,
             r.version, r.dropped_chunks);
  fmt::print(os,
             "time split (of {:.1f} busy s): env {:.1f}% ({:.1f} s), inference {:.1f}% ({:.1f} "
             "s), actor assembly {:.1f}% ({:.1f} s), learning {:.1f}% ({:.1f} s); actors also "
             "waited {:.1f} s for weights and {:.1f} s on the queue\n",
             total, pct(w.env), w.env, pct(w.inference), w.inference, pct(w.assembly), w.assembly,
             pct(r.learning_seconds), r.learning_seconds, w.waiting, w.pushing);
}

}  // namespace srmt::learner
