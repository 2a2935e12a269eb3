// srmt_env: replay, benchmark, render and evaluate POGEMA-compatible environments.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <exception>

#include "common/util/cli_checks.hpp"
#include "env_server/cli/bench_command.hpp"
#include "env_server/cli/eval_command.hpp"
#include "env_server/cli/lmapf_command.hpp"
#include "env_server/cli/replay.hpp"

int main(int argc, char** argv) {
  CLI::App app{"srmt_env: the SRMT fleet grid environment (POGEMA-compatible)"};
  srmt::util::StandardCommandLine(app);
  app.require_subcommand(1);
  srmt::env::AddReplayCommand(app);
  srmt::env::AddBenchCommand(app);
  srmt::env::AddEvalCommand(app);
  srmt::env::AddRenderCommand(app);
  srmt::env::AddLmapfCommand(app);
  return srmt::util::RunProgram(app, "srmt_env", [&] {
    app.parse(argc, argv);
    return 0;
  });
}
