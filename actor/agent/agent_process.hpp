// srmt_agent's loop: one agent's controller over the decentralised-execution topics.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "actor/agent/srmt_agent.hpp"

namespace srmt::actor {

struct AgentProcessOptions {
  std::string weights;  // SRMT checkpoint (safetensors)
  std::string env_server = "env-server";
  int env_id = 0;  // which of the server's environments this agent acts in
  int domain = 0;
  std::string profiles;  // DDS profiles XML ("" = $SRMT_DDS_PROFILES)
  SrmtAgentOptions agent;
  int idle_exit_s = 30;  // exit when no observations came for this long (an error before the first)
  int64_t max_steps = 0;  // exit after answering this many steps (0: no bound)
};

struct AgentProcessStats {
  int64_t steps = 0;     // steps answered
  int64_t skipped = 0;   // step inputs skipped for a newer one (this agent was behind)
  int64_t repeated = 0;  // step inputs that came again, answered from the cached answer
  int64_t stale = 0;     // step inputs older than the last answered one, ignored
};

// Runs until `stop`, the idle bound or max_steps; returns what it did.
AgentProcessStats RunAgentProcess(const AgentProcessOptions& options,
                                  const std::atomic<bool>& stop);

}  // namespace srmt::actor
