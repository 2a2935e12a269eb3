// MakeLocalActors: rollout workers in threads, their states for checkpoints.
#include "actor/local_actors.hpp"

#include <fmt/format.h>

#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "actor/rollout_worker.hpp"
#include "common/checkpoint/byte_io.hpp"
#include "common/checkpoint/checkpoint_error.hpp"
#include "common/config/resolve.hpp"
#include "env_server/env/episodes.hpp"

namespace srmt::actor {
namespace {

class ThreadedWorkers : public rollout::LocalActors {
 public:
  ThreadedWorkers(const config::Config& cfg, rollout::ChunkSink* sink,
                  rollout::WeightsSource* weights) {
    const model::ModelConfig model_cfg = config::ModelConfigFrom(cfg);
    const int num_actors = int(cfg.sampling.num_workers);
    const int num_envs = int(cfg.sampling.num_envs_per_worker);
    std::shared_ptr<const env::EpisodeSource> episodes = env::EpisodeSourceFrom(cfg.env);
    RolloutWorkerConfig wc = RolloutWorkerConfigFrom(cfg, num_envs, num_actors);
    for (int i = 0; i < num_actors; ++i) {
      wc.worker_id = i;
      wc.seed = config::WorkerSeed(cfg, i);
      workers_.push_back(std::make_unique<RolloutWorker>(wc, model_cfg, episodes, sink, weights));
    }
  }
  ~ThreadedWorkers() override {
    for (auto& t : threads_)
      if (t.joinable()) t.join();
  }

  void Start(std::atomic<bool>& stop) override {
    for (auto& w : workers_) {
      threads_.emplace_back([this, &stop, wp = w.get()] {
        try {
          wp->Run(stop);
        } catch (...) {
          std::lock_guard lock(error_mu_);
          if (!error_) error_ = std::current_exception();
          stop.store(true);
        }
      });
    }
  }

  void Join() override {
    for (auto& t : threads_)
      if (t.joinable()) t.join();
    if (error_) std::rethrow_exception(error_);
  }

  int size() const override { return int(workers_.size()); }

  std::string SaveState() const override {
    checkpoint::ByteWriter out;
    out.PutTag("ACTS");
    out.Put<uint32_t>(uint32_t(workers_.size()));
    for (const auto& w : workers_) {
      checkpoint::ByteWriter one;
      w->SaveState(one);
      out.PutString(one.bytes());
    }
    return out.Take();
  }

  void LoadState(const std::string& state, const std::string& what) override {
    checkpoint::ByteReader in(state, what);
    in.ExpectTag("ACTS");
    const uint32_t n = in.Get<uint32_t>();
    if (n != workers_.size()) {
      throw checkpoint::CheckpointError(fmt::format(
          "{}: the checkpoint holds {} actor states, this run has {} actors (--actors / "
          "sampling.num_workers must be as when it was saved)",
          what, n, workers_.size()));
    }
    for (auto& w : workers_) {
      const std::string one = in.GetString();
      checkpoint::ByteReader r(one, what);
      w->LoadState(r);
      r.ExpectEnd();
    }
    in.ExpectEnd();
  }

  std::vector<rollout::EpisodeMetrics> DrainEpisodes() override {
    std::vector<rollout::EpisodeMetrics> all;
    for (auto& w : workers_) {
      auto m = w->DrainEpisodes();
      all.insert(all.end(), m.begin(), m.end());
    }
    return all;
  }

  rollout::RolloutTimings timings() const override {
    rollout::RolloutTimings sum;
    for (const auto& w : workers_) sum += w->timings();
    return sum;
  }

 private:
  std::vector<std::unique_ptr<RolloutWorker>> workers_;
  std::vector<std::thread> threads_;
  std::mutex error_mu_;
  std::exception_ptr error_;
};

}  // namespace

std::unique_ptr<rollout::LocalActors> MakeLocalActors(const config::Config& config,
                                                      rollout::ChunkSink* sink,
                                                      rollout::WeightsSource* weights) {
  return std::make_unique<ThreadedWorkers>(config, sink, weights);
}

rollout::LocalActorsFactory LocalActorsFor(const config::Config& config) {
  return [config](rollout::ChunkSink* sink, rollout::WeightsSource* weights) {
    return MakeLocalActors(config, sink, weights);
  };
}

}  // namespace srmt::actor
