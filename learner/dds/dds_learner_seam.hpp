// The learner side of the seam over DDS (learner/trainer/learner_loop.hpp): chunks from the
// trajectory topic, validated; weights onto the weights topic; episodes from the actors'
// metrics samples. Also what the fleet's metrics need: policy lag and per-worker throughput.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/srmt/config.hpp"
#include "common/transport/metrics_channel.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/trajectory_channel.hpp"
#include "common/transport/weights_channel.hpp"
#include "learner/dds/chunk_validation.hpp"
#include "learner/trainer/learner_loop.hpp"

namespace srmt::learner {

// What arrived from one worker (actor process) since the fleet started.
struct WorkerTraffic {
  int64_t chunks = 0;
  int64_t agent_steps = 0;
  double last_chunk_s = 0.0;  // seconds since the source was made
};

struct ChunkSourceStats {
  int64_t accepted = 0;
  int64_t rejected = 0;
  std::array<int64_t, size_t(ChunkFault::kCount_)> rejected_by{};  // per ChunkFault
  // Policy lag of accepted chunks: the learner's published version minus the chunk's.
  int64_t lag_sum = 0;
  int64_t lag_max = 0;
  std::map<int32_t, WorkerTraffic> workers;  // by worker id
  double lag_mean() const { return accepted > 0 ? double(lag_sum) / double(accepted) : 0.0; }
};

// Takes chunks off the trajectory topic and hands out only those ValidateChunk accepts (against
// the version `learner_version` holds: the last one published); a refused chunk is counted and
// logged (the first at once, then at most one line a second with the count left unsaid).
class DdsChunkSource : public ChunkSource {
 public:
  DdsChunkSource(transport::Participant& participant, ChunkExpectation expected,
                 const std::atomic<int64_t>* learner_version);

  std::optional<rollout::TrajectoryChunk> Pop(std::chrono::milliseconds timeout) override;
  ChunkSourceStats stats() const;
  transport::TrajectoryReaderStats reader_stats() const { return reader_.stats(); }
  int matched_writers() const { return reader_.matched_writers(); }

 private:
  void Refuse(const transport::TrajectoryMessage& chunk, const ChunkVerdict& verdict);

  ChunkExpectation expected_;
  const std::atomic<int64_t>* learner_version_;
  transport::TrajectoryReader reader_;
  const std::chrono::steady_clock::time_point t0_;
  mutable std::mutex mu_;
  ChunkSourceStats stats_;
  std::chrono::steady_clock::time_point last_log_{};
  int64_t unlogged_ = 0;
};

// Publishes every version with the model config's JSON; `version()` is the last published
// (-1 before the first), what the chunk source checks chunks against.
class DdsWeightsPublisher : public WeightsPublisher {
 public:
  DdsWeightsPublisher(transport::Participant& participant, std::string experiment,
                      const model::ModelConfig& model);
  void Publish(int64_t version, const std::vector<float>& params) override;
  const std::atomic<int64_t>& version() const { return version_; }
  int matched_readers() const { return writer_.matched_readers(); }

 private:
  transport::WeightsWriter writer_;
  transport::WeightsMessage message_;  // params buffer reused across versions
  std::atomic<int64_t> version_{-1};
};

// Reads the metrics topic on a thread of its own: finished-episode samples of this
// experiment's actors are queued for DrainEpisodes, the actors' other samples kept (newest
// per process) for the fleet's progress line.
class DdsEpisodeReports : public EpisodeReports {
 public:
  DdsEpisodeReports(transport::Participant& participant, std::string experiment);
  ~DdsEpisodeReports() override;

  std::vector<env::EpisodeMetrics> DrainEpisodes() override;
  // The newest non-episode metrics sample of every actor process, by "host:pid".
  std::map<std::string, transport::MetricsMessage> actor_metrics() const;
  int64_t malformed() const { return malformed_.load(); }

 private:
  void Run();

  std::string experiment_;
  transport::MetricsReader reader_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::vector<env::EpisodeMetrics> episodes_;
  std::map<std::string, transport::MetricsMessage> actor_metrics_;
  std::atomic<int64_t> malformed_{0};
  std::thread thread_;
};

}  // namespace srmt::learner
