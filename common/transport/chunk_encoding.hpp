// The byte form of a trajectory chunk on the zero-copy path
// (docs/transport.md#zero-copy-on-one-host): a fixed header, the experiment's bytes, obs_shape,
// then the twelve arrays in the order of TrajectoryMessage, each as the host lays it out (one host
// only). The writer encodes straight into its shared-memory blocks and the reader decodes straight
// out of them: one copy a side.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/transport/messages.hpp"

namespace srmt::transport {

// Bigger chunks are refused by the reader before it allocates anything.
inline constexpr uint64_t kMaxEncodedChunkBytes = uint64_t{1} << 30;

struct EncodedChunkHeader;  // chunk_encoding.cpp

class ChunkEncoder {
 public:
  // Reads `chunk`'s arrays where they are: `chunk` must outlive the encoder, unchanged.
  explicit ChunkEncoder(const TrajectoryMessage& chunk);
  ~ChunkEncoder();
  ChunkEncoder(const ChunkEncoder&) = delete;
  ChunkEncoder& operator=(const ChunkEncoder&) = delete;
  uint64_t bytes() const { return total_; }
  // Copies the next `n` bytes of the encoding to `dst` (n no more than what is left).
  void Next(uint8_t* dst, uint64_t n);

 private:
  std::unique_ptr<EncodedChunkHeader> header_;
  std::vector<std::pair<const uint8_t*, uint64_t>> spans_;
  size_t span_ = 0;
  uint64_t offset_ = 0;  // into spans_[span_]
  uint64_t total_ = 0;
};

class ChunkDecoder {
 public:
  // `bytes`: the encoding's size as the blocks announce it; the header must agree.
  explicit ChunkDecoder(uint64_t bytes);
  ~ChunkDecoder();
  ChunkDecoder(const ChunkDecoder&) = delete;
  ChunkDecoder& operator=(const ChunkDecoder&) = delete;
  // Takes the next `n` bytes. Empty when fine; otherwise what is wrong (a header that does not
  // add up, more bytes than announced), and the decoder is spent.
  std::string Feed(const uint8_t* src, uint64_t n);
  bool complete() const { return failed_.empty() && received_ == bytes_ && header_done_; }
  // The chunk, once complete.
  TrajectoryMessage Take();

 private:
  std::string SetUp();  // after the header: checks it, reserves the arrays, lists the regions
  // One region of the encoding after the header: `bytes` of data appended to an array (or to
  // `scratch`), then zero padding to a multiple of 8.
  struct Region {
    void (*append)(void* target, const uint8_t* src, uint64_t bytes);
    void* target;  // a std::vector of the message, or its experiment string
    uint64_t element, bytes, padded;
  };
  template <class C>
  static Region RegionOf(C& c, uint64_t count);
  std::unique_ptr<EncodedChunkHeader> header_;
  TrajectoryMessage message_;
  std::vector<Region> regions_;
  size_t region_ = 0;
  uint64_t offset_ = 0;  // into the header, then into regions_[region_]
  uint64_t bytes_ = 0, received_ = 0;
  bool header_done_ = false;
  std::string failed_;
};

}  // namespace srmt::transport
