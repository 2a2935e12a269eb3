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
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/model/config.hpp"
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

// The verdict on each worker's latest chunk of this experiment (another experiment's chunk says
// nothing of ours): whether the learner takes that worker's chunks now. Written by the chunk
// source, read by the episode reports (any threads).
class WorkerStanding {
 public:
  static constexpr size_t kMaxWorkers = 1 << 16;  // workers remembered; later ones stay unknown

  void Record(int32_t worker, bool accepted);
  // nullopt while no chunk of `worker` has come.
  std::optional<bool> Accepted(int32_t worker) const;

 private:
  mutable std::mutex mu_;
  std::map<int32_t, bool> accepted_;
};

// Takes chunks off the trajectory topic and hands out only those ValidateChunk accepts (against
// the version `learner_version` holds: the last one published); a refused chunk is counted and
// logged (the first at once, then at most one line a second with the count left unsaid).
//
// Healing a deaf reader: RequestHeal() (any thread) makes the next Pop replace the trajectory
// reader by a new one on a participant of its own (`heal_participant`: a fresh shared-memory
// port and GUID, which the actors' writers discover and match anew), so a reader that stopped
// hearing (a transport port gone bad) is replaced without restarting the learner. Chunks still
// in the old reader are lost; the writers resend nothing (their samples were never delivered).
class DdsChunkSource : public rollout::ChunkSource {
 public:
  DdsChunkSource(transport::Participant& participant, ChunkExpectation expected,
                 const std::atomic<int64_t>* learner_version,
                 std::optional<transport::ParticipantConfig> heal_participant = std::nullopt);

  std::optional<rollout::TrajectoryChunk> Pop(std::chrono::milliseconds timeout) override;
  ChunkSourceStats stats() const;
  transport::TrajectoryReaderStats reader_stats() const;  // summed over the readers so far
  int matched_writers() const;
  void RequestHeal() { heal_requested_.store(true); }
  int64_t heals() const { return heals_.load(); }
  const WorkerStanding& standing() const { return standing_; }
  // Fault injection (tests): `after` from construction the first reader goes deaf
  // (TrajectoryReader::Deafen); tests set it through LearnerCommandHooks.
  void DeafenAfter(std::chrono::milliseconds after) { deafen_after_ = after; }

 private:
  void Refuse(const transport::TrajectoryMessage& chunk, const ChunkVerdict& verdict);
  void Heal();  // on the Pop thread

  ChunkExpectation expected_;
  const std::atomic<int64_t>* learner_version_;
  std::optional<transport::ParticipantConfig> heal_config_;
  mutable std::mutex reader_mu_;  // the reader and participant swap under it
  std::unique_ptr<transport::Participant> heal_participant_;
  std::unique_ptr<transport::TrajectoryReader> reader_;
  transport::TrajectoryReaderStats past_readers_;
  std::atomic<bool> heal_requested_{false};
  std::atomic<int64_t> heals_{0};
  std::optional<std::chrono::milliseconds> deafen_after_;
  bool deafened_ = false;
  const std::chrono::steady_clock::time_point t0_;
  mutable std::mutex mu_;
  ChunkSourceStats stats_;
  WorkerStanding standing_;
  std::chrono::steady_clock::time_point last_log_{};
  int64_t unlogged_ = 0;
};

// Publishes every version with the model config's JSON; `version()` is the last published
// (-1 before the first), what the chunk source checks chunks against.
class DdsWeightsPublisher : public rollout::WeightsPublisher {
 public:
  DdsWeightsPublisher(transport::Participant& participant, std::string experiment,
                      const model::ModelConfig& model);
  void Publish(int64_t version, const std::vector<float>& params) override;
  const std::atomic<int64_t>& version() const { return version_; }
  int matched_readers() const { return writer_.matched_readers(); }
  bool zero_copy() const { return writer_.zero_copy(); }  // the profiles chose zero-copy blocks

 private:
  transport::WeightsWriter writer_;
  transport::WeightsMessage message_;  // params buffer reused across versions
  std::atomic<int64_t> version_{-1};
};

// Reads the metrics topic on a thread of its own: finished-episode samples of this
// experiment's actors are queued for DrainEpisodes, the actors' other samples kept (newest
// per process) for the fleet's progress line.
//
// Statistics only from accepted chunks: with a `standing`, a worker's episodes are handed out
// only while the learner accepts its chunks (its latest chunk's verdict). Episodes of a worker
// whose chunks are refused (another config, a hostile publisher) are dropped and counted; those
// of a worker with no chunk yet wait (up to kMaxPendingPerWorker) for its first verdict, since
// the metrics and trajectory topics race.
class DdsEpisodeReports : public rollout::EpisodeReports {
 public:
  static constexpr size_t kMaxPendingPerWorker = 4096;

  DdsEpisodeReports(transport::Participant& participant, std::string experiment,
                    const WorkerStanding* standing = nullptr);
  ~DdsEpisodeReports() override;

  std::vector<rollout::EpisodeMetrics> DrainEpisodes() override;
  // The newest non-episode metrics sample of every actor process, by "host:pid".
  std::map<std::string, transport::MetricsMessage> actor_metrics() const;
  int64_t malformed() const { return malformed_.load(); }
  // Episodes dropped because their worker's chunks were refused (or overflowed the queues).
  int64_t refused() const { return refused_.load(); }

 private:
  void Run();

  std::string experiment_;
  const WorkerStanding* standing_;
  transport::MetricsReader reader_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::map<int32_t, std::vector<rollout::EpisodeMetrics>> pending_;  // by worker id
  size_t pending_total_ = 0;                                         // episodes in pending_
  std::atomic<int64_t> refused_{0};
  std::set<int32_t> warned_;  // workers whose refused episodes were logged (under mu_)
  std::map<std::string, transport::MetricsMessage> actor_metrics_;
  std::atomic<int64_t> malformed_{0};
  std::thread thread_;
};

}  // namespace srmt::learner
