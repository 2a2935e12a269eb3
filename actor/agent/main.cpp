// srmt_agent: one agent's SRMT controller, a process of its own, talking to an env server.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>

#include "actor/agent/agent_process.hpp"
#include "common/util/cli_checks.hpp"
#include "common/util/stop_signal.hpp"

int main(int argc, char** argv) {
  CLI::App app{"srmt_agent: one agent's SRMT controller over DDS"};
  srmt::util::StandardCommandLine(app);
  srmt::actor::AgentProcessOptions o;
  bool single_row = false;
  app.add_option("--weights", o.weights, "SRMT checkpoint (safetensors)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--env-server", o.env_server, "the env server's --name");
  app.add_option("--env-id", o.env_id, "which of the server's environments (--envs) to act in")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--agent-id", o.agent.agent_id, "this agent's index")
      ->required()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--domain", o.domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--profile,--profiles", o.profiles,
                 "Fast DDS XML profiles (deploy/profiles/local.xml; default $SRMT_DDS_PROFILES)");
  app.add_flag("--greedy", o.agent.greedy, "argmax actions (else sampled, seeded per agent)");
  app.add_option("--seed", o.agent.seed, "action-sampling seed");
  app.add_flag("--single-row", single_row,
               "infer one row (fastest; equal to the centralised policy up to float rounding)");
  app.add_option("--central-threads", o.agent.central_threads,
                 "inference threads of the centralised run to reproduce bit for bit")
      ->check(CLI::PositiveNumber);
  app.add_option("--idle-exit-s", o.idle_exit_s,
                 "exit after this long without observations (an error when none came at all)")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-steps", o.max_steps, "exit after this many steps (0: no bound)")
      ->check(CLI::NonNegativeNumber);
  return srmt::util::RunProgram(app, "srmt_agent", [&] {
    app.parse(argc, argv);
    // Sampling unless --greedy: CLI11 flags only set true.
    o.agent.greedy = app.count("--greedy") > 0;
    o.agent.batching = single_row ? srmt::actor::AgentBatching::kSingleRow
                                  : srmt::actor::AgentBatching::kCentralised;
    // SIGINT/SIGTERM: the first stops the run as a budget does; a repeat 2 s or more later kills.
    std::atomic<bool>& stop = srmt::util::InstallStopSignals();
    const auto s = srmt::actor::RunAgentProcess(o, stop);
    fmt::print(stderr,
               "srmt_agent {}: {} steps answered, {} skipped, {} answered again, {} stale\n",
               o.agent.agent_id, s.steps, s.skipped, s.repeated, s.stale);
    return 0;
  });
}
