// Encoding and decoding of trajectory chunks for the zero-copy path.
#include "common/transport/chunk_encoding.hpp"

#include <fmt/format.h>

#include <array>
#include <cstring>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace srmt::transport {

// No padding: 8-byte fields first, then an even number of 4-byte ones, then the counts.
struct EncodedChunkHeader {
  uint64_t magic;
  uint64_t total_bytes;
  int64_t sequence_number, weights_version, publish_time_ns;
  uint32_t type_version;
  int32_t worker_id, env_id, rollout, num_agents, hidden_size, history_len, shared_memory_size,
      num_actions;
  uint32_t experiment_bytes, obs_dims, reserved;
  // Elements of obs_shape, then of the twelve arrays in TrajectoryMessage's order.
  std::array<uint64_t, 13> counts;
};
static_assert(sizeof(EncodedChunkHeader) == 5 * 8 + 12 * 4 + 13 * 8);

namespace {

constexpr uint64_t kMagic = 0x314b4843544d5253;  // "SRMTCHK1"
constexpr uint64_t kMaxExperimentBytes = 4096;
constexpr uint64_t kMaxObsDims = 16;
constexpr std::array<uint8_t, 8> kZeros{};

uint64_t Padded(uint64_t n) { return (n + 7) / 8 * 8; }

// Appends `bytes` (whole elements) to the vector or string at `target`. Inserting at the end
// of a reserved vector copies without the zeroing pass a resize would make.
template <class C>
void Append(void* target, const uint8_t* src, uint64_t bytes) {
  auto& c = *static_cast<C*>(target);
  using T = typename C::value_type;
  const T* first = reinterpret_cast<const T*>(src);
  c.insert(c.end(), first, first + bytes / sizeof(T));
}

// memcpy with streaming (non-temporal) stores where the CPU has them: the destination is a
// shared-memory block that another process reads next, out of a pool far larger than the
// caches, so the writer need not read its lines into cache first (a plain memcpy does).
void StreamCopy(uint8_t* dst, const uint8_t* src, uint64_t n) {
#if defined(__AVX512F__)
  const uint64_t head = std::min<uint64_t>(n, (64 - reinterpret_cast<uintptr_t>(dst) % 64) % 64);
  std::memcpy(dst, src, head);
  dst += head;
  src += head;
  n -= head;
  for (; n >= 256; n -= 256, dst += 256, src += 256) {
    const __m512i a = _mm512_loadu_si512(src), b = _mm512_loadu_si512(src + 64),
                  c = _mm512_loadu_si512(src + 128), d = _mm512_loadu_si512(src + 192);
    _mm512_stream_si512(reinterpret_cast<__m512i*>(dst), a);
    _mm512_stream_si512(reinterpret_cast<__m512i*>(dst + 64), b);
    _mm512_stream_si512(reinterpret_cast<__m512i*>(dst + 128), c);
    _mm512_stream_si512(reinterpret_cast<__m512i*>(dst + 192), d);
  }
  std::memcpy(dst, src, n);
  _mm_sfence();  // the stores are visible before the block is handed to DDS
#else
  std::memcpy(dst, src, n);
#endif
}

}  // namespace

// A region of `count` elements of container `c`, reserved now.
template <class C>
ChunkDecoder::Region ChunkDecoder::RegionOf(C& c, uint64_t count) {
  using T = typename C::value_type;
  c.reserve(count);
  return {&Append<C>, &c, sizeof(T), count * sizeof(T), Padded(count * sizeof(T))};
}

namespace {

// The arrays in encoding order; `f` gets (their slot in EncodedChunkHeader::counts, vector).
template <class M, class F>
void ForEachArray(M& m, F&& f) {
  size_t k = 1;  // counts[0] is obs_shape's
  f(k++, m.observations);
  f(k++, m.history);
  f(k++, m.shared_memory);
  f(k++, m.first_step);
  f(k++, m.actions);
  f(k++, m.log_probs);
  f(k++, m.logits);
  f(k++, m.values);
  f(k++, m.rewards);
  f(k++, m.dones);
  f(k++, m.time_outs);
  f(k++, m.valids);
}

// The header's scalars beside the message's, for both directions: `f(header field, message
// field)`.
template <class H, class M, class F>
void ForEachScalar(H& h, M& m, F&& f) {
  f(h.sequence_number, m.sequence_number);
  f(h.weights_version, m.weights_version);
  f(h.publish_time_ns, m.publish_time_ns);
  f(h.type_version, m.type_version);
  f(h.worker_id, m.worker_id);
  f(h.env_id, m.env_id);
  f(h.rollout, m.rollout);
  f(h.num_agents, m.num_agents);
  f(h.hidden_size, m.hidden_size);
  f(h.history_len, m.history_len);
  f(h.shared_memory_size, m.shared_memory_size);
  f(h.num_actions, m.num_actions);
}

template <class V>
constexpr uint64_t ElementBytes(const V&) {
  return sizeof(typename V::value_type);
}

}  // namespace

ChunkEncoder::ChunkEncoder(const TrajectoryMessage& c)
    : header_(std::make_unique<EncodedChunkHeader>()) {
  EncodedChunkHeader& h = *header_;
  h.magic = kMagic;
  ForEachScalar(h, c, [](auto& to, const auto& from) { to = from; });
  h.experiment_bytes = static_cast<uint32_t>(c.experiment.size());
  h.obs_dims = static_cast<uint32_t>(c.obs_shape.size());
  const auto add = [&](const void* p, uint64_t n) {
    if (n > 0) spans_.emplace_back(static_cast<const uint8_t*>(p), n);
    if (Padded(n) > n) spans_.emplace_back(kZeros.data(), Padded(n) - n);
    total_ += Padded(n);
  };
  add(&h, sizeof(h));
  add(c.experiment.data(), c.experiment.size());
  h.counts[0] = c.obs_shape.size();
  add(c.obs_shape.data(), c.obs_shape.size() * 4);
  ForEachArray(c, [&](size_t k, const auto& v) {
    h.counts[k] = v.size();
    add(v.data(), v.size() * ElementBytes(v));
  });
  h.total_bytes = total_;  // the header's span points at h: it is copied as it is now
}

ChunkEncoder::~ChunkEncoder() = default;

void ChunkEncoder::Next(uint8_t* dst, uint64_t n) {
  while (n > 0 && span_ < spans_.size()) {
    const auto& [p, len] = spans_[span_];
    const uint64_t k = std::min(n, len - offset_);
    if (k >= 4096) {
      StreamCopy(dst, p + offset_, k);
    } else {
      std::memcpy(dst, p + offset_, k);
    }
    dst += k;
    n -= k;
    offset_ += k;
    if (offset_ == len) {
      ++span_;
      offset_ = 0;
    }
  }
}

ChunkDecoder::ChunkDecoder(uint64_t bytes)
    : header_(std::make_unique<EncodedChunkHeader>()), bytes_(bytes) {
  if (bytes_ > kMaxEncodedChunkBytes) {
    failed_ = fmt::format("chunk of {} bytes (at most {})", bytes_, kMaxEncodedChunkBytes);
  } else if (bytes_ < sizeof(EncodedChunkHeader)) {
    failed_ = fmt::format("chunk of {} bytes is shorter than its header", bytes_);
  }
}

ChunkDecoder::~ChunkDecoder() = default;

std::string ChunkDecoder::SetUp() {
  const EncodedChunkHeader& h = *header_;
  if (h.magic != kMagic) return "not an encoded chunk (bad magic)";
  if (h.total_bytes != bytes_) {
    return fmt::format("header says {} bytes, the blocks {}", h.total_bytes, bytes_);
  }
  if (h.experiment_bytes > kMaxExperimentBytes || h.obs_dims > kMaxObsDims) {
    return fmt::format("experiment name of {} bytes or {} observation dimensions",
                       h.experiment_bytes, h.obs_dims);
  }
  if (h.counts[0] != h.obs_dims) return "obs_shape count differs from obs_dims";
  // Every count is at most the chunk's size, so no sum or product below overflows.
  uint64_t sum = Padded(sizeof(h)) + Padded(h.experiment_bytes);
  for (uint64_t c : h.counts) {
    if (c > bytes_) return fmt::format("an array of {} elements in a chunk of {} bytes", c, bytes_);
  }
  sum += Padded(h.counts[0] * 4);
  ForEachArray(message_, [&](size_t k, auto& v) { sum += Padded(h.counts[k] * ElementBytes(v)); });
  if (sum != bytes_) return fmt::format("arrays add up to {} bytes, the chunk has {}", sum, bytes_);

  TrajectoryMessage& m = message_;
  ForEachScalar(h, m, [](const auto& from, auto& to) { to = from; });
  regions_.push_back(RegionOf(m.experiment, h.experiment_bytes));
  regions_.push_back(RegionOf(m.obs_shape, h.counts[0]));
  ForEachArray(m, [&](size_t k, auto& v) { regions_.push_back(RegionOf(v, h.counts[k])); });
  return {};
}

std::string ChunkDecoder::Feed(const uint8_t* src, uint64_t n) {
  if (!failed_.empty()) return failed_;
  if (n > bytes_ - received_) {
    failed_ = fmt::format("more than the announced {} bytes", bytes_);
    return failed_;
  }
  received_ += n;
  if (!header_done_) {
    const uint64_t k = std::min<uint64_t>(n, sizeof(EncodedChunkHeader) - offset_);
    std::memcpy(reinterpret_cast<uint8_t*>(header_.get()) + offset_, src, k);
    offset_ += k;
    src += k;
    n -= k;
    if (offset_ < sizeof(EncodedChunkHeader)) return {};
    header_done_ = true;
    offset_ = 0;
    if (std::string problem = SetUp(); !problem.empty()) {
      failed_ = problem;
      return failed_;
    }
  }
  while (n > 0 && region_ < regions_.size()) {
    Region& r = regions_[region_];
    const uint64_t k = std::min(n, r.padded - offset_);
    if (offset_ < r.bytes) {
      const uint64_t data = std::min(k, r.bytes - offset_);
      if (data % r.element != 0) {
        failed_ = "an element split between blocks (misaligned block)";
        return failed_;
      }
      r.append(r.target, src, data);
    }
    src += k;
    n -= k;
    offset_ += k;
    if (offset_ == r.padded) {
      ++region_;
      offset_ = 0;
    }
  }
  return {};
}

TrajectoryMessage ChunkDecoder::Take() { return std::move(message_); }

}  // namespace srmt::transport
