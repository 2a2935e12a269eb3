// Every agent's recurrent state between steps: its memory, its history FIFO of the last L
// encoder outputs, and whether the next step is its episode's first (no memory token).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/checkpoint/byte_io.hpp"
#include "common/model/model.hpp"

namespace srmt::model {

class AgentMemory {
 public:
  // E environments of A agents; memory width H, history length L. Every env starts an
  // episode (first_step set, memory and history zero).
  AgentMemory(int num_envs, int num_agents, int hidden_size, int history_len);

  // Env `env` starts a new episode: memory and history zero, first_step set.
  void StartEpisode(int env);
  // After a step: memory := new_memory, history drops its oldest entry and appends the
  // step's encoder output, first_step cleared.
  void Update(std::span<const float> new_memory,  // (E*A, H)
              std::span<const float> encoding);   // (E*A, H)

  int num_envs() const { return num_envs_; }
  int num_agents() const { return num_agents_; }
  int hidden_size() const { return hidden_; }
  int history_len() const { return history_len_; }
  int64_t rows() const { return int64_t(num_envs_) * num_agents_; }

  // Row r = env * A + agent. memory() is also the shared memory of every env: env e's set is
  // rows [e*A, (e+1)*A), the memories of all its agents in agent order.
  std::span<const float> memory() const { return memory_; }            // (E,A,H)
  std::span<const float> history() const { return history_; }          // (E,A,L,H) oldest first
  std::span<const uint8_t> first_step() const { return first_step_; }  // (E,A)
  std::span<const int32_t> group() const { return group_; }            // (E*A) row -> env

  // The model's step inputs for every row: `obs` (E*A, C, m, m) with this memory, history,
  // first-step flags, and each env's memories as its shared-memory set.
  model::StepBatch<float> Batch(const float* obs) const {
    return {rows(),         obs,       memory_.data(), history_.data(), first_step_.data(),
            memory_.data(), num_envs_, num_agents_,    group_.data()};
  }

  // Checkpoints: the sizes, memory, history and first_step flags. LoadState throws
  // CheckpointError when the saved sizes differ from this object's.
  void SaveState(checkpoint::ByteWriter& out) const;
  void LoadState(checkpoint::ByteReader& in);

 private:
  int num_envs_, num_agents_, hidden_, history_len_;
  std::vector<float> memory_;        // (E,A,H)
  std::vector<float> history_;       // (E,A,L,H)
  std::vector<uint8_t> first_step_;  // (E,A)
  std::vector<int32_t> group_;       // (E*A)
};

}  // namespace srmt::model
