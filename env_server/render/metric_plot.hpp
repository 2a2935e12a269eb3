// SVG line plots of evaluation metrics against a group's x (e.g. corridor length), with the
// 95% confidence interval as a band, in the style of the SRMT paper's Figure 4.
#pragma once

#include <span>
#include <string>

#include "env_server/eval/evaluation.hpp"

namespace srmt::env {

// metric: "isr", "csr", "soc", "makespan" or "throughput"; throws std::invalid_argument
// otherwise or when `groups` is empty. The x axis is logarithmic when x spans more than 30x.
std::string RenderMetricPlot(std::span<const GroupResult> groups, const std::string& metric,
                             const std::string& title);

}  // namespace srmt::env
