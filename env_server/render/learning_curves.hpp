// Learning curves: the metrics lines of a training run (metrics.jsonl's, the metrics topic's)
// drawn against agent-steps, one SVG per metric, through RenderLineChart; several runs overlay
// with a legend (srmt_plot).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

namespace srmt::env {

// One metrics line: name -> value (agent_steps, loss, kl, lr, csr, ...).
using MetricsLine = std::map<std::string, double>;

// The numbers of one metrics line (a JSON object): nested keys joined with '.', booleans as 0/1,
// other values left out.
MetricsLine FlattenMetrics(const nlohmann::json& line);

// Every line of a metrics.jsonl. `strict`: a line that is not a JSON object throws
// std::runtime_error naming file:line; otherwise it is skipped (a run killed mid-write leaves a
// partial last line). A missing file throws when strict and gives no lines otherwise.
std::vector<MetricsLine> ReadMetricsJsonl(const std::string& path, bool strict);

// Episode-metric points (CSR, ISR, SoC, throughput) whose episode window held fewer episodes
// are not drawn.
inline constexpr int kMinEpisodesPerPoint = 20;

// The curves worth a picture, in file order: (key, axis title).
struct CurveSpec {
  const char* key;
  const char* title;
};
std::span<const CurveSpec> LearningCurveSpecs();

// One run's lines, labelled for the legend.
struct RunCurves {
  std::string label;
  std::vector<MetricsLine> lines;
};

// `metric` of every run against agent-steps; throws std::invalid_argument when no run has a
// finite value of it.
std::string RenderLearningCurve(std::span<const RunCurves> runs, const std::string& metric,
                                const std::string& title);

// <dir>/<key>.svg for every spec some line has; returns how many were written.
int WriteLearningCurves(std::span<const RunCurves> runs, const std::string& dir);

}  // namespace srmt::env
