// `srmt_env eval` and `srmt_env render`: baseline policies evaluated over sets, episodes drawn.
#pragma once

#include <CLI/CLI.hpp>

namespace srmt::env {

void AddEvalCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);

}  // namespace srmt::env
