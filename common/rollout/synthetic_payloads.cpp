// Synthetic payload generation and checks.
#include "common/rollout/synthetic_payloads.hpp"

#include <fmt/format.h>

#include <type_traits>
#include <vector>

namespace srmt::rollout {

namespace {

uint32_t Mix(uint64_t a, uint64_t b) {
  uint64_t x = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull);
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 29;
  return static_cast<uint32_t>(x);
}

// Fills array `field` (1-based id) of chunk `seed` deterministically.
template <class T>
void Fill(std::vector<T>& v, size_t n, uint64_t seed, uint64_t field) {
  v.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t h = Mix(seed * 64 + field, i);
    if constexpr (std::is_same_v<T, float>) {
      v[i] = static_cast<float>(h & 0xFFFFFF) * (1.0f / 4096.0f);
    } else {
      v[i] = static_cast<T>(h);
    }
  }
}

uint64_t ChunkSeed(int32_t worker, int32_t env, int64_t sequence) {
  return Mix(Mix(static_cast<uint64_t>(worker), static_cast<uint64_t>(env)),
             static_cast<uint64_t>(sequence));
}

}  // namespace

float SyntheticParam(int64_t version, int64_t i) {
  return static_cast<float>(Mix(static_cast<uint64_t>(version), static_cast<uint64_t>(i)) &
                            0xFFFFFF) -
         8388608.0f;
}

transport::WeightsMessage SyntheticWeights(const std::string& experiment, int64_t version,
                                           int64_t floats) {
  transport::WeightsMessage w;
  w.experiment = experiment;
  w.version = version;
  w.model_config = fmt::format("{{\"synthetic\": true, \"floats\": {}}}", floats);
  w.params.resize(static_cast<size_t>(floats));
  for (int64_t i = 0; i < floats; ++i) w.params[i] = SyntheticParam(version, i);
  return w;
}

std::string CheckSyntheticWeights(const transport::WeightsMessage& w, int64_t floats) {
  if (static_cast<int64_t>(w.params.size()) != floats) {
    return fmt::format("version {}: {} params, expected {}", w.version, w.params.size(), floats);
  }
  for (int64_t i = 0; i < floats; ++i) {
    if (w.params[i] != SyntheticParam(w.version, i)) {
      return fmt::format("version {}: param {} is {}, expected {}", w.version, i, w.params[i],
                         SyntheticParam(w.version, i));
    }
  }
  return {};
}

transport::TrajectoryMessage SyntheticChunk(const std::string& experiment, int32_t worker_id,
                                            int32_t env_id, int64_t sequence, const ChunkShape& s) {
  transport::TrajectoryMessage c;
  c.experiment = experiment;
  c.worker_id = worker_id;
  c.env_id = env_id;
  c.sequence_number = sequence;
  c.weights_version = sequence / 4;
  c.rollout = s.rollout;
  c.num_agents = s.num_agents;
  c.obs_shape = {s.obs_channels, s.obs_size, s.obs_size};
  c.hidden_size = s.hidden_size;
  c.history_len = s.history_len;
  c.shared_memory_size = s.num_agents;
  c.num_actions = s.num_actions;
  const uint64_t seed = ChunkSeed(worker_id, env_id, sequence);
  uint64_t stream = 0;  // one stream per array, in the table's order
  rollout::ForEachMessageArray(c, [&](const rollout::ChunkArray& a, auto& v) {
    Fill(v, size_t(a.elements(s)), seed, ++stream);
  });
  return c;
}

std::string CheckSyntheticChunk(const transport::TrajectoryMessage& c, const ChunkShape& shape) {
  transport::TrajectoryMessage e =
      SyntheticChunk(c.experiment, c.worker_id, c.env_id, c.sequence_number, shape);
  const std::string where =
      fmt::format("chunk worker {} env {} sequence {}", c.worker_id, c.env_id, c.sequence_number);
  if (c.weights_version != e.weights_version || c.rollout != e.rollout ||
      c.num_agents != e.num_agents || c.obs_shape != e.obs_shape ||
      c.hidden_size != e.hidden_size || c.history_len != e.history_len ||
      c.shared_memory_size != e.shared_memory_size || c.num_actions != e.num_actions) {
    return where + ": header differs";
  }
#define SRMT_CHECK_ARRAY_(name) \
  if (c.name != e.name) return where + ": " #name " differs"
  SRMT_CHECK_ARRAY_(observations);
  SRMT_CHECK_ARRAY_(history);
  SRMT_CHECK_ARRAY_(shared_memory);
  SRMT_CHECK_ARRAY_(first_step);
  SRMT_CHECK_ARRAY_(actions);
  SRMT_CHECK_ARRAY_(log_probs);
  SRMT_CHECK_ARRAY_(logits);
  SRMT_CHECK_ARRAY_(values);
  SRMT_CHECK_ARRAY_(rewards);
  SRMT_CHECK_ARRAY_(dones);
  SRMT_CHECK_ARRAY_(time_outs);
  SRMT_CHECK_ARRAY_(valids);
#undef SRMT_CHECK_ARRAY_
  return {};
}

}  // namespace srmt::rollout
