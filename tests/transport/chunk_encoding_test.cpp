// The zero-copy path's chunk encoding: byte-exact round trips however the blocks split it, and
// hostile headers refused with their reason before anything is allocated.
#include "common/transport/chunk_encoding.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "common/rollout/synthetic_payloads.hpp"

namespace srmt::transport {
namespace {

std::vector<uint8_t> Encode(const TrajectoryMessage& m) {
  ChunkEncoder e(m);
  std::vector<uint8_t> bytes(e.bytes());
  e.Next(bytes.data(), bytes.size());
  return bytes;
}

// Feeds `bytes` in pieces of `piece` bytes (the last one shorter); the first problem, if any.
std::string Decode(const std::vector<uint8_t>& bytes, uint64_t piece, TrajectoryMessage* out) {
  ChunkDecoder d(bytes.size());
  for (uint64_t at = 0; at < bytes.size(); at += piece) {
    const std::string p = d.Feed(bytes.data() + at, std::min<uint64_t>(piece, bytes.size() - at));
    if (!p.empty()) return p;
  }
  if (!d.complete()) return "incomplete";
  if (out != nullptr) *out = d.Take();
  return {};
}

void ExpectSameChunk(const TrajectoryMessage& a, const TrajectoryMessage& b) {
  EXPECT_EQ(a.type_version, b.type_version);
  EXPECT_EQ(a.experiment, b.experiment);
  EXPECT_EQ(a.worker_id, b.worker_id);
  EXPECT_EQ(a.env_id, b.env_id);
  EXPECT_EQ(a.sequence_number, b.sequence_number);
  EXPECT_EQ(a.weights_version, b.weights_version);
  EXPECT_EQ(a.publish_time_ns, b.publish_time_ns);
  EXPECT_EQ(a.rollout, b.rollout);
  EXPECT_EQ(a.num_agents, b.num_agents);
  EXPECT_EQ(a.obs_shape, b.obs_shape);
  EXPECT_EQ(a.hidden_size, b.hidden_size);
  EXPECT_EQ(a.history_len, b.history_len);
  EXPECT_EQ(a.shared_memory_size, b.shared_memory_size);
  EXPECT_EQ(a.num_actions, b.num_actions);
  EXPECT_EQ(a.observations, b.observations);
  EXPECT_EQ(a.history, b.history);
  EXPECT_EQ(a.shared_memory, b.shared_memory);
  EXPECT_EQ(a.first_step, b.first_step);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.log_probs, b.log_probs);
  EXPECT_EQ(a.logits, b.logits);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.dones, b.dones);
  EXPECT_EQ(a.time_outs, b.time_outs);
  EXPECT_EQ(a.valids, b.valids);
}

TrajectoryMessage Chunk() {
  // Odd sizes everywhere (a 5-byte experiment, 7 agents, 3 actions), so padding is exercised.
  TrajectoryMessage m = rollout::SyntheticChunk("odd-x", 3, 4, 17, {5, 7, 3, 5, 6, 3, 3});
  m.type_version = 2;
  m.weights_version = 41;
  m.publish_time_ns = 1234567890123;
  return m;
}

TEST(ChunkEncoding, RoundTripIsByteExactHoweverTheBlocksSplitIt) {
  const TrajectoryMessage m = Chunk();
  const std::vector<uint8_t> bytes = Encode(m);
  EXPECT_EQ(bytes.size() % 8, 0u);
  EXPECT_GE(static_cast<int64_t>(bytes.size()), m.payload_bytes());
  for (uint64_t piece : {uint64_t{8}, uint64_t{64}, uint64_t{4096}, uint64_t{4104},
                         static_cast<uint64_t>(bytes.size())}) {
    SCOPED_TRACE(piece);
    TrajectoryMessage back;
    ASSERT_EQ(Decode(bytes, piece, &back), "");
    ExpectSameChunk(back, m);
  }
}

TEST(ChunkEncoding, EmptyArraysAndNoExperimentRoundTrip) {
  TrajectoryMessage m;
  m.type_version = 2;
  m.sequence_number = 5;
  TrajectoryMessage back;
  ASSERT_EQ(Decode(Encode(m), 8, &back), "");
  ExpectSameChunk(back, m);
}

TEST(ChunkEncoding, TheEncoderCopiesInPiecesAsTheBlocksAsk) {
  const TrajectoryMessage m = Chunk();
  const std::vector<uint8_t> whole = Encode(m);
  ChunkEncoder e(m);
  std::vector<uint8_t> pieces(e.bytes());
  for (uint64_t at = 0; at < pieces.size(); at += 4100) {
    e.Next(pieces.data() + at, std::min<uint64_t>(4100, pieces.size() - at));
  }
  EXPECT_EQ(pieces, whole);
}

// Offsets into the header (chunk_encoding.cpp: 5 eight-byte fields, 12 four-byte ones, then
// 13 counts).
constexpr size_t kExperimentBytesAt = 5 * 8 + 9 * 4;
constexpr size_t kCountsAt = 5 * 8 + 12 * 4;

TEST(ChunkEncoding, HostileHeadersAreRefusedWithTheirReason) {
  const std::vector<uint8_t> good = Encode(Chunk());
  const auto with = [&](size_t at, uint64_t value, size_t width) {
    std::vector<uint8_t> b = good;
    std::memcpy(b.data() + at, &value, width);
    return b;
  };
  EXPECT_NE(Decode(with(0, 42, 8), 8, nullptr).find("magic"), std::string::npos);
  EXPECT_NE(Decode(with(8, good.size() + 8, 8), 8, nullptr).find("header says"), std::string::npos);
  EXPECT_NE(Decode(with(kExperimentBytesAt, 1 << 20, 4), 8, nullptr).find("experiment name"),
            std::string::npos);
  // One more observation float than the bytes hold: the arrays no longer add up.
  uint64_t obs = 0;
  std::memcpy(&obs, good.data() + kCountsAt + 8, 8);
  EXPECT_NE(Decode(with(kCountsAt + 8, obs + 1, 8), 8, nullptr).find("add up"), std::string::npos);
  // A count far past the chunk (an allocation of 2^60 floats, if believed).
  EXPECT_NE(Decode(with(kCountsAt + 8, uint64_t{1} << 60, 8), 8, nullptr).find("elements"),
            std::string::npos);
}

TEST(ChunkEncoding, SizesAndSplitsThatCannotBeAreRefused) {
  EXPECT_NE(ChunkDecoder(kMaxEncodedChunkBytes + 8).Feed(nullptr, 0).find("at most"),
            std::string::npos);
  EXPECT_NE(ChunkDecoder(16).Feed(nullptr, 0).find("shorter than its header"), std::string::npos);
  const std::vector<uint8_t> good = Encode(Chunk());
  ChunkDecoder d(good.size());
  EXPECT_EQ(d.Feed(good.data(), good.size()), "");
  EXPECT_TRUE(d.complete());
  EXPECT_NE(d.Feed(good.data(), 8).find("more than the announced"), std::string::npos);
  // A block boundary inside a float: refused, not misread.
  EXPECT_NE(Decode(good, 4098, nullptr).find("split"), std::string::npos);
}

}  // namespace
}  // namespace srmt::transport
