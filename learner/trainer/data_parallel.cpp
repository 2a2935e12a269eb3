// The data-parallel protocol's messages and the in-process group.

#include "learner/trainer/data_parallel.hpp"

#include <fmt/format.h>

#include <barrier>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "common/config/loader.hpp"
#include "learner/trainer/ppo_learner.hpp"
#include "learner/trainer/training_checkpoint.hpp"

namespace srmt::learner {
namespace {

// Plain bytes, native order: every rank runs the same binary on the same kind of machine.
class Writer {
 public:
  explicit Writer(ParallelCommand c) { bytes_.push_back(uint8_t(c)); }
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void PutVector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put(uint64_t(v.size()));
    const auto* p = reinterpret_cast<const uint8_t*>(v.data());
    bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
  }
  void PutString(const std::string& s) {
    Put(uint64_t(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  std::vector<uint8_t> Take() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
};

class Reader {
 public:
  Reader(const std::vector<uint8_t>& bytes, ParallelCommand expected) : bytes_(bytes) {
    if (CommandOf(bytes) != expected) {
      throw std::invalid_argument(fmt::format("data-parallel message: command {}, expected {}",
                                              int(bytes[0]), int(expected)));
    }
    pos_ = 1;
  }
  template <typename T>
  T Get() {
    T v;
    Need(sizeof(T));
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> GetVector() {
    const uint64_t n = Get<uint64_t>();
    if (n > (bytes_.size() - pos_) / sizeof(T)) Need(bytes_.size() + 1);
    std::vector<T> v(static_cast<size_t>(n));
    std::memcpy(v.data(), bytes_.data() + pos_, size_t(n) * sizeof(T));
    pos_ += size_t(n) * sizeof(T);
    return v;
  }
  std::string GetString() {
    const auto chars = GetVector<char>();
    return std::string(chars.begin(), chars.end());
  }
  void End() const {
    if (pos_ != bytes_.size()) {
      throw std::invalid_argument(
          fmt::format("data-parallel message: {} bytes left over", bytes_.size() - pos_));
    }
  }

 private:
  void Need(size_t n) const {
    if (n > bytes_.size() - pos_) {
      throw std::invalid_argument(fmt::format(
          "data-parallel message cut short: {} bytes needed at {} of {}", n, pos_, bytes_.size()));
    }
  }
  const std::vector<uint8_t>& bytes_;
  size_t pos_ = 0;
};

}  // namespace

ParallelCommand CommandOf(const std::vector<uint8_t>& message) {
  if (message.empty()) throw std::invalid_argument("data-parallel message: empty");
  const uint8_t c = message[0];
  if (c < uint8_t(ParallelCommand::kState) || c > uint8_t(ParallelCommand::kStop))
    throw std::invalid_argument(fmt::format("data-parallel message: unknown command {}", c));
  return ParallelCommand(c);
}

SharedRun ShareRun(DataParallel& parallel, const SharedRun& run) {
  std::vector<uint8_t> bytes;
  if (parallel.rank() == 0) {
    Writer w(ParallelCommand::kState);  // (the command byte is not read here)
    w.PutString(config::ToYaml(run.config));
    w.Put(int32_t(run.threads));
    w.Put(int32_t(run.rank_workers));
    bytes = w.Take();
  }
  parallel.Broadcast(bytes);
  if (parallel.rank() == 0) return run;
  Reader r(bytes, ParallelCommand::kState);
  SharedRun shared;
  shared.config = config::LoadConfigString(r.GetString());
  shared.threads = r.Get<int32_t>();
  shared.rank_workers = r.Get<int32_t>();
  r.End();
  return shared;
}

std::vector<uint8_t> EncodeState(const PpoLearnerState& s) {
  Writer w(ParallelCommand::kState);
  w.PutVector(s.params);
  w.PutString(EncodeLearnerState(s));  // the rest as a checkpoint holds it
  return w.Take();
}

PpoLearnerState DecodeState(const std::vector<uint8_t>& message) {
  Reader r(message, ParallelCommand::kState);
  std::vector<float> params = r.GetVector<float>();
  const std::string rest = r.GetString();
  r.End();
  PpoLearnerState s = DecodeLearnerState(rest, "data-parallel state message");
  s.params = std::move(params);
  return s;
}

std::vector<uint8_t> EncodeChunks(const std::vector<rollout::TrajectoryChunk>& chunks) {
  Writer w(ParallelCommand::kChunks);
  w.Put(uint64_t(chunks.size()));
  for (const auto& c : chunks) {
    w.Put(c.worker_id);
    w.Put(c.env_index);
    w.Put(c.sequence);
    w.Put(c.weights_version);
    w.Put(c.shape);
    rollout::ForEachArray(c, [&](const rollout::ChunkArray&, const auto& v) { w.PutVector(v); });
  }
  return w.Take();
}

std::vector<rollout::TrajectoryChunk> DecodeChunks(const std::vector<uint8_t>& message) {
  Reader r(message, ParallelCommand::kChunks);
  const uint64_t n = r.Get<uint64_t>();
  if (n > message.size()) throw std::invalid_argument("data-parallel message: chunk count");
  std::vector<rollout::TrajectoryChunk> chunks(static_cast<size_t>(n));
  for (auto& c : chunks) {
    c.worker_id = r.Get<int32_t>();
    c.env_index = r.Get<int32_t>();
    c.sequence = r.Get<int64_t>();
    c.weights_version = r.Get<int64_t>();
    c.shape = r.Get<rollout::ChunkShape>();
    rollout::ForEachArray(c, [&](const rollout::ChunkArray&, auto& v) {
      v = r.GetVector<typename std::decay_t<decltype(v)>::value_type>();
    });
    c.CheckSizes();
  }
  r.End();
  return chunks;
}

uint64_t BitsDigest(const std::vector<float>& values) {
  uint64_t h = 1469598103934665603ull;
  const size_t bytes = values.size() * sizeof(float);
  const auto* p = reinterpret_cast<const uint8_t*>(values.data());
  size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t word;
    std::memcpy(&word, p + i, 8);
    h = (h ^ word) * 1099511628211ull;
  }
  for (; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

namespace {

// The ranks' common state: one slot per rank and a barrier.
struct Group {
  explicit Group(int n) : slots(size_t(n)), sums(), barrier(n) {}
  std::vector<std::vector<uint8_t>> slots;
  std::vector<std::vector<float>> sums;  // OrderedSum's running sums, one per buffer
  std::barrier<> barrier;
};

class InProcessRank : public DataParallel {
 public:
  InProcessRank(std::shared_ptr<Group> g, int rank) : g_(std::move(g)), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return int(g_->slots.size()); }

  void Broadcast(std::vector<uint8_t>& bytes) override {
    if (rank_ == 0) g_->slots[0] = bytes;
    g_->barrier.arrive_and_wait();
    if (rank_ != 0) bytes = g_->slots[0];
    g_->barrier.arrive_and_wait();
  }

  std::vector<std::vector<uint8_t>> AllGather(const std::vector<uint8_t>& bytes) override {
    g_->slots[size_t(rank_)] = bytes;
    g_->barrier.arrive_and_wait();
    std::vector<std::vector<uint8_t>> all = g_->slots;
    g_->barrier.arrive_and_wait();
    return all;
  }

  void OrderedSum(const Buffers& sums, const std::function<void(bool)>& add_own) override {
    for (int turn = 0; turn < size(); ++turn) {
      if (turn == rank_) {
        if (rank_ > 0) {
          for (size_t b = 0; b < sums.size(); ++b)
            std::copy(g_->sums[b].begin(), g_->sums[b].end(), sums[b].first);
        }
        add_own(rank_ > 0);
        g_->sums.resize(sums.size());
        for (size_t b = 0; b < sums.size(); ++b)
          g_->sums[b].assign(sums[b].first, sums[b].first + sums[b].second);
      }
      g_->barrier.arrive_and_wait();
    }
    for (size_t b = 0; b < sums.size(); ++b)
      std::copy(g_->sums[b].begin(), g_->sums[b].end(), sums[b].first);
    g_->barrier.arrive_and_wait();
  }

 private:
  std::shared_ptr<Group> g_;
  int rank_;
};

}  // namespace

std::vector<std::unique_ptr<DataParallel>> InProcessGroup(int ranks) {
  if (ranks < 1) throw std::invalid_argument("InProcessGroup: at least one rank");
  auto g = std::make_shared<Group>(ranks);
  std::vector<std::unique_ptr<DataParallel>> out;
  for (int r = 0; r < ranks; ++r) out.push_back(std::make_unique<InProcessRank>(g, r));
  return out;
}

}  // namespace srmt::learner
