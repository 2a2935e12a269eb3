// Weights writer and reader over srmt::msg::Weights.
#include "common/transport/weights_channel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "common/checkpoint/crc32c.hpp"
#include "common/transport/dds_entities.hpp"
#include "common/transport/idl_conversions.hpp"
#include "srmt_idl/weightsPubSubTypes.h"

namespace srmt::transport {

namespace {

uint32_t ParamsChecksum(const std::vector<float>& params) {
  return checkpoint::Crc32c(params.data(), params.size() * sizeof(float));
}

using Block = msg::WeightsBlock;
using BlockWriter = DdsWriter<msg::WeightsBlockPubSubType>;
using BlockReader = DdsReader<msg::WeightsBlockPubSubType>;
constexpr uint64_t kBlockFloats = msg::WEIGHTS_BLOCK_FLOATS;
static_assert(sizeof(Block) == 3 * 8 + 6 * 4 + 2 * 128 + msg::WEIGHTS_BLOCK_TEXT +
                                   msg::WEIGHTS_BLOCK_FLOATS * sizeof(float),
              "WeightsBlock must have no padding (its C++ layout is its CDR layout)");

constexpr size_t kExperimentBytes = 128;  // WeightsBlock::experiment
static_assert(sizeof(std::declval<Block&>().experiment()) == kExperimentBytes);

uint64_t PartsOf(uint64_t floats) {
  return std::max<uint64_t>(1, (floats + kBlockFloats - 1) / kBlockFloats);
}

std::string ExperimentProblem(int64_t version, const std::string& got,
                              const std::string& expected) {
  return fmt::format("weights version {} of experiment '{}', expected '{}'", version, got,
                     expected);
}

std::string CrcProblem(int64_t version, uint32_t crc, uint32_t header) {
  return fmt::format("weights version {}: CRC-32C {:08x}, header says {:08x}", version, crc,
                     header);
}

// The text of a NUL-padded char array; nullopt when no NUL ends it inside the array.
template <size_t N>
std::optional<std::string> PaddedText(const std::array<char, N>& a) {
  const auto end = std::find(a.begin(), a.end(), '\0');
  if (end == a.end()) return std::nullopt;
  return std::string(a.begin(), end);
}

}  // namespace

struct WeightsWriter::Impl {
  std::unique_ptr<DdsWriter<msg::WeightsPubSubType>> writer;  // CDR path
  std::unique_ptr<BlockWriter> blocks;                        // zero-copy path
  std::string block_profile;
  std::string publisher;    // this process, "host:pid"
  int64_t block_depth = 0;  // the block writer's KEEP_LAST depth: parts one version may have
  std::mutex mutex;         // one Publish at a time
  msg::Weights sample;      // reused: its params buffer keeps its capacity between publishes

  bool keep_publish_time = false;

  Impl(Participant& p, const WeightsWriterOptions& o) : keep_publish_time(o.keep_publish_time) {
    block_profile = o.profile + kZeroCopySuffix;
    if (p.impl()->HasWriterProfile(block_profile)) {
      blocks = std::make_unique<BlockWriter>(p.impl(), o.topic + kBlockTopicSuffix, block_profile);
      block_depth = blocks->HistoryDepth();
      publisher = ProcessKey(ThisProcess("", "")).substr(0, kExperimentBytes - 1);
    } else {
      writer = std::make_unique<DdsWriter<msg::WeightsPubSubType>>(p.impl(), o.topic, o.profile);
    }
  }

  uint32_t PublishCdr(const WeightsMessage& weights) {
    msg::Weights& s = sample;
    s.type_version(msg::WEIGHTS_TYPE_VERSION);
    s.experiment(weights.experiment);
    s.version(weights.version);
    s.model_config(weights.model_config);
    s.params().assign(weights.params.begin(), weights.params.end());
    s.checksum(ParamsChecksum(s.params()));
    s.publish_time_ns(keep_publish_time ? weights.publish_time_ns : NowNs());
    const auto rc = writer->Write(s);
    if (rc != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(
          fmt::format("dds: writing weights version {} failed (code {})", weights.version, rc()));
    }
    return s.checksum();
  }

  // Every part is a loaned pool sample filled in place: the params' bytes are copied once,
  // into the shared memory the readers read.
  uint32_t PublishBlocks(const WeightsMessage& weights) {
    const uint64_t n = weights.params.size();
    const uint64_t parts = PartsOf(n);
    if (static_cast<int64_t>(parts) > block_depth) {
      throw std::runtime_error(fmt::format(
          "dds: weights of {} floats take {} blocks of {}, but profile {} keeps {} (raise its "
          "historyQos depth, or use a profiles file without {})",
          n, parts, kBlockFloats, block_profile, block_depth, block_profile));
    }
    if (weights.experiment.size() >= kExperimentBytes) {
      throw std::runtime_error(fmt::format(
          "dds: experiment name of {} bytes is too long for the zero-copy weights (at most 127)",
          weights.experiment.size()));
    }
    if (weights.model_config.size() > msg::WEIGHTS_BLOCK_TEXT) {
      throw std::runtime_error(fmt::format(
          "dds: model config of {} bytes is too long for the zero-copy weights (at most {})",
          weights.model_config.size(), msg::WEIGHTS_BLOCK_TEXT));
    }
    const uint32_t crc = ParamsChecksum(weights.params);
    const int64_t now = NowNs();
    // Only this version's blocks stay in the history: a reader that joins now gets them (all,
    // or the first ones and the rest as they are written), never an older version first.
    // Readers keep the blocks they were already given.
    blocks->ClearHistory();
    for (uint64_t part = 0; part < parts; ++part) {
      ReturnCode_t rc;
      Block* b = blocks->Loan(&rc);
      if (b == nullptr) {
        throw std::runtime_error(
            fmt::format("dds: no free shared-memory block for weights version {} part {} (code {})",
                        weights.version, part, rc()));
      }
      const uint64_t first = part * kBlockFloats;
      const uint64_t count = std::min(kBlockFloats, n - std::min(n, first));
      b->version(weights.version);
      b->publish_time_ns(now);
      b->total_floats(n);
      b->type_version(msg::WEIGHTS_BLOCK_TYPE_VERSION);
      b->checksum(crc);
      b->part(static_cast<uint32_t>(part));
      b->num_parts(static_cast<uint32_t>(parts));
      b->part_floats(static_cast<uint32_t>(count));
      b->config_bytes(static_cast<uint32_t>(weights.model_config.size()));
      b->experiment().fill('\0');
      std::memcpy(b->experiment().data(), weights.experiment.data(), weights.experiment.size());
      b->publisher().fill('\0');
      std::memcpy(b->publisher().data(), publisher.data(), publisher.size());
      std::memcpy(b->model_config().data(), weights.model_config.data(),
                  weights.model_config.size());
      if (count > 0) std::memcpy(b->data().data(), weights.params.data() + first, count * 4);
      rc = blocks->Write(*b);
      if (rc != ReturnCode_t::RETCODE_OK) {
        blocks->Discard(b);
        throw std::runtime_error(
            fmt::format("dds: writing weights version {} part {} failed (code {})", weights.version,
                        part, rc()));
      }
    }
    return crc;
  }
};

WeightsWriter::WeightsWriter(Participant& participant, WeightsWriterOptions options)
    : impl_(std::make_unique<Impl>(participant, options)) {}

WeightsWriter::~WeightsWriter() {
  // Zero-copy path: readers read the blocks in this writer's shared-memory pool, which goes
  // when the writer does, and Fast DDS 2.9.1 counts a block acknowledged when it reaches a
  // reader's history, before the reader took it. So linger: every reader acknowledged, then
  // a moment for their listeners (which take at once) to copy the blocks out.
  if (impl_ != nullptr && impl_->blocks != nullptr) {
    impl_->blocks->WaitForAcknowledgments(std::chrono::seconds(2));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

uint32_t WeightsWriter::Publish(const WeightsMessage& weights) {
  std::lock_guard lock(impl_->mutex);
  return impl_->blocks ? impl_->PublishBlocks(weights) : impl_->PublishCdr(weights);
}

bool WeightsWriter::zero_copy() const { return impl_->blocks != nullptr; }

int WeightsWriter::matched_readers() const {
  return impl_->blocks ? impl_->blocks->matched().Get() : impl_->writer->matched().Get();
}

bool WeightsWriter::WaitForReaders(int n, std::chrono::milliseconds timeout) const {
  return impl_->blocks ? impl_->blocks->matched().WaitAtLeast(n, timeout)
                       : impl_->writer->matched().WaitAtLeast(n, timeout);
}

bool WeightsWriter::WaitForAcknowledgments(std::chrono::milliseconds timeout) {
  return impl_->blocks ? impl_->blocks->WaitForAcknowledgments(timeout)
                       : impl_->writer->WaitForAcknowledgments(timeout);
}

struct WeightsReader::Impl {
  WeightsReaderOptions options;
  TransportEvents& events;
  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  std::shared_ptr<WeightsMessage> newest;  // handed out as const
  // The params buffer of a retired snapshot nobody held any more: the next sample is
  // deserialised into it, so a steady stream of versions allocates (and page-faults) nothing.
  std::vector<float> spare;
  int64_t accepted = 0;
  int64_t refused = 0;
  // Zero-copy path: the version being put together from its blocks (listener thread only;
  // assembly_mutex guards it all the same).
  std::mutex assembly_mutex;
  struct Assembly {
    int64_t version = -1;
    uint32_t checksum = 0;
    int64_t publish_time_ns = 0;
    std::string experiment, model_config;
    std::vector<bool> have;  // per part: arrived
    uint32_t received = 0;
    std::vector<float> params;  // all N floats of the version
  } assembly;
  // Last: destroyed first, so no listener callback outlives the state above.
  std::unique_ptr<DdsReader<msg::WeightsPubSubType>> reader;
  std::unique_ptr<BlockReader> blocks;

  Impl(Participant& p, WeightsReaderOptions o) : options(std::move(o)), events(p.events()) {
    const std::string block_profile = options.profile + kZeroCopySuffix;
    if (p.impl()->HasReaderProfile(block_profile)) {
      blocks = std::make_unique<BlockReader>(
          p.impl(), options.topic + kBlockTopicSuffix, block_profile,
          [this](eprosima::fastdds::dds::DataReader* r) { OnBlocks(r); });
    } else {
      reader = std::make_unique<DdsReader<msg::WeightsPubSubType>>(
          p.impl(), options.topic, options.profile,
          [this](eprosima::fastdds::dds::DataReader* r) { OnData(r); });
    }
  }

  // Takes what arrived before the listener could (CDR path). Not on the zero-copy path:
  // there the listener thread is the only taker, as it must be: Fast DDS calls it holding the
  // reader's lock and it takes assembly_mutex, so a second taker holding assembly_mutex while
  // it takes (or returns a loan) would deadlock with it (seen: a reader made anew hung).
  void Poll() {
    if (!blocks) OnData(reader->raw());
  }

  void Refuse(const std::string& problem) {
    {
      std::lock_guard lock(mutex);
      ++refused;
    }
    events.Report(EventKind::kSampleInvalid, options.topic, problem);
  }

  // Makes `w` the newest unless a newer one is there already.
  void Offer(std::shared_ptr<WeightsMessage> w) {
    const int64_t arrival_ns = NowNs();
    const int64_t version = w->version, published_ns = w->publish_time_ns;
    {
      std::lock_guard lock(mutex);
      if (newest != nullptr && w->version <= newest->version) {
        if (spare.capacity() == 0) spare = std::move(w->params);
        return;
      }
      std::shared_ptr<WeightsMessage> old = std::move(newest);
      newest = std::move(w);
      ++accepted;
      // Only this reader hands out references, under this mutex: a count of 1 means no
      // caller still holds the old snapshot.
      if (old != nullptr && old.use_count() == 1 && spare.capacity() == 0) {
        spare = std::move(old->params);
      }
    }
    if (options.on_newest) options.on_newest(version, published_ns, arrival_ns);
    changed.notify_all();
  }

  std::vector<float> TakeSpare() {
    std::lock_guard lock(mutex);
    std::vector<float> b = std::move(spare);
    spare = {};
    return b;
  }

  // Listener thread: takes every available sample, keeps the newest that passes the checks.
  void OnData(eprosima::fastdds::dds::DataReader* r) {
    while (true) {
      msg::Weights s;
      s.params(TakeSpare());
      if (!DdsReader<msg::WeightsPubSubType>::TakeNowFrom(r, s)) {
        Recycle(std::move(s.params()));
        return;
      }
      std::string problem = Check(s);
      if (!problem.empty()) {
        Recycle(std::move(s.params()));
        Refuse(problem);
        continue;
      }
      auto w = std::make_shared<WeightsMessage>();
      w->type_version = s.type_version();
      w->experiment = std::move(s.experiment());
      w->version = s.version();
      w->publish_time_ns = s.publish_time_ns();
      w->checksum = s.checksum();
      w->model_config = std::move(s.model_config());
      w->params = std::move(s.params());
      Offer(std::move(w));
    }
  }

  // Listener thread, zero-copy path: each block is read where the writer wrote it and copied
  // once, into its place in the version being assembled; a version complete and matching its
  // checksum becomes the newest. Of what is there at once, only the newest version is
  // assembled.
  void OnBlocks(eprosima::fastdds::dds::DataReader* r) {
    std::lock_guard lock(assembly_mutex);
    std::vector<std::optional<BlockHeader>> headers;  // per sample, read once; none: no data
    while (BlockReader::TakeAllLoanedFrom(r, [&](auto& samples, auto& infos, auto intact) {
      // The newest version there among sound blocks of the publisher this reader takes (a dead
      // learner's blocks may carry higher versions than its restarted successor's, and a
      // malformed block's version counts for nothing).
      int64_t newest_there = std::numeric_limits<int64_t>::min();
      headers.clear();
      for (int i = 0; i < samples.length(); ++i) {
        headers.push_back(infos[i].valid_data ? std::optional(HeaderOf(samples[i])) : std::nullopt);
        if (headers.back() && Wanted(*headers.back())) {
          newest_there = std::max(newest_there, headers.back()->version);
        }
      }
      for (int i = 0; i < samples.length(); ++i) {
        if (!headers[i]) continue;
        // Copy first, then ask whether the writer reused the block meanwhile (a reader far
        // behind); a torn block spoils its version, which a newer one replaces.
        std::shared_ptr<WeightsMessage> done = OnBlock(*headers[i], samples[i], newest_there);
        if (!intact(i)) {
          StartOver();
          continue;
        }
        if (done) Offer(std::move(done));
      }
    })) {
    }
  }

  // Drops the version being assembled, keeping its buffer for the next.
  void StartOver() {
    std::vector<float> buffer = std::move(assembly.params);
    assembly = Assembly{};
    assembly.params = std::move(buffer);
  }

  // The header of a block, read once: the writer may overwrite a block a reader is slow to
  // read, so every check and use below goes by this copy.
  struct BlockHeader {
    int64_t version, publish_time_ns;
    uint64_t total_floats;
    uint32_t type_version, checksum, part, num_parts, part_floats, config_bytes;
    std::optional<std::string> experiment, publisher;
  };
  static BlockHeader HeaderOf(const Block& b) {
    return {b.version(),
            b.publish_time_ns(),
            b.total_floats(),
            b.type_version(),
            b.checksum(),
            b.part(),
            b.num_parts(),
            b.part_floats(),
            b.config_bytes(),
            PaddedText(b.experiment()),
            PaddedText(b.publisher())};
  }

  // What is wrong with a block in itself (empty: nothing): its layout version, its names, a
  // header that does not add up.
  std::string Problem(const BlockHeader& h) const {
    if (h.type_version != msg::WEIGHTS_BLOCK_TYPE_VERSION) {
      return fmt::format("weights version {}: block type version {}, expected {}", h.version,
                         h.type_version, msg::WEIGHTS_BLOCK_TYPE_VERSION);
    }
    if (!h.experiment || !h.publisher) {
      return fmt::format("weights version {}: experiment or publisher name not terminated",
                         h.version);
    }
    if (!options.experiment.empty() && *h.experiment != options.experiment) {
      return ExperimentProblem(h.version, *h.experiment, options.experiment);
    }
    const uint64_t n = h.total_floats;
    const uint64_t first = static_cast<uint64_t>(h.part) * kBlockFloats;
    if (n > (uint64_t{1} << 36) || h.num_parts != PartsOf(n) || h.part >= h.num_parts ||
        h.part_floats != std::min(kBlockFloats, n - std::min(n, first)) ||
        h.config_bytes > msg::WEIGHTS_BLOCK_TEXT) {
      return fmt::format(
          "weights version {}: inconsistent block (part {} of {}, {} of {} floats, config {} "
          "bytes)",
          h.version, h.part, h.num_parts, h.part_floats, n, h.config_bytes);
    }
    return {};
  }

  // A sound block of the publisher this reader takes (any, when it names none).
  bool Wanted(const BlockHeader& h) const {
    return Problem(h).empty() && (options.publisher.empty() || h.publisher == options.publisher);
  }

  // Checks block `b` (header `h`) and adds it to the assembly unless its version is older
  // than `skip_below` (a newer one is there too); the version's message when it completed it,
  // else nullptr.
  std::shared_ptr<WeightsMessage> OnBlock(const BlockHeader& h, const Block& b,
                                          int64_t skip_below) {
    if (std::string problem = Problem(h); !problem.empty()) {
      Refuse(problem);
      return nullptr;
    }
    if (!options.publisher.empty() && h.publisher != options.publisher) {
      return nullptr;  // another (an earlier, dead) learner's: not an error
    }
    const uint64_t n = h.total_floats;
    const uint64_t first = static_cast<uint64_t>(h.part) * kBlockFloats;
    if (h.version < skip_below) return nullptr;
    {
      std::lock_guard lock(mutex);
      if (newest != nullptr && h.version <= newest->version) return nullptr;  // old news
    }
    Assembly& a = assembly;
    if (h.version < a.version) return nullptr;  // a part of a version given up
    if (a.have.empty() || h.version != a.version || n != a.params.size() ||
        h.checksum != a.checksum) {
      // A new version (the one before it, if incomplete, never will be: the writer moved on).
      std::vector<float> buffer = a.params.capacity() >= n ? std::move(a.params) : TakeSpare();
      a = Assembly{};
      a.params = std::move(buffer);
      a.params.resize(n);
      a.version = h.version;
      a.checksum = h.checksum;
      a.publish_time_ns = h.publish_time_ns;
      a.experiment = *h.experiment;
      a.model_config.assign(b.model_config().data(), h.config_bytes);
      a.have.assign(h.num_parts, false);
    }
    if (a.have[h.part]) return nullptr;
    a.have[h.part] = true;
    ++a.received;
    if (h.part_floats > 0) {
      std::memcpy(a.params.data() + first, b.data().data(), h.part_floats * sizeof(float));
    }
    if (a.received < a.have.size()) return nullptr;
    const uint32_t crc = ParamsChecksum(a.params);
    if (crc != a.checksum) {
      Refuse(CrcProblem(h.version, crc, a.checksum));
      StartOver();
      return nullptr;
    }
    auto w = std::make_shared<WeightsMessage>();
    w->type_version = msg::WEIGHTS_TYPE_VERSION;
    w->experiment = std::move(a.experiment);
    w->version = h.version;
    w->publish_time_ns = a.publish_time_ns;
    w->checksum = crc;
    w->model_config = std::move(a.model_config);
    w->params = std::move(a.params);
    a = Assembly{};  // later parts of this version are old news (above)
    return w;
  }

  void Recycle(std::vector<float> buffer) {
    std::lock_guard lock(mutex);
    if (spare.capacity() == 0) spare = std::move(buffer);
  }

  std::string Check(const msg::Weights& s) const {
    if (s.type_version() != msg::WEIGHTS_TYPE_VERSION) {
      return fmt::format("weights version {}: type version {}, expected {}", s.version(),
                         s.type_version(), msg::WEIGHTS_TYPE_VERSION);
    }
    if (!options.experiment.empty() && s.experiment() != options.experiment) {
      return ExperimentProblem(s.version(), s.experiment(), options.experiment);
    }
    const uint32_t crc = ParamsChecksum(s.params());
    if (crc != s.checksum()) return CrcProblem(s.version(), crc, s.checksum());
    return {};
  }
};

WeightsReader::WeightsReader(Participant& participant, WeightsReaderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {
  impl_->Poll();  // samples that arrived before the callback could take them
}

WeightsReader::~WeightsReader() = default;

std::shared_ptr<const WeightsMessage> WeightsReader::Newest() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->newest;
}

std::shared_ptr<const WeightsMessage> WeightsReader::WaitNewer(
    int64_t version, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  impl_->changed.wait_for(
      lock, timeout, [&] { return impl_->newest != nullptr && impl_->newest->version > version; });
  return impl_->newest;
}

int WeightsReader::matched_writers() const {
  return impl_->blocks ? impl_->blocks->listener().matched().Get()
                       : impl_->reader->listener().matched().Get();
}

bool WeightsReader::zero_copy() const { return impl_->blocks != nullptr; }

int64_t WeightsReader::accepted() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->accepted;
}

int64_t WeightsReader::refused() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->refused;
}

}  // namespace srmt::transport
