// Evaluation metrics against a group's x (e.g. corridor length) as SVG line charts
// (line_chart.hpp), the 95% confidence interval as a band, several policies overlaid, in the
// style of the SRMT paper's Figure 4.
#pragma once

#include <span>
#include <string>

#include "env_server/eval/evaluation.hpp"

namespace srmt::env {

// One policy's groups on a chart.
struct MetricSeries {
  std::string label;  // legend entry
  std::span<const GroupResult> groups;
  bool dashed = false;  // e.g. a baseline
};

// The metric's name on an axis: "ISR", "CSR", "SoC", "makespan", "throughput (goals/step)".
// Throws std::invalid_argument naming the metrics for any other.
std::string MetricTitle(const std::string& metric);

// metric: "isr", "csr", "soc", "makespan" or "throughput"; throws std::invalid_argument
// otherwise or when no series has a group. ISR/CSR on 0..1; x logarithmic when it spans more
// than 30x, SoC and makespan too (so SoC = 3L reads as the straight line it is).
std::string RenderMetricPlot(std::span<const MetricSeries> series, const std::string& metric,
                             const std::string& title, const std::string& x_label);
// One unlabelled series.
std::string RenderMetricPlot(std::span<const GroupResult> groups, const std::string& metric,
                             const std::string& title, const std::string& x_label = "x");

}  // namespace srmt::env
