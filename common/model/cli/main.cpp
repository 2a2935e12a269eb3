// srmt_model: init, forward, vjp and bench for the SRMT model (see docs/srmt-model.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "common/model/cli/commands.hpp"
#include "common/model/config.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/cli_checks.hpp"

int main(int argc, char** argv) {
  using namespace srmt::model::cli;
  CLI::App app{"SRMT model: initialise, run, differentiate and benchmark checkpoints"};
  srmt::util::StandardCommandLine(app);
  app.require_subcommand(1);

  // Names checked as the command line is read, with the other programs' words.
  const CLI::Validator preset_name(
      [](std::string& name) {
        return srmt::model::FindPreset(name)
                   ? std::string()
                   : "unknown preset '" + name + "' (" + srmt::model::PresetNames() + ")";
      },
      "PRESET");
  const auto core_name = CLI::IsMember({"srmt", "rmt", "attention", "empty", "gru"});

  InitOptions init;
  CLI::App* ci = app.add_subcommand("init", "write freshly initialised weights");
  ci->add_option("--preset", init.preset, "bottleneck or lifelong")->check(preset_name);
  ci->add_option("--core", init.core, "srmt, rmt, attention, empty or gru")->check(core_name);
  ci->add_option("--config", init.config_json, "JSON object overriding preset fields");
  ci->add_option("--seed", init.seed, "initialisation seed");
  ci->add_option("--out", init.out, "output .safetensors")->required();

  ForwardOptions fwd;
  CLI::App* cf = app.add_subcommand("forward", "run the model on inputs from a safetensors file");
  cf->add_option("--weights", fwd.weights)->required();
  cf->add_option("--inputs", fwd.inputs)->required();
  cf->add_option("--out", fwd.out)->required();

  ForwardOptions vjp;
  CLI::App* cv = app.add_subcommand("vjp", "gradients of sum(cotangents * outputs)");
  cv->add_option("--weights", vjp.weights)->required();
  cv->add_option("--inputs", vjp.inputs)->required();
  cv->add_option("--cotangents", vjp.cotangents)->required();
  cv->add_option("--out", vjp.out)->required();

  BenchOptions bench;
  CLI::App* cb = app.add_subcommand("bench", "inference and training throughput");
  cb->add_option("--preset", bench.preset, "bottleneck or lifelong")->check(preset_name);
  cb->add_option("--core", bench.core, "srmt, rmt, attention, empty or gru")->check(core_name);
  cb->add_option("--compute", bench.compute, "fp32 or bf16: the encoder's Winograd products")
      ->check(CLI::IsMember({"fp32", "bf16"}));
  cb->add_option("--rows", bench.rows, "inference rows (default 512 / 1024)");
  cb->add_option("--minibatch", bench.minibatch, "training minibatch (default 4096 / 1024)");
  cb->add_option("--agents-per-env", bench.agents_per_env, "default 2 / 64");
  cb->add_option("--threads", bench.threads);
  cb->add_option("--seconds", bench.seconds, "minimum measuring time per figure");
  cb->add_flag("--json", bench.json);
  bool no_infer = false, no_train = false;
  cb->add_flag("--no-infer", no_infer, "skip the inference figure");
  cb->add_flag("--no-train", no_train, "skip the training figure");

  return srmt::util::RunProgram(app, "srmt_model", [&] {
    app.parse(argc, argv);
    srmt::nn::TuneAllocator();
    bench.infer = !no_infer;
    bench.train = !no_train;
    if (*ci) RunInit(init);
    if (*cf) RunForward(fwd);
    if (*cv) RunVjp(vjp);
    if (*cb) RunBench(bench);
    return 0;
  });
}
