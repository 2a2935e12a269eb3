// Replay of a scenario through the environment, printed as JSON Lines.
#include "env_server/cli/replay.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "env_server/env/environment.hpp"

namespace srmt::env {
namespace {

using json = nlohmann::ordered_json;

// The float as its shortest decimal form (0.005, not 0.004999999888).
double Shortest(float v) { return std::stod(fmt::format("{}", v)); }

json PositionsJson(const std::vector<Pos>& ps) {
  json out = json::array();
  for (Pos p : ps) out.push_back({p.r, p.c});
  return out;
}

json StateLine(int t, const Environment& env, const EnvBuffers& b, bool with_obs) {
  json line;
  line["t"] = t;
  line["positions"] = PositionsJson(env.positions());
  line["targets"] = PositionsJson(env.targets());
  json active = json::array(), rewards = json::array(), terminated = json::array(),
       truncated = json::array();
  for (int i = 0; i < env.num_agents(); ++i) {
    active.push_back(b.active[size_t(i)] != 0);
    rewards.push_back(Shortest(b.rewards[size_t(i)]));
    terminated.push_back(b.terminated[size_t(i)] != 0);
    truncated.push_back(b.truncated[size_t(i)] != 0);
  }
  line["active"] = std::move(active);
  line["rewards"] = std::move(rewards);
  line["terminated"] = std::move(terminated);
  line["truncated"] = std::move(truncated);
  if (with_obs) {
    const int m = b.window;
    json obs = json::array();
    for (int i = 0; i < env.num_agents(); ++i) {
      const auto o = b.obs(i);
      json agent = json::array();
      for (int ch = 0; ch < kObsChannels; ++ch) {
        json plane = json::array();
        for (int r = 0; r < m; ++r) {
          json row = json::array();
          for (int c = 0; c < m; ++c) row.push_back(Shortest(o[size_t((ch * m + r) * m + c)]));
          plane.push_back(std::move(row));
        }
        agent.push_back(std::move(plane));
      }
      obs.push_back(std::move(agent));
    }
    line["obs"] = std::move(obs);
  }
  return line;
}

}  // namespace

void Replay(const Scenario& scenario, const ReplayOptions& options, std::ostream& out) {
  Environment env(scenario.grid, scenario.config);
  EnvBuffers buffers(env.num_agents(), env.obs_radius());
  env.Reset(buffers.view());
  out << StateLine(0, env, buffers, options.observations).dump() << '\n';
  int t = 0;
  for (const auto& row : scenario.actions) {
    if (env.done()) break;
    env.Step(row, buffers.view());
    out << StateLine(++t, env, buffers, options.observations).dump() << '\n';
  }
  if (options.metrics) {
    const rollout::EpisodeMetrics& m = env.metrics();
    json metrics = {{"final", m.final},
                    {"steps", m.steps},
                    {"ISR", m.isr},
                    {"CSR", m.csr},
                    {"SoC", m.soc},
                    {"makespan", m.makespan},
                    {"ep_length", m.ep_length},
                    {"goals_reached", m.goals_reached},
                    {"avg_throughput", m.avg_throughput}};
    out << json{{"metrics", metrics}}.dump() << '\n';
  }
  out.flush();
}

void AddReplayCommand(CLI::App& app) {
  auto options = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Apply a scenario's action rows and print the states as JSON Lines");
  cmd->add_option("--scenario", options->scenario, "Scenario JSON (docs/srmt-env-replay.md)")
      ->required();
  cmd->add_flag("--observations", options->observations,
                "Add each agent's default observation (channel x row x col) to every line");
  cmd->add_flag("--metrics", options->metrics, "End with a line of episode metrics");
  cmd->callback([options] { Replay(LoadScenario(options->scenario), *options, std::cout); });
}

}  // namespace srmt::env
