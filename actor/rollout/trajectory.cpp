// Sizing and checking a trajectory chunk's arrays against its shape.
#include "actor/rollout/trajectory.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace srmt::rollout {
namespace {

template <typename V>
void CheckSize(const V& v, int64_t expected, const char* name) {
  if (int64_t(v.size()) != expected) {
    throw std::invalid_argument(
        fmt::format("TrajectoryChunk.{}: expected {} elements, got {}", name, expected, v.size()));
  }
}

}  // namespace

void TrajectoryChunk::Allocate(const ChunkShape& s) {
  shape = s;
  const size_t steps1 = size_t(s.rollout + 1) * s.num_agents;
  const size_t steps = size_t(s.rollout) * s.num_agents;
  obs.assign(steps1 * size_t(s.obs_floats()), 0.0f);
  memory.assign(steps1 * s.hidden_size, 0.0f);
  history.assign(steps1 * s.history_len * s.hidden_size, 0.0f);
  first_step.assign(steps1, 0);
  shared_memory.assign(steps1 * s.hidden_size, 0.0f);
  actions.assign(steps, 0);
  log_probs.assign(steps, 0.0f);
  logits.assign(steps * s.num_actions, 0.0f);
  values.assign(steps, 0.0f);
  rewards.assign(steps, 0.0f);
  dones.assign(steps, 0);
  time_outs.assign(steps, 0);
  valids.assign(steps, 0);
}

void TrajectoryChunk::CheckSizes() const {
  const ChunkShape& s = shape;
  if (s.rollout < 1 || s.num_agents < 1 || s.obs_channels < 1 || s.obs_size < 1 ||
      s.hidden_size < 1 || s.history_len < 0 || s.num_actions < 1) {
    throw std::invalid_argument(fmt::format(
        "TrajectoryChunk.shape: bad sizes T={} A={} C={} m={} H={} L={} N={}", s.rollout,
        s.num_agents, s.obs_channels, s.obs_size, s.hidden_size, s.history_len, s.num_actions));
  }
  const int64_t steps1 = int64_t(s.rollout + 1) * s.num_agents;
  const int64_t steps = int64_t(s.rollout) * s.num_agents;
  CheckSize(obs, steps1 * s.obs_floats(), "obs");
  CheckSize(memory, steps1 * s.hidden_size, "memory");
  CheckSize(history, steps1 * s.history_len * s.hidden_size, "history");
  CheckSize(first_step, steps1, "first_step");
  CheckSize(shared_memory, steps1 * s.hidden_size, "shared_memory");
  CheckSize(actions, steps, "actions");
  CheckSize(log_probs, steps, "log_probs");
  CheckSize(logits, steps * s.num_actions, "logits");
  CheckSize(values, steps, "values");
  CheckSize(rewards, steps, "rewards");
  CheckSize(dones, steps, "dones");
  CheckSize(time_outs, steps, "time_outs");
  CheckSize(valids, steps, "valids");
}

}  // namespace srmt::rollout
