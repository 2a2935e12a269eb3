// Chunk <-> message field by field (docs/transport.md, "From the actor's chunk").
#include "common/rollout/chunk_message.hpp"

#include <utility>

#include "common/util/check.hpp"

namespace srmt::rollout {

transport::TrajectoryMessage ToMessage(TrajectoryChunk&& c, const std::string& experiment,
                                       int64_t sequence_number) {
  transport::TrajectoryMessage m;
  m.experiment = experiment;
  m.worker_id = c.worker_id;
  m.env_id = c.env_index;
  m.sequence_number = sequence_number;
  m.weights_version = c.weights_version;
  m.rollout = c.shape.rollout;
  m.num_agents = c.shape.num_agents;
  m.obs_shape = {c.shape.obs_channels, c.shape.obs_size, c.shape.obs_size};
  m.hidden_size = c.shape.hidden_size;
  m.history_len = c.shape.history_len;
  m.shared_memory_size = c.shape.num_agents;
  m.num_actions = c.shape.num_actions;
  ForEachArrayPair(c, m, [](const ChunkArray&, auto& from, auto& to) { to = std::move(from); });
  return m;
}

TrajectoryChunk FromMessage(transport::TrajectoryMessage&& m) {
  SRMT_CHECK_EQ(m.obs_shape.size(), size_t(3));
  TrajectoryChunk c;
  c.worker_id = m.worker_id;
  c.env_index = m.env_id;
  c.sequence = m.sequence_number * kMaxEnvsPerWorker + m.env_id;
  c.weights_version = m.weights_version;
  c.shape.rollout = m.rollout;
  c.shape.num_agents = m.num_agents;
  c.shape.obs_channels = m.obs_shape[0];
  c.shape.obs_size = m.obs_shape[1];
  c.shape.hidden_size = m.hidden_size;
  c.shape.history_len = m.history_len;
  c.shape.num_actions = m.num_actions;
  ForEachArrayPair(c, m, [](const ChunkArray&, auto& to, auto& from) { to = std::move(from); });
  return c;
}

}  // namespace srmt::rollout
