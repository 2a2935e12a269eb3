// Chunk <-> message field by field (docs/transport.md, "From the actor's chunk").
#include "actor/dds/chunk_message.hpp"

#include <utility>

#include "common/util/check.hpp"

namespace srmt::dds {

transport::TrajectoryMessage ToMessage(rollout::TrajectoryChunk&& c, const std::string& experiment,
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
  m.observations = std::move(c.obs);
  m.memory = std::move(c.memory);
  m.history = std::move(c.history);
  m.shared_memory = std::move(c.shared_memory);
  m.first_step = std::move(c.first_step);
  m.actions = std::move(c.actions);
  m.log_probs = std::move(c.log_probs);
  m.logits = std::move(c.logits);
  m.values = std::move(c.values);
  m.rewards = std::move(c.rewards);
  m.dones = std::move(c.dones);
  m.time_outs = std::move(c.time_outs);
  m.valids = std::move(c.valids);
  return m;
}

int64_t ChunkBytes(const rollout::ChunkShape& s) {
  const int64_t in = int64_t(s.rollout + 1) * s.num_agents, out = s.num_samples();
  const int64_t floats =
      in * (s.obs_floats() + 2 * s.hidden_size + int64_t(s.history_len) * s.hidden_size) +
      out * (3 + s.num_actions);
  return 4 * floats + 4 * out /* actions */ + in /* first_step */ + 3 * out /* flags */;
}

rollout::TrajectoryChunk FromMessage(transport::TrajectoryMessage&& m) {
  SRMT_CHECK_EQ(m.obs_shape.size(), size_t(3));
  rollout::TrajectoryChunk c;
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
  c.obs = std::move(m.observations);
  c.memory = std::move(m.memory);
  c.history = std::move(m.history);
  c.shared_memory = std::move(m.shared_memory);
  c.first_step = std::move(m.first_step);
  c.actions = std::move(m.actions);
  c.log_probs = std::move(m.log_probs);
  c.logits = std::move(m.logits);
  c.values = std::move(m.values);
  c.rewards = std::move(m.rewards);
  c.dones = std::move(m.dones);
  c.time_outs = std::move(m.time_outs);
  c.valids = std::move(m.valids);
  return c;
}

}  // namespace srmt::dds
