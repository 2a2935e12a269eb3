// srmt_eval: a trained SRMT checkpoint or a baseline on the Bottleneck lengths or a benchmark
// set; metrics with 95% confidence intervals as a table, CSV/JSON and SVG plots.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include "actor/eval/decentralised_eval.hpp"
#include "actor/eval/policy_eval.hpp"
#include "common/checkpoint/run_folder_layout.hpp"
#include "common/util/cli_checks.hpp"
#include "common/util/data_dir.hpp"
#include "env_server/cli/lmapf_command.hpp"
#include "env_server/env/policies.hpp"
#include "env_server/render/metric_plot.hpp"

namespace {

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
  out << text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"srmt_eval: evaluate an SRMT checkpoint (or a baseline policy)"};
  srmt::util::StandardCommandLine(app);
  srmt::actor::PolicyEvalOptions o;
  std::string csv, json, plot_dir;
  auto* ckpt = app.add_option("--checkpoint", o.checkpoint,
                              "SRMT weights (safetensors), or a finished run folder (its "
                              "final.safetensors; runs/<name>/ of the launchers too)")
                   ->check(CLI::ExistingPath);
  app.add_option("--policy", o.baseline,
                 "a baseline instead: shortest-path, random, pibt or follower-planner")
      ->check(CLI::IsMember(srmt::env::BaselinePolicyNames()))
      ->excludes(ckpt);
  app.add_option("--set", o.set, "'bottleneck' or a pogema-benchmark config yaml");
  app.add_option("--lengths", o.lengths, "Bottleneck corridor lengths (default 3..50, 100..1000)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seeds", o.num_seeds, "episode seeds per instance")->check(CLI::PositiveNumber);
  app.add_option("--limit", o.limit, "benchmark sets: at most this many instances per group")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", o.num_threads, "evaluation threads")->check(CLI::PositiveNumber);
  auto* greedy = app.add_flag("--greedy", o.greedy, "argmax actions instead of sampling");
  app.add_option("--temperature", o.temperature,
                 "sample from softmax(logits / T): 1 the policy as trained, below 1 sharper")
      ->check(CLI::Range(0.01, 100.0))
      ->excludes(greedy)
      ->capture_default_str();
  app.add_option("--path-planner", o.path_planner,
                 "checkpoints: the path channel's planner, shortest or follower (SRMT-FlwrPlan)")
      ->check(CLI::IsMember({"shortest", "follower"}))
      ->capture_default_str();
  app.add_flag("--shield", o.shield, "checkpoints: CS-PIBT plans, policy's action first")
      ->excludes("--policy");
  app.add_option("--seed", o.seed, "action-sampling seed");
  app.add_option("--csv", csv, "write the table as CSV");
  app.add_option("--json", json, "write the table as JSON");
  app.add_option("--plot", plot_dir, "write ISR, CSR and SoC plots (SVG) into this folder");
  srmt::actor::DecentralisedEvalOptions d;
  bool decentralised = false;
  app.add_flag("--decentralised", decentralised,
               "an env server here and one srmt_agent process per agent (DDS)");
  app.add_option("--deadline-ms", d.deadline_ms, "--decentralised: per-step action deadline")
      ->check(CLI::PositiveNumber);
  app.add_option("--resend-ms", d.resend_ms,
                 "--decentralised: send a step input again after this long while answers are "
                 "missing (doubling; 0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--envs", d.num_envs,
                 "--decentralised: environments served at once, each with its own agents")
      ->check(CLI::PositiveNumber);
  app.add_option("--agent-binary", d.agent_binary, "--decentralised: the srmt_agent program");
  app.add_flag("--single-row", d.single_row, "--decentralised: agents infer one row each");
  std::string suite;
  srmt::env::LmapfSuiteOptions suite_options;
  suite_options.out_dir = "runs/lmapf";
  app.add_option("--suite", suite, "'lmapf': the POGEMA benchmark's LMAPF suite instead of --set")
      ->check(CLI::IsMember({"lmapf"}));
  auto* suite_group = app.add_option_group("LMAPF suite", "with --suite lmapf");
  srmt::env::AddLmapfSuiteOptions(*suite_group, suite_options);
  return srmt::util::RunProgram(app, "srmt_eval", [&] {
    app.parse(argc, argv);
    if (!o.checkpoint.empty())
      o.checkpoint = srmt::checkpoint::FinalWeightsOf(o.checkpoint).string();
    if (!suite.empty()) {
      if (decentralised) throw std::invalid_argument("--suite runs centralised only");
      suite_options.data_dir = srmt::util::DataDir();
      srmt::actor::EvaluateLmapfSuite(o, suite_options, std::cout);
      fmt::print("wrote {}\n", suite_options.out_dir.string());
      return 0;
    }
    std::string served_stats;
    std::vector<srmt::env::GroupResult> groups;
    if (decentralised) {
      if (o.shield)
        throw std::invalid_argument("--shield plans all agents at once: centralised only");
      d.eval = o;
      auto r = srmt::actor::RunDecentralisedEvaluation(d);
      groups = std::move(r.served.groups);
      served_stats = srmt::env::DescribeStats(r.served.stats);
    } else {
      groups = srmt::actor::EvaluatePolicy(o);
    }
    srmt::env::EvalContext context = srmt::actor::PolicyEvalContext(o);
    if (decentralised) {
      context.extra += (context.extra.empty() ? "" : ", ") + std::string("decentralised");
    }
    fmt::print("mean and 95% CI over episodes (where n >= 2)\n");
    srmt::env::PrintTable(std::cout, groups, context);
    if (!served_stats.empty()) fmt::print("decentralised: {}\n", served_stats);
    if (!csv.empty()) {
      std::ofstream out(csv);
      if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", csv));
      srmt::env::WriteCsv(out, groups, context);
    }
    if (!json.empty()) WriteText(json, srmt::env::ToJson(groups, context) + "\n");
    if (!plot_dir.empty()) {
      // The policy, and shortest-path on the same instances beside it (dashed).
      std::vector<srmt::env::GroupResult> baseline;
      if (o.baseline != "shortest-path") {
        srmt::actor::PolicyEvalOptions b = o;
        b.checkpoint.clear();
        b.baseline = "shortest-path";
        baseline = srmt::actor::EvaluatePolicy(b);
      }
      const std::string name = o.checkpoint.empty() ? o.baseline : "SRMT";
      std::vector<srmt::env::MetricSeries> series = {{name, groups, false}};
      if (!baseline.empty()) series.push_back({"shortest-path", baseline, true});
      const bool lifelong = !groups.empty() && groups.front().lifelong;
      const std::string x_label = o.set == "bottleneck" ? "corridor length L" : "agents";
      std::filesystem::create_directories(plot_dir);
      for (const char* metric : lifelong ? std::vector<const char*>{"throughput"}
                                         : std::vector<const char*>{"isr", "csr", "soc"}) {
        WriteText(std::filesystem::path(plot_dir) / (std::string(metric) + ".svg"),
                  srmt::env::RenderMetricPlot(
                      series, metric,
                      fmt::format("{} on {}", srmt::env::MetricTitle(metric), o.set), x_label));
      }
    }
    return 0;
  });
}
