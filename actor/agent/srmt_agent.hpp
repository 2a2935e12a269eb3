// One agent's SRMT controller: its own memory and history (as actor/srmt_policy keeps them per
// agent), single-agent inference against the environment's shared-memory snapshot, greedy or
// sampled actions. Knows nothing of DDS.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/model/agent_memory.hpp"
#include "common/model/model.hpp"
#include "common/util/rng.hpp"

namespace srmt::actor {

// How the single agent's row is batched. Eigen's products round differently with the number of
// rows and a row's place among them, so one row alone differs from the same row inside the
// centralised batch in the last bits. kCentralised repeats the agent's row into a batch of the
// size the centralised policy's worker uses (all A agents with one inference thread; its share
// with more) at the agent's place: the outputs are then bit-identical to the centralised ones.
// kSingleRow infers one row: cheapest, equal up to float rounding.
// kCentralised uses 16 copies instead of the whole share where that gives the same bits: for a
// row inside the share's whole 16-row groups (Eigen's AVX-512 float packets) when a probe on
// random rows of that geometry, first and later steps, matched bit for bit (checked once per
// (share, A)); otherwise the whole share.
enum class AgentBatching { kCentralised, kSingleRow };

struct SrmtAgentOptions {
  int agent_id = 0;
  bool greedy = true;
  uint64_t seed = 0;  // sampling: RNG per episode from (seed, episode, agent)
  AgentBatching batching = AgentBatching::kCentralised;
  int central_threads = 1;  // nn::NumThreads() of the centralised policy being reproduced
};

class SrmtAgent {
 public:
  SrmtAgent(const model::ModelConfig& config, const std::vector<float>& params,
            SrmtAgentOptions options);

  // A new episode: memory and history zero, next step is a first step.
  void BeginEpisode(uint64_t episode);
  // One step: `obs` (C,m,m) is this agent's observation, `shared_memory` (A,H) every agent's
  // memory after the previous step in agent order. Returns the action; new_memory() is then
  // the memory this agent publishes.
  int Act(std::span<const float> obs, std::span<const float> shared_memory, int num_agents);

  std::span<const float> memory() const { return memory_.memory(); }
  const model::ModelConfig& config() const { return model_.config(); }
  int agent_id() const { return options_.agent_id; }

 private:
  model::SrmtModel<float> model_;
  SrmtAgentOptions options_;
  model::AgentMemory memory_;  // this agent only: (1, 1, H, L)
  util::Rng rng_;
  // The batch this agent's row is inferred in (rows copies of the row) and its outputs.
  std::vector<float> obs_, mem_, hist_, logits_, values_, new_memory_, encoding_;
  std::vector<uint8_t> first_;
  std::vector<int32_t> group_;
  std::vector<std::pair<std::pair<int64_t, int64_t>, bool>> compact_ok_;  // ((rows, A), ok)

  bool CompactMatches(int64_t rows, int64_t num_agents);
};

}  // namespace srmt::actor
