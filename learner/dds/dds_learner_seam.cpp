// DdsChunkSource, DdsWeightsPublisher, DdsEpisodeReports.
#include "learner/dds/dds_learner_seam.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <utility>

#include "common/rollout/chunk_message.hpp"
#include "common/rollout/episode_message.hpp"

namespace srmt::learner {

using Clock = std::chrono::steady_clock;

void WorkerStanding::Record(int32_t worker, bool accepted) {
  std::lock_guard lock(mu_);
  const auto it = accepted_.find(worker);
  if (it != accepted_.end()) {
    it->second = accepted;
  } else if (accepted_.size() < kMaxWorkers) {  // beyond: a flood of made-up ids
    accepted_.emplace(worker, accepted);
  }
}

std::optional<bool> WorkerStanding::Accepted(int32_t worker) const {
  std::lock_guard lock(mu_);
  const auto it = accepted_.find(worker);
  if (it == accepted_.end()) return std::nullopt;
  return it->second;
}

DdsChunkSource::DdsChunkSource(transport::Participant& participant, ChunkExpectation expected,
                               const std::atomic<int64_t>* learner_version,
                               std::optional<transport::ParticipantConfig> heal_participant)
    : expected_(std::move(expected)),
      learner_version_(learner_version),
      heal_config_(std::move(heal_participant)),
      // No experiment filter: ValidateChunk counts strangers.
      reader_(std::make_unique<transport::TrajectoryReader>(participant)),
      t0_(Clock::now()) {
  spdlog::info("trajectory chunks: {} path", reader_->zero_copy() ? "zero-copy" : "CDR");
}

transport::TrajectoryReaderStats DdsChunkSource::reader_stats() const {
  std::lock_guard lock(reader_mu_);
  transport::TrajectoryReaderStats s = past_readers_;
  s += reader_->stats();
  return s;
}

int DdsChunkSource::matched_writers() const {
  std::lock_guard lock(reader_mu_);
  return reader_->matched_writers();
}

void DdsChunkSource::Heal() {
  std::lock_guard lock(reader_mu_);
  past_readers_ += reader_->stats();
  const int64_t n = heals_.load() + 1;
  // The old reader goes first, then its participant (if a heal made it), then the new ones.
  reader_.reset();
  heal_participant_.reset();
  transport::ParticipantConfig pc = *heal_config_;
  pc.name = fmt::format("{}-heal-{}", pc.name, n);
  heal_participant_ = std::make_unique<transport::Participant>(pc);
  reader_ = std::make_unique<transport::TrajectoryReader>(*heal_participant_);
  heals_.store(n);
}

void DdsChunkSource::Refuse(const transport::TrajectoryMessage& c, const ChunkVerdict& v) {
  std::lock_guard lock(mu_);
  ++stats_.rejected;
  ++stats_.rejected_by[size_t(v.fault)];
  const auto now = Clock::now();
  if (last_log_ != Clock::time_point{} && now - last_log_ < std::chrono::seconds(1)) {
    ++unlogged_;
    return;
  }
  spdlog::warn("rejected chunk (worker {} env {} sequence {}): {}: {} [{} rejected in all{}]",
               c.worker_id, c.env_id, c.sequence_number, ChunkFaultName(v.fault), v.detail,
               stats_.rejected,
               unlogged_ > 0 ? fmt::format(", {} not logged since the last line", unlogged_) : "");
  last_log_ = now;
  unlogged_ = 0;
}

std::optional<rollout::TrajectoryChunk> DdsChunkSource::Pop(std::chrono::milliseconds timeout) {
  if (deafen_after_ && !deafened_ && Clock::now() - t0_ >= *deafen_after_) {
    reader_->Deafen();
    deafened_ = true;
  }
  if (heal_requested_.exchange(false) && heal_config_) Heal();
  const auto deadline = Clock::now() + timeout;
  while (true) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    auto message = reader_->Take(std::max(left, std::chrono::milliseconds(0)));
    if (!message) return std::nullopt;
    const int64_t version = learner_version_->load();
    const ChunkVerdict verdict = ValidateChunk(*message, expected_, version);
    if (verdict.fault != ChunkFault::kExperiment)
      standing_.Record(message->worker_id, verdict.ok());
    if (!verdict.ok()) {
      Refuse(*message, verdict);
      if (Clock::now() >= deadline) return std::nullopt;
      continue;
    }
    {
      std::lock_guard lock(mu_);
      ++stats_.accepted;
      const int64_t lag = version - message->weights_version;
      stats_.lag_sum += lag;
      stats_.lag_max = std::max(stats_.lag_max, lag);
      WorkerTraffic& w = stats_.workers[message->worker_id];
      ++w.chunks;
      w.agent_steps += int64_t(message->rollout) * message->num_agents;
      w.last_chunk_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    }
    return rollout::FromMessage(std::move(*message));
  }
}

ChunkSourceStats DdsChunkSource::stats() const {
  std::lock_guard lock(mu_);
  return stats_;
}

DdsWeightsPublisher::DdsWeightsPublisher(transport::Participant& participant,
                                         std::string experiment, const model::ModelConfig& model)
    : writer_(participant) {
  message_.experiment = std::move(experiment);
  message_.model_config = model.ToJson();
}

void DdsWeightsPublisher::Publish(int64_t version, const std::vector<float>& params) {
  message_.version = version;
  message_.params.assign(params.begin(), params.end());
  // Before the write: an actor may answer with chunks of this version at once.
  version_.store(version);
  writer_.Publish(message_);
}

DdsEpisodeReports::DdsEpisodeReports(transport::Participant& participant, std::string experiment,
                                     const WorkerStanding* standing)
    : experiment_(std::move(experiment)),
      standing_(standing),
      reader_(participant),
      thread_([this] { Run(); }) {}

DdsEpisodeReports::~DdsEpisodeReports() {
  stop_.store(true);
  thread_.join();
}

void DdsEpisodeReports::Run() {
  constexpr size_t kMaxQueued = 1 << 20;  // a learner that never drains must not grow forever
  while (!stop_.load()) {
    auto m = reader_.Take(std::chrono::milliseconds(100));
    if (!m || m->from.experiment != experiment_ || m->from.role != "actor") continue;
    if (!m->values.empty() && m->values[0].first == "episodes") {
      auto episodes = rollout::EpisodesOf(*m);
      if (!episodes) {
        malformed_.fetch_add(1);
        continue;
      }
      std::lock_guard lock(mu_);
      // Bounded per worker and in all (a publisher can name any number of workers).
      const size_t n = episodes->episodes.size();
      auto it = pending_.find(episodes->worker_id);
      const size_t queued = it == pending_.end() ? 0 : it->second.size();
      const size_t bound = standing_ ? kMaxPendingPerWorker : kMaxQueued;
      if (queued + n > bound || pending_total_ + n > kMaxQueued) {
        refused_.fetch_add(int64_t(n));
        continue;
      }
      std::vector<rollout::EpisodeMetrics>& queue = pending_[episodes->worker_id];
      queue.insert(queue.end(), episodes->episodes.begin(), episodes->episodes.end());
      pending_total_ += n;
      continue;
    }
    std::lock_guard lock(mu_);
    actor_metrics_[transport::ProcessKey(m->from)] = std::move(*m);
  }
}

std::vector<rollout::EpisodeMetrics> DdsEpisodeReports::DrainEpisodes() {
  std::lock_guard lock(mu_);
  std::vector<rollout::EpisodeMetrics> out;
  for (auto it = pending_.begin(); it != pending_.end();) {
    const std::optional<bool> accepted =
        standing_ ? standing_->Accepted(it->first) : std::optional<bool>(true);
    if (!accepted) {  // no chunk of this worker yet: its episodes wait for the verdict
      ++it;
      continue;
    }
    pending_total_ -= it->second.size();
    if (*accepted) {
      out.insert(out.end(), it->second.begin(), it->second.end());
    } else {
      refused_.fetch_add(int64_t(it->second.size()));
      if (warned_.insert(it->first).second) {
        spdlog::warn(
            "episodes of worker {} are not counted in CSR/ISR: the learner refuses its chunks",
            it->first);
      }
    }
    it = pending_.erase(it);
  }
  return out;
}

std::map<std::string, transport::MetricsMessage> DdsEpisodeReports::actor_metrics() const {
  std::lock_guard lock(mu_);
  return actor_metrics_;
}

}  // namespace srmt::learner
