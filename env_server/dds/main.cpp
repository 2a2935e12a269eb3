// srmt_env_server: serves srmt_eval's instances over DDS to one agent process per agent
// (srmt_agent), prints the evaluation table and the missed steps.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <thread>

#include "common/transport/participant.hpp"
#include "common/util/cli_checks.hpp"
#include "env_server/cli/scenario.hpp"
#include "env_server/dds/serve_eval.hpp"

int main(int argc, char** argv) {
  CLI::App app{"srmt_env_server: environments served to decentralised agents over DDS"};
  srmt::util::StandardCommandLine(app);
  srmt::env::EvalSetOptions set;
  srmt::env::RemoteAgentsOptions remote;
  std::string name = "env-server", profiles, json, render, scenario, path_planner = "shortest";
  int domain = 0, deadline_ms = 2000, resend_ms = 50, wait_s = 60, num_envs = 1, linger_s = 0;
  app.add_option("--name", name, "server name the agents give as --env-server");
  app.add_option("--domain", domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--profile,--profiles", profiles,
                 "Fast DDS XML profiles (deploy/profiles/local.xml; default $SRMT_DDS_PROFILES)");
  app.add_option("--set", set.set, "'bottleneck' or a pogema-benchmark config yaml");
  app.add_option("--lengths", set.lengths, "Bottleneck corridor lengths")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seeds", set.num_seeds, "episode seeds per instance")
      ->check(CLI::PositiveNumber);
  app.add_option("--limit", set.limit, "benchmark sets: instances per group")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--scenario", scenario,
                 "serve this environment (srmt_env scenario JSON: map and any env config) "
                 "instead of --set, for --seeds episodes with seeds config.seed + 0, 1, ...")
      ->check(CLI::ExistingFile);
  app.add_option("--obs-size", set.obs_size, "the agents' model window m")
      ->check(CLI::PositiveNumber);
  auto* planner_option =
      app.add_option("--path-planner", path_planner,
                     "the path channel's planner, shortest or follower (SRMT-FlwrPlan); with "
                     "--scenario the default is the scenario's own")
          ->check(CLI::IsMember({"shortest", "follower"}))
          ->capture_default_str();
  app.add_option("--hidden-size", remote.hidden_size, "the agents' memory width H")
      ->check(CLI::PositiveNumber);
  app.add_option("--deadline-ms", deadline_ms, "per-step deadline for the agents' actions")
      ->check(CLI::PositiveNumber);
  app.add_option("--resend-ms", resend_ms,
                 "send a step input again after this long while answers are missing, then "
                 "after twice as long, ... (0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--envs", num_envs,
                 "environments served at once (env_id 0..N-1; instance i in environment i % N), "
                 "each with its own agents (srmt_agent --env-id)")
      ->check(CLI::PositiveNumber);
  app.add_option("--linger-s", linger_s,
                 "after the last episode, answer srmt_env_client requests this long")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wait-agents-s", wait_s, "how long to wait for every agent's hello")
      ->check(CLI::PositiveNumber);
  app.add_option("--json", json, "write the table as JSON");
  app.add_option("--render", render, "write every episode as an SVG animation into this folder");
  return srmt::util::RunProgram(app, "srmt_env_server", [&] {
    app.parse(argc, argv);
    remote.deadline = std::chrono::milliseconds(deadline_ms);
    set.path_planner = srmt::env::ParsePathPlanner(path_planner, "--path-planner");
    remote.resend = std::chrono::milliseconds(resend_ms);
    remote.record_actions = !render.empty();
    srmt::transport::Participant participant(
        srmt::transport::DecentralisedParticipant(profiles, domain, name));
    srmt::transport::EnvServerChannels channels(participant, name);
    // Client requests (srmt_env_client: metrics, render, reset) are answered from the log.
    srmt::env::ServingLog log;
    remote.log = &log;
    srmt::transport::EnvServerQueries queries(
        participant, name,
        [&log](const srmt::transport::ServerRequestMessage& q) { return AnswerQuery(log, q); });
    std::vector<srmt::env::EvalInstance> instances;
    if (scenario.empty()) {
      instances = srmt::env::SrmtEvalInstances(set);
    } else {
      // The agents' model sees the SRMT observation through its own window.
      const srmt::env::Scenario sc = srmt::env::LoadScenario(scenario);
      for (int k = 0; k < set.num_seeds; ++k) {
        srmt::env::EvalInstance inst{"scenario", double(k), sc.grid, sc.config, true, "", {}};
        inst.config.observation_type = srmt::env::ObservationType::kSrmt;
        inst.config.obs_radius = set.obs_size / 2;
        if (planner_option->count() > 0) inst.config.path_planner = set.path_planner;
        inst.config.seed = sc.config.seed + uint64_t(k);
        inst.config.Validate(inst.grid);
        instances.push_back(std::move(inst));
      }
    }
    fmt::print("{}: {} instances in {} environment(s), waiting for {} agents in each\n", name,
               instances.size(), std::max(1, std::min<int>(num_envs, int(instances.size()))),
               srmt::env::MaxAgents(instances));
    std::fflush(stdout);
    const auto served = srmt::env::ServeEvaluation(channels, instances, remote,
                                                   std::chrono::seconds(wait_s), num_envs);
    srmt::env::EvalContext context;
    context.policy = "decentralised agents (srmt_agent)";
    context.set = scenario.empty() ? set.set : scenario;
    context.seeds = set.num_seeds;
    fmt::print("mean and 95% CI over episodes (where n >= 2)\n");
    srmt::env::PrintTable(std::cout, served.groups, context);
    fmt::print("{}\n", srmt::env::DescribeStats(served.stats));
    if (!render.empty()) {
      const auto files = srmt::env::RenderServedEpisodes(instances, served, render);
      fmt::print("rendered {} episodes into {}\n", files.size(), render);
    }
    if (!json.empty()) {
      std::ofstream out(json);
      if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", json));
      out << srmt::env::ToJson(served.groups, context) << "\n";
    }
    if (linger_s > 0) {
      fmt::print("answering requests for {} s\n", linger_s);
      std::fflush(stdout);
      std::this_thread::sleep_for(std::chrono::seconds(linger_s));
    }
    return 0;
  });
}
