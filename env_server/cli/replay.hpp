// The `srmt_env replay` subcommand: apply a scenario's action rows and print one JSON line per
// state (docs/srmt-env-replay.md).
#pragma once

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>

#include "env_server/cli/scenario.hpp"

namespace srmt::env {

struct ReplayOptions {
  std::string scenario;       // path of the scenario JSON
  bool observations = false;  // add "obs" (per agent, channel x row x col) to every line
  bool metrics = false;       // end with a {"metrics": ...} line
};

// Writes the JSON Lines of a replay: one after reset ("t": 0), one per applied action row; stops
// when the rows run out or the episode ends. Throws std::invalid_argument on bad scenarios.
void Replay(const Scenario& scenario, const ReplayOptions& options, std::ostream& out);

// Registers `replay` on the srmt_env command line; its callback loads and replays the scenario
// to stdout.
void AddReplayCommand(CLI::App& app);

}  // namespace srmt::env
