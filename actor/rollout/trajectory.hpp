// A trajectory chunk: `rollout` steps of every agent of one environment, with everything the
// learner needs, in flat arrays of documented layout (the DDS transport serialises it as is).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace srmt::rollout {

// Sizes of a chunk. T = rollout, A = agents of the env, C x m x m = observation, H = hidden
// size (memory width), L = history length, N = actions.
struct ChunkShape {
  int32_t rollout = 0;       // T
  int32_t num_agents = 0;    // A
  int32_t obs_channels = 0;  // C
  int32_t obs_size = 0;      // m
  int32_t hidden_size = 0;   // H
  int32_t history_len = 0;   // L
  int32_t num_actions = 0;   // N

  int64_t obs_floats() const { return int64_t(obs_channels) * obs_size * obs_size; }
  // Agent-steps the learner trains on.
  int64_t num_samples() const { return int64_t(rollout) * num_agents; }
  friend bool operator==(const ChunkShape&, const ChunkShape&) = default;
};

// Layout: every per-step array is time-major, (step, agent, ...), row-major, so element
// (t, a, ...) of a (S, A, X) array sits at ((t * A) + a) * X + .... Model inputs have T + 1
// steps: step T is the state after the chunk's last step (its observation and the memory,
// history and shared memory the agents would act on next), from which the learner computes
// the bootstrap value as Sample Factory does. Everything the behaviour policy produced and
// everything the environment returned has T steps.
struct TrajectoryChunk {
  // Header.
  int32_t worker_id = 0;        // the rollout worker that produced the chunk
  int32_t env_index = 0;        // the environment inside that worker
  int64_t sequence = 0;         // per worker, 0, 1, 2, ... in the order chunks were cut
  int64_t weights_version = 0;  // the weights that chose every action of the chunk
  ChunkShape shape;

  // Model inputs, T + 1 steps.
  std::vector<float> obs;            // (T+1, A, C, m, m)
  std::vector<float> memory;         // (T+1, A, H) own memory; zero where first_step
  std::vector<float> history;        // (T+1, A, L, H) past encoder outputs, oldest first
  std::vector<uint8_t> first_step;   // (T+1, A) 1 on an episode's first step (no memory token)
  std::vector<float> shared_memory;  // (T+1, A, H) all agents' memories of the env at that
                                     // step, in agent order: the shared-memory snapshot

  // Behaviour policy, T steps.
  std::vector<int32_t> actions;  // (T, A)
  std::vector<float> log_probs;  // (T, A) log pi_behaviour(action)
  std::vector<float> logits;     // (T, A, N) the behaviour policy's action logits
  std::vector<float> values;     // (T, A) the value head's output

  // Environment, T steps.
  std::vector<float> rewards;      // (T, A) after reward_scale and reward_clip
  std::vector<uint8_t> dones;      // (T, A) the agent's episode ended on this step
  std::vector<uint8_t> time_outs;  // (T, A) ... by reaching max_episode_steps
  std::vector<uint8_t> valids;     // (T, A) the agent was active when it acted (0 after it
                                   // finished under on_target finish)

  // Sizes every array for `s` (zero-filled).
  void Allocate(const ChunkShape& s);
  // Throws std::invalid_argument naming the first array whose size does not match the shape.
  void CheckSizes() const;
  int64_t num_samples() const { return shape.num_samples(); }
};

}  // namespace srmt::rollout
