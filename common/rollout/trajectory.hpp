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

  constexpr int64_t obs_floats() const { return int64_t(obs_channels) * obs_size * obs_size; }
  // Agent-steps the learner trains on.
  constexpr int64_t num_samples() const { return int64_t(rollout) * num_agents; }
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
  std::vector<float> history;        // (T+1, A, L, H) past encoder outputs, oldest first
  std::vector<uint8_t> first_step;   // (T+1, A) 1 on an episode's first step (no memory token)
  std::vector<float> shared_memory;  // (T+1, A, H) all agents' memories of the env at that
                                     // step, in agent order: the shared-memory snapshot; row
                                     // a is agent a's own memory (zero where first_step)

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

// The chunk's layout table: every array once, with the steps it spans and its width per
// agent-step. Allocation, size checks, the learner's validation of a message and the byte count
// of a chunk all read it (ForEachArray below, and the message's in chunk_message.hpp).
struct ChunkArray {
  const char* name;          // the TrajectoryChunk member
  const char* message_name;  // the transport::TrajectoryMessage member (idl/trajectory.idl)
  bool model_input;          // T + 1 steps (model inputs); else T
  int64_t (*width)(const ChunkShape&);  // elements per agent-step

  // Elements of this array in a chunk of shape `s`.
  int64_t elements(const ChunkShape& s) const {
    return int64_t(model_input ? s.rollout + 1 : s.rollout) * s.num_agents * width(s);
  }
};

namespace layout {
constexpr int64_t One(const ChunkShape&) { return 1; }
constexpr int64_t Obs(const ChunkShape& s) { return s.obs_floats(); }
constexpr int64_t Hidden(const ChunkShape& s) { return s.hidden_size; }
constexpr int64_t History(const ChunkShape& s) { return int64_t(s.history_len) * s.hidden_size; }
constexpr int64_t Actions(const ChunkShape& s) { return s.num_actions; }
}  // namespace layout

// The table, once: X(constant, TrajectoryChunk member, TrajectoryMessage member, T + 1 steps,
// width per agent-step), in the order the visitors below go.
#define SRMT_CHUNK_ARRAYS(X)                                   \
  X(kObs, obs, observations, true, Obs)                        \
  X(kHistory, history, history, true, History)                 \
  X(kFirstStep, first_step, first_step, true, One)             \
  X(kSharedMemory, shared_memory, shared_memory, true, Hidden) \
  X(kActions, actions, actions, false, One)                    \
  X(kLogProbs, log_probs, log_probs, false, One)               \
  X(kLogits, logits, logits, false, Actions)                   \
  X(kValues, values, values, false, One)                       \
  X(kRewards, rewards, rewards, false, One)                    \
  X(kDones, dones, dones, false, One)                          \
  X(kTimeOuts, time_outs, time_outs, false, One)               \
  X(kValids, valids, valids, false, One)

namespace layout {
#define SRMT_CHUNK_ARRAY_(k, member, message, input, width) \
  inline constexpr ChunkArray k{#member, #message, input, width};
SRMT_CHUNK_ARRAYS(SRMT_CHUNK_ARRAY_)
#undef SRMT_CHUNK_ARRAY_
}  // namespace layout

// Calls f(const ChunkArray&, array) for every array of `c` (TrajectoryChunk, const or not).
template <typename Chunk, typename F>
void ForEachArray(Chunk& c, F&& f) {
#define SRMT_CHUNK_ARRAY_(k, member, message, input, width) f(layout::k, c.member);
  SRMT_CHUNK_ARRAYS(SRMT_CHUNK_ARRAY_)
#undef SRMT_CHUNK_ARRAY_
}

// Calls f(const ChunkArray&, array) for every array of a transport::TrajectoryMessage (const
// or not; any type with its member names).
template <typename Message, typename F>
void ForEachMessageArray(Message& m, F&& f) {
#define SRMT_CHUNK_ARRAY_(k, member, message, input, width) f(layout::k, m.message);
  SRMT_CHUNK_ARRAYS(SRMT_CHUNK_ARRAY_)
#undef SRMT_CHUNK_ARRAY_
}

// Calls f(const ChunkArray&, chunk array, message array) for every array, pairing the chunk's
// member with the message's; either may be const.
template <typename Chunk, typename Message, typename F>
void ForEachArrayPair(Chunk& c, Message& m, F&& f) {
#define SRMT_CHUNK_ARRAY_(k, member, message, input, width) f(layout::k, c.member, m.message);
  SRMT_CHUNK_ARRAYS(SRMT_CHUNK_ARRAY_)
#undef SRMT_CHUNK_ARRAY_
}

// Bytes of a chunk's arrays (what one trajectory sample carries, headers aside).
int64_t ChunkBytes(const ChunkShape& shape);

}  // namespace srmt::rollout
