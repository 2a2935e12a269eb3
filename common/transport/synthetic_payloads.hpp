// Deterministic synthetic weights and trajectory chunks whose every byte a receiver can
// re-derive and check: for the transport's tests, benchmarks and deployment smoke checks.
#pragma once

#include <cstdint>
#include <string>

#include "common/transport/messages.hpp"

namespace srmt::transport {

// Value i of synthetic parameter set `version`: exact in float32 (24-bit integers).
float SyntheticParam(int64_t version, int64_t i);
WeightsMessage SyntheticWeights(const std::string& experiment, int64_t version, int64_t floats);
// Empty when `w` is exactly SyntheticWeights(w.experiment, w.version, floats) (checksum
// aside), else a description of the first difference.
std::string CheckSyntheticWeights(const WeightsMessage& w, int64_t floats);

struct SyntheticChunkShape {
  int32_t rollout = 16;      // T
  int32_t num_agents = 64;   // A
  int32_t obs_channels = 3;  // C
  int32_t obs_size = 11;     // m
  int32_t hidden_size = 16;  // H
  int32_t history_len = 8;   // L
  int32_t num_actions = 5;   // N
};

TrajectoryMessage SyntheticChunk(const std::string& experiment, int32_t worker_id, int32_t env_id,
                                 int64_t sequence, const SyntheticChunkShape& shape);
// Empty when `c` equals SyntheticChunk of its own header fields, else the first difference.
std::string CheckSyntheticChunk(const TrajectoryMessage& c, const SyntheticChunkShape& shape);

}  // namespace srmt::transport
