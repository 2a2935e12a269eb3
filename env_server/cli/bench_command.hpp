// `srmt_env bench`: agent-steps per second of the environment with random actions.
#pragma once

#include <CLI/CLI.hpp>

namespace srmt::env {

void AddBenchCommand(CLI::App& app);

}  // namespace srmt::env
