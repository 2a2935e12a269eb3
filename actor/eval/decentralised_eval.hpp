// srmt_eval --decentralised: the env server in this process and one srmt_agent process per
// agent on this machine; the same instances, seeds and table as the centralised evaluation.
#pragma once

#include <sys/types.h>

#include <functional>
#include <string>
#include <vector>

#include "actor/eval/policy_eval.hpp"
#include "env_server/dds/serve_eval.hpp"

namespace srmt::actor {

struct DecentralisedEvalOptions {
  PolicyEvalOptions eval;    // checkpoint, set, lengths, seeds, limit, greedy, seed
  std::string agent_binary;  // "": $SRMT_AGENT_BINARY, else srmt_agent beside this program
  std::string profiles;      // "": $SRMT_DDS_PROFILES, else deploy/profiles/local.xml
  int domain = -1;           // -1: derived from the pid (parallel runs do not meet)
  std::string server_name;   // "": "env-server-<pid>"
  int deadline_ms = 2000;    // per step, for every agent's action
  int resend_ms = 50;        // RemoteAgentsOptions::resend
  int num_envs = 1;          // environments served at once (agents: num_envs x max agents)
  int wait_agents_s = 120;   // for every agent's hello
  bool single_row = false;   // agents infer one row (see actor/agent/srmt_agent.hpp)
  bool record_actions = false;
  std::vector<env::EvalInstance> instances;  // non-empty: these instead of eval's set
  // Called before each step of environment 0 goes out, with the agents' pids (environment e's
  // agent i is agents[e * max agents + i]; tests kill one).
  std::function<void(int64_t episode, int32_t step, const std::vector<pid_t>& agents)> on_step;
};

struct DecentralisedEvalResult {
  env::ServedEvaluation served;
  std::vector<pid_t> agents;
};

DecentralisedEvalResult RunDecentralisedEvaluation(const DecentralisedEvalOptions& options);

}  // namespace srmt::actor
