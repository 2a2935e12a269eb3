// Decentralised step latency: observations out -> every agent's action in, measured by the env
// server, with one srmt_agent process per agent on this host. 2 agents: the Bottleneck task;
// 16 and 64: the first random map of 01-random-mapf.yaml with that many agents. The model is
// the bottleneck preset (randomly initialised; latency does not depend on the weights).
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>

#include "actor/eval/decentralised_eval.hpp"
#include "common/model/checkpoint.hpp"
#include "common/util/cli_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bench_decentralised: per-step latency of decentralised agents"};
  srmt::util::StandardCommandLine(app);
  std::vector<int> counts = {2, 16, 64};
  std::string agent_binary, profiles;
  bool single_row = false;
  int lengths = 30;
  int repeat = 1;
  app.add_option("--agents", counts, "agent process counts (2, 8, 16, 24, 32, 48, 64)");
  app.add_option("--agent-binary", agent_binary, "srmt_agent")->required();
  app.add_option("--profile,--profiles", profiles,
                 "Fast DDS XML profiles (deploy/profiles/local.xml)")
      ->required();
  app.add_option("--length", lengths, "Bottleneck corridor length for the 2-agent case");
  app.add_option("--repeat", repeat, "episodes per agent count (the same instance again)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--single-row", single_row, "agents infer one row (not bit-exact batching)");
  CLI11_PARSE(app, argc, argv);
  const auto ckpt = std::filesystem::temp_directory_path() /
                    fmt::format("bench_decentralised_{}.safetensors", ::getpid());
  srmt::model::SrmtModel<float> m(srmt::model::Preset("bottleneck"));
  m.InitWeights(7);
  srmt::model::SaveCheckpoint(m, ckpt.string());
  fmt::print(
      "agents | instance | steps | median us | p90 us | max us | first step us | missed | resent | "
      "batching\n");
  for (int n : counts) {
    srmt::actor::DecentralisedEvalOptions d;
    d.eval.checkpoint = ckpt.string();
    d.eval.greedy = true;
    d.agent_binary = agent_binary;
    d.profiles = profiles;
    d.single_row = single_row;
    d.deadline_ms = 5000;
    std::string what;
    if (n == 2) {
      d.instances = srmt::env::SrmtEvalInstances({.lengths = {lengths}, .num_seeds = 1});
      what = fmt::format("bottleneck L={}", lengths);
    } else {
      for (auto& inst : srmt::env::SrmtEvalInstances(
               {.set = std::string(SRMT_DEFAULT_DATA_DIR) + "/pogema-benchmark/01-random-mapf.yaml",
              .lengths = {},
              .num_seeds = 1,
              .limit = 1})) {
        if (inst.config.ResolvedNumAgents() == n) d.instances.push_back(std::move(inst));
      }
      what = "01-random-mapf map 0";
    }
    const auto one = d.instances;
    for (int r = 1; r < repeat; ++r) d.instances.insert(d.instances.end(), one.begin(), one.end());
    if (d.instances.empty()) {
      fmt::print("{} agents: no instance\n", n);
      continue;
    }
    const auto r = srmt::actor::RunDecentralisedEvaluation(d);
    auto v = r.served.stats.step_latency_us;
    // Step 0 also waits for the last discovery matches (and the agents' first-step probe);
    // it is reported on its own, the figures are over the steps after it.
    const double first = v.empty() ? 0 : v.front();
    if (!v.empty()) v.erase(v.begin());
    std::sort(v.begin(), v.end());
    if (v.empty()) v.push_back(0);
    fmt::print("{} | {} | {} | {:.0f} | {:.0f} | {:.0f} | {:.0f} | {} | {} | {}\n", n, what,
               r.served.stats.steps, v[v.size() / 2], v[v.size() * 9 / 10], v.back(), first,
               r.served.stats.missed, r.served.stats.resent,
               single_row ? "single row" : "centralised batch");
    std::fflush(stdout);
  }
  std::filesystem::remove(ckpt);
  return 0;
}
