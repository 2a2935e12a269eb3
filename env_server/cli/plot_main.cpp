// srmt_plot: several runs or methods on one chart, with a legend.
//   srmt_plot curves RUN_DIR... [--label L ...] [--metric M ...] --out DIR
//     learning curves (metrics.jsonl of each run folder) against agent-steps, one SVG per metric;
//   srmt_plot eval TABLE.json... [--label L ...] [--baseline TABLE.json ...] --metric M --out FILE
//     evaluation tables (srmt_eval / srmt_env eval --json) against their x (corridor length or
//     agents), the 95% CI as a band, baselines dashed.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/checkpoint/run_folder_layout.hpp"
#include "common/util/cli_checks.hpp"
#include "env_server/eval/evaluation.hpp"
#include "env_server/render/learning_curves.hpp"
#include "env_server/render/metric_plot.hpp"

namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read '{}'", path.string()));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
  out << text;
}

// A run's metrics.jsonl: the file given, or in the folder given, or in its train/ or learner/
// (the folders deploy/launch-local.sh and the fleet launchers make around the run folder).
srmt::env::RunCurves ReadRun(const fs::path& dir, const std::string& label) {
  if (!fs::is_directory(dir)) {
    if (!fs::exists(dir)) throw std::runtime_error(fmt::format("no such file: '{}'", dir.string()));
    return {label, srmt::env::ReadMetricsJsonl(dir.string(), /*strict=*/true)};
  }
  const fs::path file = srmt::checkpoint::TrainingRunDir(dir) / "metrics.jsonl";
  if (fs::exists(file)) return {label, srmt::env::ReadMetricsJsonl(file.string(), true)};
  throw std::runtime_error(fmt::format(
      "no metrics.jsonl in '{}' (nor in its train/ or learner/): give a run folder of srmt_train "
      "or srmt_learner, or the metrics.jsonl itself",
      dir.string()));
}

// The label of the i-th input: --label's, else the folder's (or file's) name.
std::string LabelOf(const std::vector<std::string>& labels, size_t i, const fs::path& input) {
  if (i < labels.size()) return labels[i];
  fs::path p = input;
  if (p.filename().empty()) p = p.parent_path();
  if (fs::is_directory(p)) return p.filename().string();
  if (p.stem() == "eval" || p.stem() == "metrics") return p.parent_path().filename().string();
  return p.stem().string();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"srmt_plot: runs or methods overlaid on SVG charts, with a legend"};
  srmt::util::StandardCommandLine(app);
  app.require_subcommand(1);
  std::vector<std::string> inputs, labels, metrics, baselines;
  std::string out, x_label, title;

  auto* curves = app.add_subcommand("curves", "learning curves of run folders (metrics.jsonl)");
  curves->add_option("runs", inputs, "run folders (or metrics.jsonl files)")->required();
  curves->add_option("--label", labels, "legend entries, in the runs' order (default: names)");
  curves->add_option("--metric", metrics,
                     "metrics to draw (default every one the runs have: csr, isr, loss, kl, ...)");
  curves->add_option("--out", out, "folder for <metric>.svg")->required();

  auto* eval = app.add_subcommand("eval", "evaluation tables (srmt_eval --json) overlaid");
  eval->add_option("tables", inputs, "evaluation JSON files")->required();
  eval->add_option("--label", labels, "legend entries, in the tables' order (default: names)");
  eval->add_option("--baseline", baselines, "tables drawn dashed (e.g. shortest-path)");
  eval->add_option("--metric", metrics, "isr, csr, soc, makespan or throughput")->required();
  eval->add_option("--out", out, "the SVG file (with several metrics: a folder)")->required();
  eval->add_option("--x-label", x_label, "the x axis' title (default from the tables' set)");
  eval->add_option("--title", title, "the chart's title");

  return srmt::util::RunProgram(app, "srmt_plot", [&] {
    app.parse(argc, argv);
    if (curves->parsed()) {
      std::vector<srmt::env::RunCurves> runs;
      for (size_t i = 0; i < inputs.size(); ++i) {
        runs.push_back(ReadRun(inputs[i], LabelOf(labels, i, inputs[i])));
      }
      if (metrics.empty()) {
        const int n = srmt::env::WriteLearningCurves(runs, out);
        fmt::print("wrote {} charts into {}\n", n, out);
        return n > 0 ? 0 : 1;
      }
      for (const auto& m : metrics) {
        WriteText(fs::path(out) / (m + ".svg"), srmt::env::RenderLearningCurve(runs, m, m));
      }
      fmt::print("wrote {} charts into {}\n", metrics.size(), out);
      return 0;
    }
    std::vector<std::vector<srmt::env::GroupResult>> tables;
    std::vector<srmt::env::MetricSeries> series;
    std::string set;
    std::vector<std::string> all = inputs;
    all.insert(all.end(), baselines.begin(), baselines.end());
    tables.reserve(all.size());
    for (const auto& path : all) {
      srmt::env::EvalContext context;
      tables.push_back(srmt::env::GroupsFromJson(ReadText(path), path, &context));
      if (set.empty()) set = context.set;
    }
    for (size_t i = 0; i < all.size(); ++i) {
      const bool baseline = i >= inputs.size();
      const std::string label = baseline ? LabelOf({}, 0, all[i]) : LabelOf(labels, i, all[i]);
      series.push_back({label, tables[i], baseline});
    }
    if (x_label.empty()) {
      x_label = set.rfind("bottleneck", 0) == 0 ? "corridor length L" : "agents";
    }
    for (const auto& m : metrics) {
      const fs::path file = metrics.size() == 1 ? fs::path(out) : fs::path(out) / (m + ".svg");
      const std::string t =
          title.empty() ? srmt::env::MetricTitle(m) + (set.empty() ? "" : " on " + set) : title;
      WriteText(file, srmt::env::RenderMetricPlot(series, m, t, x_label));
      fmt::print("wrote {}\n", file.string());
    }
    return 0;
  });
}
