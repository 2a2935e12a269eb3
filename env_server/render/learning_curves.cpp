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

bool IsEpisodeMetric(const std::string& key) {
  return key == "csr" || key == "isr" || key == "soc" || key == "avg_throughput";
}

const char* TitleOf(const std::string& key) {
  for (const CurveSpec& s : kSpecs) {
    if (key == s.key) return s.title;
  }
  return nullptr;
}

void Flatten(const nlohmann::json& j, const std::string& prefix, MetricsLine& out) {
  for (const auto& [key, value] : j.items()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (value.is_object()) {
      Flatten(value, name, out);
    } else if (value.is_number()) {
      out[name] = value.get<double>();
    } else if (value.is_boolean()) {
      out[name] = value.get<bool>() ? 1.0 : 0.0;
    }
  }
}

}  // namespace

MetricsLine FlattenMetrics(const nlohmann::json& line) {
  MetricsLine out;
  Flatten(line, "", out);
  return out;
}

std::vector<MetricsLine> ReadMetricsJsonl(const std::string& path, bool strict) {
  std::ifstream in(path);
  if (!in) {
    if (strict) throw std::runtime_error(fmt::format("cannot read '{}'", path));
    return {};
  }
  std::vector<MetricsLine> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    if (text.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      if (strict) throw std::runtime_error(fmt::format("{}:{}: not a JSON object", path, number));
      continue;
    }
    lines.push_back(FlattenMetrics(j));
  }
  return lines;
}

std::span<const CurveSpec> LearningCurveSpecs() { return kSpecs; }

std::string RenderLearningCurve(std::span<const RunCurves> runs, const std::string& metric,
                                const std::string& title) {
  std::vector<ChartSeries> series;
  bool any = false;
  // Episode metrics are the learner's means over its last `episode_window` episodes: a point
  // whose window held fewer than kMinEpisodesPerPoint is not drawn (one episode made CSR jump to
  // 0 or 1), nor one with no episode at all (no value).
  const bool episode_metric = IsEpisodeMetric(metric);
  double window = 0.0;
  for (const RunCurves& run : runs) {
    ChartSeries s;
    s.label = runs.size() > 1 ? run.label : "";
    for (const MetricsLine& line : run.lines) {
      const auto x = line.find("agent_steps"), y = line.find(metric);
      if (x == line.end() || y == line.end()) continue;
      if (episode_metric) {
        if (const auto n = line.find("episodes_in_window"); n != line.end()) {
          if (n->second < kMinEpisodesPerPoint) continue;
        }
        if (const auto w = line.find("episode_window"); w != line.end()) window = w->second;
      }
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
  if (episode_metric && window > 0) {
    options.title += fmt::format(" (mean of the last {:.0f} episodes; windows under {} not drawn)",
                                 window, kMinEpisodesPerPoint);
  }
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
