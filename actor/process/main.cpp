// srmt_actor: one rollout worker process of the fleet, sending trajectories to srmt_learner
// and taking its weights over DDS.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "actor/process/actor_process.hpp"
#include "common/config/cli_flags.hpp"
#include "common/config/loader.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/cli_checks.hpp"
#include "common/util/stop_signal.hpp"

int main(int argc, char** argv) {
  CLI::App app{"SRMT actor: rollout worker over DDS (trajectories out, weights in)"};
  srmt::util::StandardCommandLine(app);
  srmt::config::ConfigFlags config_flags;
  srmt::actor::ActorProcessOptions o;
  int threads = 0;
  bool stay = false;
  std::string run_dir;
  srmt::config::AddConfigFlags(app, config_flags)->required();
  app.add_option("--experiment", o.experiment, "experiment name (default experiment.name)");
  app.add_option("--domain", o.domain_id, "DDS domain id (one per experiment, 0..232)");
  app.add_option("--profile", o.profiles_file,
                 "Fast DDS XML profiles (deploy/profiles/local.xml; default $SRMT_DDS_PROFILES)");
  app.add_option("--worker-id", o.worker_id, "this actor's worker id (unique in the fleet)")
      ->required()
      ->check(CLI::Range(0, 1 << 20));
  app.add_option("--envs", o.num_envs, "environments (default sampling.num_envs_per_worker)")
      ->check(srmt::util::CountUpTo(65536));
  app.add_option("--num-actors", o.num_actors,
                 "actors of the fleet, for the synchronous share of a batch (default "
                 "sampling.num_workers)")
      ->check(srmt::util::CountUpTo(4096));
  app.add_option("--max-env-steps", o.max_env_steps, "agent-step budget of this actor (0: none)")
      ->check(CLI::Range(0LL, 1000000000000000LL));
  app.add_option("--max-seconds", o.max_seconds, "time budget (0: none)")
      ->check(srmt::util::kNonNegativeFinite);
  app.add_option("--learner-timeout", o.learner_timeout_s,
                 "seconds without a learner status before giving up");
  app.add_option("--sync-patience", o.sync_patience_s,
                 "seconds to wait for newer weights before collecting on the current ones");
  app.add_option("--push-bound", o.push_bound_s,
                 "seconds a chunk may wait for a learner's reader (or room in a full history) "
                 "before it is dropped and counted")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--weights-relay", o.weights_relay,
                 "weights from this host's relay (docs/scale.md): forward = this actor is the "
                 "host's relay (takes them from the learner, passes them on over the loopback "
                 "interface), follow = take them from the relay; none = from the learner")
      ->check(CLI::IsMember({"none", "forward", "follow"}))
      ->capture_default_str();
  app.add_option("--relay-domain", o.relay_domain,
                 "DDS domain of the host's relay (launch-fleet.sh: the fleet's + 1); required "
                 "with --weights-relay forward or follow")
      ->check(CLI::Range(0, 232));
  app.add_flag("--stay", stay, "keep running when the learner announces it finished");
  app.add_option("--run-dir", run_dir, "folder for this actor's summary (actor-<id>.json)");
  app.add_option("--threads", threads, "threads of the model's kernels (default: as built)")
      ->check(srmt::util::CountUpTo(1024));
  app.add_option("--progress-every", o.progress_every_s, "seconds between progress lines");
  app.add_option("--dds-statistics", o.dds_statistics,
                 "publish Fast DDS statistics topics: all, or a ;-separated list (default none)");
  CLI11_PARSE(app, argc, argv);
  if (o.weights_relay != "none" && o.relay_domain < 0) {
    std::fprintf(stderr, "srmt_actor: --weights-relay %s needs --relay-domain (0..232)\n",
                 o.weights_relay.c_str());
    return 2;
  }
  // SIGINT/SIGTERM: the first stops the run as a budget does; a repeat 2 s or more later kills.
  std::atomic<bool>& stop = srmt::util::InstallStopSignals();
  std::signal(SIGPIPE, SIG_IGN);  // a closed progress pipe must not kill the run
  try {
    srmt::nn::TuneAllocator();
    if (threads > 0) srmt::nn::SetNumThreads(threads);
    o.config = srmt::config::LoadConfig(config_flags);
    o.exit_when_learner_finishes = !stay;
    o.progress = &std::cout;
    o.stop = &stop;
    const auto r = srmt::actor::RunActorProcess(o);
    std::cout << "actor " << o.worker_id << " done (" << r.reason << "): " << r.agent_steps
              << " agent-steps in " << r.seconds << " s, " << r.chunks_sent << " chunks sent, "
              << r.chunks_dropped << " dropped, " << r.episodes << " episodes, last weights v"
              << r.last_version << ", " << r.sessions << " learner session(s)\n";
    if (!run_dir.empty()) {
      std::filesystem::create_directories(run_dir);
      nlohmann::json arrivals = nlohmann::json::array();
      for (const auto& a : r.weights_arrivals)
        arrivals.push_back({a.version, a.published_ms, a.arrived_ms});
      const nlohmann::json j = {{"worker_id", o.worker_id},
                                {"reason", r.reason},
                                {"agent_steps", r.agent_steps},
                                {"seconds", r.seconds},
                                {"chunks_sent", r.chunks_sent},
                                {"chunks_dropped", r.chunks_dropped},
                                {"episodes", r.episodes},
                                {"last_version", r.last_version},
                                {"sessions", r.sessions},
                                {"started_at_ms", r.started_at_ms},
                                {"chunks_dropped_at_stop", r.chunks_dropped_at_stop},
                                {"weights_relay", o.weights_relay},
                                {"relay_fallbacks", r.relay_fallbacks},
                                {"versions_forwarded", r.versions_forwarded},
                                {"weights_arrivals", arrivals}};
      std::ofstream(std::filesystem::path(run_dir) /
                    ("actor-" + std::to_string(o.worker_id) + ".json"))
          << j.dump(2) << "\n";
    }
    if (r.last_version < 0 && r.refused_weights > 0) {
      // Weights came, none it could run: exit 3 with the reason, however it was stopped.
      std::fprintf(stderr, "srmt_actor: no weights it could run were received (%s; %s)\n",
                   r.last_refusal.c_str(), r.reason.c_str());
      return 3;
    }
    if (r.last_version < 0 && r.reason != "stopped") {
      // It never ran a policy: no learner answered, or every weights message was refused.
      std::fprintf(stderr,
                   "srmt_actor: no weights it could run were received (%s); see the warnings "
                   "above\n",
                   r.reason.c_str());
      return 3;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "srmt_actor: %s\n", e.what());
    return 1;
  }
  return 0;
}
