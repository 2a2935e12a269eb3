// Bounded chunk queue and weights snapshot for the in-process seam.
#include "common/rollout/in_process.hpp"

#include "common/util/check.hpp"

namespace srmt::rollout {

ChunkQueue::ChunkQueue(size_t capacity) : capacity_(capacity) {
  SRMT_CHECK_GE(capacity, size_t(1));
}

bool ChunkQueue::Push(TrajectoryChunk chunk) {
  std::unique_lock lock(mu_);
  if (!closed_ && chunks_.size() >= capacity_) {
    const auto t0 = std::chrono::steady_clock::now();
    not_full_.wait(lock, [&] { return closed_ || chunks_.size() < capacity_; });
    blocked_seconds_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (closed_) return false;
  chunks_.push_back(std::move(chunk));
  lock.unlock();
  not_empty_.notify_one();
  return true;
}

std::optional<TrajectoryChunk> ChunkQueue::Pop(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  if (!not_empty_.wait_for(lock, timeout, [&] { return closed_ || !chunks_.empty(); }))
    return std::nullopt;
  if (chunks_.empty()) return std::nullopt;
  TrajectoryChunk chunk = std::move(chunks_.front());
  chunks_.pop_front();
  lock.unlock();
  not_full_.notify_one();
  return chunk;
}

void ChunkQueue::Close() {
  {
    std::lock_guard lock(mu_);
    closed_ = true;
  }
  not_full_.notify_all();
  not_empty_.notify_all();
}

size_t ChunkQueue::size() const {
  std::lock_guard lock(mu_);
  return chunks_.size();
}

double ChunkQueue::blocked_seconds() const {
  std::lock_guard lock(mu_);
  return blocked_seconds_;
}

void InProcessWeights::Publish(std::shared_ptr<const WeightsSnapshot> snapshot) {
  SRMT_CHECK(snapshot != nullptr);
  {
    std::lock_guard lock(mu_);
    if (newest_) SRMT_CHECK_GT(snapshot->version, newest_->version);
    newest_ = std::move(snapshot);
  }
  cv_.notify_all();
}

void InProcessWeights::Publish(int64_t version, const std::vector<float>& params) {
  auto snapshot = std::make_shared<WeightsSnapshot>();
  snapshot->version = version;
  snapshot->params = params;
  Publish(std::move(snapshot));
}

std::shared_ptr<const WeightsSnapshot> InProcessWeights::Newest() const {
  std::lock_guard lock(mu_);
  return newest_;
}

std::shared_ptr<const WeightsSnapshot> InProcessWeights::WaitNewer(int64_t version,
                                                                   const std::atomic<bool>& stop) {
  std::unique_lock lock(mu_);
  // The timed wait re-reads `stop`, which its setter need not signal through this lock.
  while (!stop.load() && (!newest_ || newest_->version <= version))
    cv_.wait_for(lock, std::chrono::milliseconds(50));
  return newest_;
}

void InProcessWeights::NotifyAll() { cv_.notify_all(); }

}  // namespace srmt::rollout
