// Private to common/transport: the zero-copy path of the trajectory topic (docs/transport.md
// #zero-copy-on-one-host). A chunk travels as TrajectoryBlocks through Fast DDS data-sharing:
// the actor encodes it straight into loaned shared-memory blocks; the learner's listener copies
// every block out as it arrives (no block waits unread for a writer that may go) into a queue
// that credits bound: each writer has at most its window of chunks the reader has not taken,
// and the reader says on a small topic what it has, so a writer reuses a shared-memory block
// only after the reader copied it (which 2.9.1's acknowledgements do not promise).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "common/transport/chunk_encoding.hpp"
#include "common/transport/dds_entities.hpp"
#include "common/transport/messages.hpp"
#include "common/transport/topics.hpp"
#include "srmt_idl/trajectoryPubSubTypes.h"

namespace srmt::transport {

class ChunkBlockWriter {
 public:
  ChunkBlockWriter(std::shared_ptr<ParticipantImpl> participant, const std::string& topic,
                   const std::string& profile);
  // Lingers (at most 2 s) until every matched reader copied out every chunk written: the
  // blocks live in this writer's pool, which goes with it.
  ~ChunkBlockWriter();

  // Writes `chunk` once every matched reader has room for it by its credits, waiting until
  // `deadline` or `stopped()`. Empty when written; otherwise why not (nothing, or part of the
  // chunk, which the reader then discards, was written). *waits counts credit waits.
  std::string Write(const TrajectoryMessage& chunk, std::chrono::steady_clock::time_point deadline,
                    const std::function<bool()>& stopped, int64_t* waits);
  const MatchedCount& matched() const { return blocks_.matched(); }
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout) {
    return blocks_.WaitForAcknowledgments(timeout);
  }
  // Chunks a reader may hold untaken, for chunks of `parts` blocks: what the pool allows.
  int64_t Window(int64_t parts) const;

 private:
  struct ReaderCredit {
    int64_t finished = -1, queued = 0;
    int64_t baseline = -1;  // the last chunk written before this reader's first credit
  };
  bool Allowed(int64_t chunk, int64_t window) const;  // under mutex_
  void OnCredits(eprosima::fastdds::dds::DataReader* r);

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<EndpointGuid, ReaderCredit> credits_;  // by block reader, as heard
  int64_t next_chunk_ = 0;
  int64_t max_parts_ = 1;
  DdsWriter<msg::TrajectoryBlockPubSubType> blocks_;
  EndpointGuid guid_;
  int64_t pool_ = 0, history_ = 0;
  // Last: destroyed first, so no credits callback outlives the state above.
  DdsReader<msg::TrajectoryCreditsPubSubType> credit_reader_;
};

class ChunkBlockReader {
 public:
  // `refuse(problem)` reports a chunk or block refused (on the listener thread).
  ChunkBlockReader(std::shared_ptr<ParticipantImpl> participant, const std::string& topic,
                   const std::string& profile, std::string experiment,
                   std::function<void()> on_delivery,
                   std::function<void(const std::string&)> refuse);
  ~ChunkBlockReader();

  // The next chunk in arrival order, waiting at most `timeout`.
  std::optional<TrajectoryMessage> Take(std::chrono::nanoseconds timeout);
  const MatchedCount& matched() const { return blocks_->listener().matched(); }
  // Deletes the block reader (fault injection: a reader gone deaf).
  void Detach();

 private:
  // What the reader holds of one writer (mutex_): the credits it reports.
  struct FromWriter {
    int64_t finished = -1, queued = 0;
    int64_t window = 1;  // as its blocks say
    int64_t untold = 0;  // chunks taken since the last credits sent
  };
  // The chunk of one writer being put together (assembly_mutex_: the listener thread's).
  struct Assembly {
    int64_t chunk = -1;
    uint32_t next_part = 0, num_parts = 0, window = 0;
    std::unique_ptr<ChunkDecoder> decoder;
  };
  void OnBlocks(eprosima::fastdds::dds::DataReader* r);
  // Under assembly_mutex_: one block from writer `from`, copied out without holding mutex_ (so
  // Take goes on meanwhile); intact() says, after the copy, whether the writer left it alone.
  void OnBlock(const EndpointGuid& from, const msg::TrajectoryBlock& b,
               const std::function<bool()>& intact);
  // Done with chunk `chunk` of `from` (whose blocks gave `window`; 0: unknown), one way or
  // another; `m` is queued when given.
  void Finish(const EndpointGuid& from, int64_t chunk, uint32_t window,
              std::optional<TrajectoryMessage> m = {});
  void CreditLoop();

  std::string experiment_;
  std::function<void()> on_delivery_;
  std::function<void(const std::string&)> refuse_;
  std::mutex assembly_mutex_;
  std::map<EndpointGuid, Assembly> assemblies_;
  std::mutex mutex_;
  std::condition_variable arrived_;  // queue_ grew
  std::condition_variable changed_;  // credits to send
  bool dirty_ = true, stop_ = false, detached_ = false;
  std::map<EndpointGuid, FromWriter> writers_;
  std::deque<std::pair<EndpointGuid, TrajectoryMessage>> queue_;
  EndpointGuid guid_{};
  DdsWriter<msg::TrajectoryCreditsPubSubType> credit_writer_;
  std::unique_ptr<DdsReader<msg::TrajectoryBlockPubSubType>> blocks_;
  std::thread credit_thread_;
};

}  // namespace srmt::transport
