// Deterministic synthetic weights and trajectory chunks whose every byte a receiver can
// re-derive and check: for the transport's tests, benchmarks and deployment smoke checks.
#pragma once

#include <cstdint>
#include <string>

#include "common/rollout/trajectory.hpp"
#include "common/transport/messages.hpp"

namespace srmt::rollout {

// Value i of synthetic parameter set `version`: exact in float32 (24-bit integers).
float SyntheticParam(int64_t version, int64_t i);
transport::WeightsMessage SyntheticWeights(const std::string& experiment, int64_t version,
                                           int64_t floats);
// Empty when `w` is exactly SyntheticWeights(w.experiment, w.version, floats) (checksum
// aside), else a description of the first difference.
std::string CheckSyntheticWeights(const transport::WeightsMessage& w, int64_t floats);

// The default synthetic chunk: T 16, A 64, 3 x 11 x 11 observations, H 16, L 8, N 5.
inline constexpr ChunkShape kSyntheticChunkShape{16, 64, 3, 11, 16, 8, 5};

// Array sizes from the chunk's layout table (common/rollout/trajectory.hpp).

transport::TrajectoryMessage SyntheticChunk(const std::string& experiment, int32_t worker_id,
                                            int32_t env_id, int64_t sequence,
                                            const ChunkShape& shape);
// Empty when `c` equals SyntheticChunk of its own header fields, else the first difference.
std::string CheckSyntheticChunk(const transport::TrajectoryMessage& c, const ChunkShape& shape);

}  // namespace srmt::rollout
