// RenderMetricPlot: groups sorted by x, mean and 95% band per series, through RenderLineChart.
#include "env_server/render/metric_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "env_server/render/line_chart.hpp"

namespace srmt::env {
namespace {

const MeanCi& Pick(const GroupResult& g, const std::string& metric) {
  if (metric == "isr") return g.isr;
  if (metric == "csr") return g.csr;
  if (metric == "soc") return g.soc;
  if (metric == "makespan") return g.makespan;
  return g.throughput;
}

}  // namespace

std::string MetricTitle(const std::string& metric) {
  if (metric == "isr") return "ISR";
  if (metric == "csr") return "CSR";
  if (metric == "soc") return "SoC";
  if (metric == "makespan") return "makespan";
  if (metric == "throughput") return "throughput (goals/step)";
  throw std::invalid_argument(
      fmt::format("plot: unknown metric '{}' (isr, csr, soc, makespan, throughput)", metric));
}

std::string RenderMetricPlot(std::span<const MetricSeries> series, const std::string& metric,
                             const std::string& title, const std::string& x_label) {
  ChartOptions options;
  options.title = title;
  options.x_label = x_label;
  options.y_label = MetricTitle(metric);
  if (metric == "isr" || metric == "csr") {
    options.y_min = 0.0;
    options.y_max = 1.0;
  }
  if (metric == "soc" || metric == "makespan") options.y_axis = ChartAxis::kAuto;
  std::vector<ChartSeries> chart;
  for (const MetricSeries& s : series) {
    std::vector<const GroupResult*> pts;
    for (const auto& g : s.groups) pts.push_back(&g);
    if (pts.empty()) continue;
    std::sort(pts.begin(), pts.end(), [](auto* a, auto* b) { return a->x < b->x; });
    ChartSeries c;
    c.label = s.label;
    c.dashed = s.dashed;
    bool band = false;
    for (auto* g : pts) band = band || Pick(*g, metric).n >= 2;
    for (auto* g : pts) {
      const MeanCi& m = Pick(*g, metric);
      c.x.push_back(g->x);
      c.y.push_back(m.mean);
      if (band && metric == "csr" && !g->lifelong) {  // a success rate: its Wilson interval
        c.low.push_back(g->csr_wilson.lo);
        c.high.push_back(g->csr_wilson.hi);
      } else if (band) {
        c.low.push_back(m.mean - m.ci95);
        c.high.push_back(m.mean + m.ci95);
      }
    }
    chart.push_back(std::move(c));
  }
  if (chart.empty()) throw std::invalid_argument("plot: no groups to draw");
  return RenderLineChart(chart, options);
}

std::string RenderMetricPlot(std::span<const GroupResult> groups, const std::string& metric,
                             const std::string& title, const std::string& x_label) {
  const MetricSeries one{"", groups, false};
  return RenderMetricPlot(std::span<const MetricSeries>(&one, 1), metric, title, x_label);
}

}  // namespace srmt::env
