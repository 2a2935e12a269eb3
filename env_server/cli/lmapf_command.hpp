// `srmt_env lmapf`: a baseline on the POGEMA benchmark's LMAPF suite, next to the published
// methods, with the six metrics.
#pragma once

#include <CLI/CLI.hpp>

#include "env_server/benchmark/lmapf_suite.hpp"

namespace srmt::env {

// The suite's own flags (--sets, --out, --name), shared with srmt_eval.
void AddLmapfSuiteOptions(CLI::App& cmd, LmapfSuiteOptions& options);

void AddLmapfCommand(CLI::App& app);

}  // namespace srmt::env
