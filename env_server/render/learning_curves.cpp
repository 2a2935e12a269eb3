// Learning curves through RenderLineChart.
#include "env_server/render/learning_curves.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "env_server/render/line_chart.hpp"

namespace srmt::env {
namespace {

constexpr CurveSpec kSpecs[] = {
    {"csr", "CSR (training episodes)"},
    {"isr", "ISR (training episodes)"},
    {"soc", "SoC (training episodes)"},
    {"avg_throughput", "throughput (training episodes, goals/step)"},
    {"loss", "loss"},
    {"policy_loss", "policy loss"},
    {"value_loss", "value loss"},
    {"entropy", "entropy"},
    {"kl", "KL"},
    {"lr", "learning rate"},
    {"agent_steps_per_s", "agent-steps/s (mean since the start)"},
};

const char* TitleOf(const std::string& key) {
  for (const CurveSpec& s : kSpecs) {
    if (key == s.key) return s.title;
  }
  return nullptr;
}

}  // namespace

std::span<const CurveSpec> LearningCurveSpecs() { return kSpecs; }

std::string RenderLearningCurve(std::span<const RunCurves> runs, const std::string& metric,
                                const std::string& title) {
  std::vector<ChartSeries> series;
  bool any = false;
  for (const RunCurves& run : runs) {
    ChartSeries s;
    s.label = runs.size() > 1 ? run.label : "";
    for (const MetricsLine& line : run.lines) {
      const auto x = line.find("agent_steps"), y = line.find(metric);
      if (x == line.end() || y == line.end()) continue;
      s.x.push_back(x->second);
      s.y.push_back(y->second);
      any = any || std::isfinite(y->second);
    }
    series.push_back(std::move(s));
  }
  if (!any) throw std::invalid_argument(fmt::format("no run has values of '{}'", metric));
  ChartOptions options;
  options.title = title;
  options.x_label = "agent-steps";
  const char* named = TitleOf(metric);
  options.y_label = named != nullptr ? named : metric;
  if (metric == "csr" || metric == "isr") {
    options.y_min = 0.0;
    options.y_max = 1.0;
  }
  if (metric == "lr" || metric == "kl") options.y_axis = ChartAxis::kAuto;
  options.x_axis = ChartAxis::kLinear;
  return RenderLineChart(series, options);
}

int WriteLearningCurves(std::span<const RunCurves> runs, const std::string& dir) {
  std::filesystem::create_directories(dir);
  int written = 0;
  for (const CurveSpec& spec : kSpecs) {
    std::string svg;
    try {
      svg = RenderLearningCurve(runs, spec.key, spec.title);
    } catch (const std::invalid_argument&) {
      continue;  // no such values (e.g. CSR of a lifelong run): no picture
    }
    const auto path = std::filesystem::path(dir) / (std::string(spec.key) + ".svg");
    std::ofstream out(path);
    if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
    out << svg;
    ++written;
  }
  return written;
}

}  // namespace srmt::env
