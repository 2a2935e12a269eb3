// The in-process actor-learner run: rollout-worker threads around the learner loop.
#include "learner/trainer/cli/local_training.hpp"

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

#include "actor/rollout_worker.hpp"
#include "common/checkpoint/atomic_file.hpp"
#include "common/checkpoint/byte_io.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/config/loader.hpp"
#include "common/config/resolve.hpp"
#include "common/rollout/in_process.hpp"
#include "common/util/rng.hpp"
#include "env_server/env/episodes.hpp"
#include "learner/trainer/ppo_learner.hpp"
#include "learner/trainer/run_folder.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace srmt::learner {
namespace {

class WorkerReports : public rollout::EpisodeReports {
 public:
  explicit WorkerReports(std::vector<std::unique_ptr<actor::RolloutWorker>>& w) : w_(w) {}
  std::vector<rollout::EpisodeMetrics> DrainEpisodes() override {
    std::vector<rollout::EpisodeMetrics> all;
    for (auto& w : w_) {
      auto m = w->DrainEpisodes();
      all.insert(all.end(), m.begin(), m.end());
    }
    return all;
  }

 private:
  std::vector<std::unique_ptr<actor::RolloutWorker>>& w_;
};

// The workers' states, one after the other (checkpoints' actors.bin).
std::string SaveWorkers(const std::vector<std::unique_ptr<actor::RolloutWorker>>& workers) {
  checkpoint::ByteWriter out;
  out.PutTag("ACTS");
  out.Put<uint32_t>(uint32_t(workers.size()));
  for (const auto& w : workers) {
    checkpoint::ByteWriter one;
    w->SaveState(one);
    out.PutString(one.bytes());
  }
  return out.Take();
}

void RestoreWorkers(std::vector<std::unique_ptr<actor::RolloutWorker>>& workers,
                    const std::string& state, const std::string& what) {
  checkpoint::ByteReader in(state, what);
  in.ExpectTag("ACTS");
  const uint32_t n = in.Get<uint32_t>();
  if (n != workers.size()) {
    throw checkpoint::CheckpointError(
        fmt::format("{}: the checkpoint holds {} actor states, this run has {} actors (--actors / "
                    "sampling.num_workers must be as when it was saved)",
                    what, n, workers.size()));
  }
  for (auto& w : workers) {
    const std::string one = in.GetString();
    checkpoint::ByteReader r(one, what);
    w->LoadState(r);
    r.ExpectEnd();
  }
  in.ExpectEnd();
}

}  // namespace

LocalTrainingResult RunLocalTraining(const LocalTrainingOptions& options) {
  const config::Config& cfg = options.config;
  config::Validate(cfg);
  const model::ModelConfig model_cfg = config::ModelConfigFrom(cfg);
  const int num_actors = int(cfg.sampling.num_workers);
  const int num_envs = int(cfg.sampling.num_envs_per_worker);

  std::shared_ptr<const env::EpisodeSource> episodes = env::EpisodeSourceFrom(cfg.env);
  rollout::ChunkQueue queue(size_t(std::max(4, 2 * num_actors * num_envs)));
  rollout::InProcessWeights weights;

  actor::RolloutWorkerConfig wc = actor::RolloutWorkerConfigFrom(cfg, num_envs, num_actors);
  std::vector<std::unique_ptr<actor::RolloutWorker>> workers;
  for (int i = 0; i < num_actors; ++i) {
    wc.worker_id = i;
    wc.seed = config::WorkerSeed(cfg, i);
    workers.push_back(
        std::make_unique<actor::RolloutWorker>(wc, model_cfg, episodes, &queue, &weights));
  }

  if (options.resume)
    CheckCheckpointModel(options.resume->checkpoint, model_cfg, options.resume->checkpoint_dir);
  if (options.resume && options.resume->checkpoint.actors) {
    RestoreWorkers(workers, *options.resume->checkpoint.actors,
                   (options.resume->checkpoint_dir / kCheckpointActorsFile).string());
  } else if (options.resume && options.progress) {
    *options.progress << "note: " << options.resume->checkpoint_dir.string()
                      << " holds no actor states; the actors start afresh\n";
  }
  // One flag stops workers and loop: the caller's (a signal handler), set too on a worker error.
  std::atomic<bool> own_stop{false};
  std::atomic<bool>& stop = options.stop ? *options.stop : own_stop;
  std::vector<std::thread> threads;
  std::exception_ptr worker_error;
  std::mutex error_mu;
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
  auto shut_down = [&] {
    stop.store(true);
    queue.Close();
    weights.NotifyAll();
    for (auto& t : threads)
      if (t.joinable()) t.join();
  };

  LearnerLoopOptions lo;
  static_cast<LearnerRunSettings&>(lo) = options;
  if (options.run_dir.empty() && options.resume) lo.run_dir = options.resume->run_dir.string();
  // Synchronous workers wait for weights after each batch, so their state can be taken then;
  // asynchronous ones may be blocked pushing into the queue the loop is not draining.
  if (!cfg.sampling.async_rl) lo.save_actors = [&] { return SaveWorkers(workers); };
  lo.stop = &stop;
  lo.write_summary = false;  // written below, with the workers' time split
  WorkerReports reports(workers);
  LearnerLoopResult loop;
  try {
    loop = RunLearnerLoop(lo, queue, weights, &reports);
  } catch (...) {
    shut_down();
    throw;
  }
  shut_down();
  if (worker_error) std::rethrow_exception(worker_error);

  LocalTrainingResult result;
  static_cast<LearnerLoopResult&>(result) = std::move(loop);
  result.num_actors = num_actors;
  for (auto& w : workers) result.workers += w->timings();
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
  const actor::RolloutTimings& w = r.workers;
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
