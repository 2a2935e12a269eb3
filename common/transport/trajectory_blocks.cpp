// The zero-copy trajectory path: block writer with credits, block reader with its credit thread.
#include "common/transport/trajectory_blocks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

namespace srmt::transport {

namespace {

using eprosima::fastrtps::types::ReturnCode_t;
using Block = msg::TrajectoryBlock;
constexpr uint64_t kBlockBytes = msg::TRAJECTORY_BLOCK_BYTES;
static_assert(sizeof(Block) == 2 * 8 + 6 * 4 + msg::TRAJECTORY_BLOCK_BYTES,
              "TrajectoryBlock must have no padding (its C++ layout is its CDR layout)");
// A reader holds at most this many untaken chunks of one writer, whatever the writer thinks.
constexpr int64_t kMaxQueuedPerWriter = 4096;

int64_t PartsOf(uint64_t bytes) {
  return static_cast<int64_t>(std::max<uint64_t>(1, (bytes + kBlockBytes - 1) / kBlockBytes));
}

// A block's header, read once: a writer may rewrite a block, so every check and use below goes
// by this copy.
struct BlockHeader {
  int64_t chunk;
  uint64_t chunk_bytes;
  uint32_t type_version, part, num_parts, part_bytes, window;
};

BlockHeader HeaderOf(const Block& b) {
  return {b.chunk(),     b.chunk_bytes(), b.type_version(), b.part(),
          b.num_parts(), b.part_bytes(),  b.window()};
}

std::string Problem(const BlockHeader& h) {
  if (h.type_version != msg::TRAJECTORY_BLOCK_TYPE_VERSION) {
    return fmt::format("trajectory block of chunk {}: block type version {}, expected {}", h.chunk,
                       h.type_version, msg::TRAJECTORY_BLOCK_TYPE_VERSION);
  }
  if (h.chunk_bytes > kMaxEncodedChunkBytes || h.chunk < 0 || h.window < 1 ||
      h.window > kMaxQueuedPerWriter ||
      h.num_parts != static_cast<uint64_t>(PartsOf(h.chunk_bytes)) || h.part >= h.num_parts ||
      h.part_bytes !=
          std::min<uint64_t>(kBlockBytes, h.chunk_bytes - uint64_t{h.part} * kBlockBytes)) {
    return fmt::format(
        "trajectory block of chunk {}: inconsistent (part {} of {}, {} bytes of a {}-byte chunk, "
        "window {})",
        h.chunk, h.part, h.num_parts, h.part_bytes, h.chunk_bytes, h.window);
  }
  return {};
}

}  // namespace

// ---------------------------------------------------------------------------------------------

ChunkBlockWriter::ChunkBlockWriter(std::shared_ptr<ParticipantImpl> participant,
                                   const std::string& topic, const std::string& profile)
    : blocks_(participant, topic + kBlockTopicSuffix, profile),
      guid_(blocks_.Guid()),
      pool_(blocks_.MaxSamples() + blocks_.ExtraSamples()),
      history_(blocks_.MaxSamples()),
      credit_reader_(participant, topic + kBlockTopicSuffix + kCreditsTopicSuffix,
                     kCreditsReaderProfile,
                     [this](eprosima::fastdds::dds::DataReader* r) { OnCredits(r); }) {}

ChunkBlockWriter::~ChunkBlockWriter() {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  std::unique_lock lock(mutex_);
  const auto all_copied = [&] {
    for (const EndpointGuid& r : blocks_.matched().Peers()) {
      const auto it = credits_.find(r);
      if (it != credits_.end() && it->second.finished < next_chunk_ - 1) return false;
    }
    return true;
  };
  while (next_chunk_ > 0 && !all_copied() && std::chrono::steady_clock::now() < deadline) {
    changed_.wait_for(lock, std::chrono::milliseconds(10));
  }
}

int64_t ChunkBlockWriter::Window(int64_t parts) const {
  // The pool rule: a block freed (acknowledged on arrival) is reused only after every other
  // free block, so pool - history - 1 blocks pass between; a window of W chunks needs W * parts
  // of them, and a second history's worth covers blocks another reader's credits let through.
  return (pool_ - 2 * history_ - 2) / std::max<int64_t>(1, parts);
}

bool ChunkBlockWriter::Allowed(int64_t chunk, int64_t window) const {
  const std::vector<EndpointGuid> readers = blocks_.matched().Peers();
  if (readers.empty()) return false;
  for (const EndpointGuid& r : readers) {
    const auto it = credits_.find(r);
    if (it == credits_.end()) return false;  // not heard from yet
    const ReaderCredit& c = it->second;
    const int64_t in_flight = chunk - 1 - std::max(c.finished, c.baseline);
    if (in_flight + c.queued >= window) return false;
  }
  return true;
}

void ChunkBlockWriter::OnCredits(eprosima::fastdds::dds::DataReader* r) {
  msg::TrajectoryCredits s;
  bool any = false;
  while (DdsReader<msg::TrajectoryCreditsPubSubType>::TakeNowFrom(r, s)) {
    if (s.type_version() != msg::TRAJECTORY_CREDITS_TYPE_VERSION) {
      blocks_.events().Report(EventKind::kSampleInvalid, blocks_.topic() + kCreditsTopicSuffix,
                              fmt::format("trajectory credits: type version {}, expected {}",
                                          s.type_version(), msg::TRAJECTORY_CREDITS_TYPE_VERSION));
      continue;
    }
    std::lock_guard lock(mutex_);
    for (const msg::TrajectoryCredit& c : s.credits()) {
      if (c.writer() != guid_) continue;
      auto [it, inserted] = credits_.try_emplace(s.reader());
      if (inserted) it->second.baseline = next_chunk_ - 1;
      it->second.finished = std::max(it->second.finished, c.finished());
      it->second.queued = std::max<int64_t>(0, c.queued());
      any = true;
    }
  }
  if (any) changed_.notify_all();
}

std::string ChunkBlockWriter::Write(const TrajectoryMessage& chunk,
                                    std::chrono::steady_clock::time_point deadline,
                                    const std::function<bool()>& stopped, int64_t* waits) {
  ChunkEncoder encoder(chunk);
  const uint64_t bytes = encoder.bytes();
  const int64_t parts = PartsOf(bytes);
  int64_t n = 0, window = 0;
  {
    std::unique_lock lock(mutex_);
    max_parts_ = std::max(max_parts_, parts);
    window = Window(max_parts_);
    if (window < 1) {
      return fmt::format(
          "profile's pool of {} shared-memory blocks (max_samples {} + extra_samples) holds no "
          "chunk of {} blocks: extra_samples must be at least {}",
          pool_, history_, parts, history_ + 2 + max_parts_);
    }
    bool waited = false;
    while (!Allowed(next_chunk_, window)) {
      if (!waited) ++*waits;
      waited = true;
      if (stopped()) return "stopped while waiting for the reader's credits";
      if (std::chrono::steady_clock::now() >= deadline) {
        return "no credit from the reader (it holds its window of chunks untaken, or has not "
               "spoken) within the push bound";
      }
      changed_.wait_for(lock, std::chrono::milliseconds(20));
      // Forget readers that went (their credits no longer count).
      const std::vector<EndpointGuid> readers = blocks_.matched().Peers();
      std::erase_if(credits_, [&](const auto& kv) {
        return std::find(readers.begin(), readers.end(), kv.first) == readers.end();
      });
    }
    n = next_chunk_++;
  }
  for (int64_t part = 0; part < parts; ++part) {
    ReturnCode_t rc;
    Block* b = nullptr;
    while ((b = blocks_.Loan(&rc)) == nullptr) {
      if (stopped() || std::chrono::steady_clock::now() >= deadline) {
        return fmt::format("no free shared-memory block for part {} of {} (code {})", part, parts,
                           rc());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const uint64_t part_bytes =
        std::min<uint64_t>(kBlockBytes, bytes - static_cast<uint64_t>(part) * kBlockBytes);
    b->chunk(n);
    b->chunk_bytes(bytes);
    b->type_version(msg::TRAJECTORY_BLOCK_TYPE_VERSION);
    b->part(static_cast<uint32_t>(part));
    b->num_parts(static_cast<uint32_t>(parts));
    b->part_bytes(static_cast<uint32_t>(part_bytes));
    b->window(static_cast<uint32_t>(window));
    b->reserved(0);
    encoder.Next(b->data().data(), part_bytes);  // the chunk's one copy on this side
    while ((rc = blocks_.Write(*b)) != ReturnCode_t::RETCODE_OK) {
      const bool full =
          rc == ReturnCode_t::RETCODE_TIMEOUT || rc == ReturnCode_t::RETCODE_OUT_OF_RESOURCES;
      if (!full || stopped() || std::chrono::steady_clock::now() >= deadline) {
        blocks_.Discard(b);
        return fmt::format("writing part {} of {} failed (code {})", part, parts, rc());
      }
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------

ChunkBlockReader::ChunkBlockReader(std::shared_ptr<ParticipantImpl> participant,
                                   const std::string& topic, const std::string& profile,
                                   std::string experiment, std::function<void()> on_delivery,
                                   std::function<void(const std::string&)> refuse)
    : experiment_(std::move(experiment)),
      on_delivery_(std::move(on_delivery)),
      refuse_(std::move(refuse)),
      credit_writer_(participant, topic + kBlockTopicSuffix + kCreditsTopicSuffix,
                     kCreditsWriterProfile) {
  blocks_ = std::make_unique<DdsReader<msg::TrajectoryBlockPubSubType>>(
      participant, topic + kBlockTopicSuffix, profile,
      [this](eprosima::fastdds::dds::DataReader* r) { OnBlocks(r); });
  guid_ = blocks_->Guid();
  credit_thread_ = std::thread([this] { CreditLoop(); });
}

ChunkBlockReader::~ChunkBlockReader() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  credit_thread_.join();
  blocks_.reset();  // no listener call after this
}

void ChunkBlockReader::Detach() {
  {
    std::lock_guard lock(mutex_);
    detached_ = true;
  }
  blocks_->Detach();
}

void ChunkBlockReader::Finish(const EndpointGuid& from, int64_t chunk, uint32_t window,
                              std::optional<TrajectoryMessage> m) {
  {
    std::lock_guard lock(mutex_);
    FromWriter& w = writers_[from];
    w.finished = std::max(w.finished, chunk);
    if (window > 0) w.window = window;
    // A chunk queued leaves the writer's outstanding count as it was (one less in flight, one
    // more queued): only a chunk dropped here changes it now.
    if (!m) dirty_ = true;
    if (m && w.queued >= kMaxQueuedPerWriter) {
      refuse_(
          fmt::format("chunk worker {} env {} sequence {}: its writer has {} chunks untaken "
                      "here (past its credits)",
                      m->worker_id, m->env_id, m->sequence_number, w.queued));
      m.reset();
    }
    if (m) {
      ++w.queued;
      queue_.emplace_back(from, std::move(*m));
    }
  }
  if (m) {
    arrived_.notify_all();
  } else {
    changed_.notify_all();
  }
}

void ChunkBlockReader::OnBlocks(eprosima::fastdds::dds::DataReader* r) {
  if (on_delivery_) on_delivery_();
  std::lock_guard lock(assembly_mutex_);
  while (DdsReader<msg::TrajectoryBlockPubSubType>::TakeAllLoanedFrom(
      r, [&](auto& samples, auto& infos, auto intact) {
        for (int i = 0; i < samples.length(); ++i) {
          if (!infos[i].valid_data) continue;
          OnBlock(GuidOf(infos[i].publication_handle), samples[i], [&] { return intact(i); });
        }
      })) {
  }
}

void ChunkBlockReader::OnBlock(const EndpointGuid& from, const msg::TrajectoryBlock& b,
                               const std::function<bool()>& intact) {
  const BlockHeader h = HeaderOf(b);
  Assembly& a = assemblies_[from];
  // Drops the chunk being assembled, with the reason it is refused.
  const auto give_up = [&](const std::string& why) {
    refuse_(why);
    a.decoder.reset();
    Finish(from, a.chunk, 0);
  };
  if (std::string problem = Problem(h); !problem.empty()) {
    if (a.decoder && a.chunk == h.chunk) return give_up(problem);  // that chunk is spoilt
    return refuse_(problem);
  }
  if (h.part == 0) {
    if (a.decoder) {
      give_up(fmt::format("trajectory chunk {}: parts {} to {} never came (the writer gave up)",
                          a.chunk, a.next_part, a.num_parts - 1));
    }
    a.chunk = h.chunk;
    a.next_part = 0;
    a.num_parts = h.num_parts;
    a.window = h.window;
    a.decoder = std::make_unique<ChunkDecoder>(h.chunk_bytes);
  } else if (!a.decoder || h.chunk != a.chunk || h.part != a.next_part) {
    refuse_(fmt::format("trajectory block part {} of chunk {} out of order", h.part, h.chunk));
    return;
  }
  // The chunk's one copy on this side, straight into the message's arrays; then ask whether the
  // writer reused the block meanwhile.
  const std::string problem = a.decoder->Feed(b.data().data(), h.part_bytes);
  if (!intact()) {
    return give_up(fmt::format(
        "trajectory chunk {}: a block was reused before it was copied (torn)", h.chunk));
  }
  if (!problem.empty()) return give_up(fmt::format("trajectory chunk {}: {}", h.chunk, problem));
  if (++a.next_part < a.num_parts) return;
  TrajectoryMessage m = a.decoder->Take();
  a.decoder.reset();
  if (m.type_version != msg::TRAJECTORY_TYPE_VERSION) {
    refuse_(fmt::format("chunk worker {} env {} sequence {}: type version {}, expected {}",
                        m.worker_id, m.env_id, m.sequence_number, m.type_version,
                        msg::TRAJECTORY_TYPE_VERSION));
    return Finish(from, h.chunk, a.window);
  }
  if (!experiment_.empty() && m.experiment != experiment_) {
    refuse_(fmt::format("chunk of experiment '{}', expected '{}'", m.experiment, experiment_));
    return Finish(from, h.chunk, a.window);
  }
  Finish(from, h.chunk, a.window, std::move(m));
}

std::optional<TrajectoryMessage> ChunkBlockReader::Take(std::chrono::nanoseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!arrived_.wait_for(lock, timeout, [&] { return !queue_.empty(); })) return std::nullopt;
  auto [from, m] = std::move(queue_.front());
  queue_.pop_front();
  bool report = false;
  if (auto it = writers_.find(from); it != writers_.end() && it->second.queued > 0) {
    FromWriter& w = it->second;
    --w.queued;
    // Credits every window / 2 chunks taken: the writer, at most that far behind the truth,
    // still has the other half of its window to write meanwhile.
    report = 2 * ++w.untold >= w.window;
  }
  if (report) dirty_ = true;
  lock.unlock();
  if (report) changed_.notify_all();
  return std::move(m);
}

void ChunkBlockReader::CreditLoop() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    // Now when something changed, else every 100 ms (a writer that matched since hears us).
    changed_.wait_for(lock, std::chrono::milliseconds(100), [&] { return stop_ || dirty_; });
    if (stop_) break;
    dirty_ = false;
    if (detached_) continue;
    msg::TrajectoryCredits s;
    s.type_version(msg::TRAJECTORY_CREDITS_TYPE_VERSION);
    s.reader(guid_);
    const std::vector<EndpointGuid> matched_writers = blocks_->listener().matched().Peers();
    for (const EndpointGuid& g : matched_writers) writers_.try_emplace(g);
    std::vector<EndpointGuid> gone;
    std::erase_if(writers_, [&](const auto& kv) {
      const bool erase = kv.second.queued == 0 &&
                         std::find(matched_writers.begin(), matched_writers.end(), kv.first) ==
                             matched_writers.end();
      if (erase) gone.push_back(kv.first);
      return erase;
    });
    for (auto& [g, w] : writers_) {
      w.untold = 0;
      msg::TrajectoryCredit c;
      c.writer(g);
      c.finished(w.finished);
      c.queued(w.queued);
      s.credits().push_back(c);
    }
    lock.unlock();
    if (!gone.empty()) {  // their unfinished chunks never will be
      std::lock_guard assembly_lock(assembly_mutex_);
      for (const EndpointGuid& g : gone) assemblies_.erase(g);
    }
    if (!s.credits().empty()) credit_writer_.Write(s);
    // Credits at most every 0.2 ms: a learner taking small chunks fast sends one message for
    // several writers' reports.
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    lock.lock();
  }
}

}  // namespace srmt::transport
