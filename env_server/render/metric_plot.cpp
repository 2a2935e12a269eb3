// A small, dependency-free SVG chart writer.
#include "env_server/render/metric_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace srmt::env {
namespace {

const MeanCi& Pick(const GroupResult& g, const std::string& metric) {
  if (metric == "isr") return g.isr;
  if (metric == "csr") return g.csr;
  if (metric == "soc") return g.soc;
  if (metric == "makespan") return g.makespan;
  if (metric == "throughput") return g.throughput;
  throw std::invalid_argument(
      fmt::format("plot: unknown metric '{}' (isr, csr, soc, makespan, throughput)", metric));
}

}  // namespace

std::string RenderMetricPlot(std::span<const GroupResult> groups, const std::string& metric,
                             const std::string& title) {
  if (groups.empty()) throw std::invalid_argument("plot: no groups to draw");
  std::vector<const GroupResult*> pts;
  for (const auto& g : groups) pts.push_back(&g);
  std::sort(pts.begin(), pts.end(), [](auto* a, auto* b) { return a->x < b->x; });
  double xmin = pts.front()->x, xmax = pts.back()->x;
  const bool log_x = xmin > 0 && xmax / xmin > 30.0;
  double ymin = 0.0, ymax = 0.0;
  for (auto* g : pts) {
    const MeanCi& m = Pick(*g, metric);
    ymax = std::max(ymax, m.mean + m.ci95);
    ymin = std::min(ymin, m.mean - m.ci95);
  }
  if (metric == "isr" || metric == "csr") {
    ymin = 0.0;
    ymax = 1.0;
  }
  if (ymax <= ymin) ymax = ymin + 1.0;
  const double w = 640, h = 400, left = 70, right = 20, top = 40, bottom = 50;
  auto fx = [&](double x) {
    const double a = log_x ? std::log10(x) : x;
    const double lo = log_x ? std::log10(xmin) : xmin;
    const double hi = log_x ? std::log10(xmax) : xmax;
    return left + (hi > lo ? (a - lo) / (hi - lo) : 0.5) * (w - left - right);
  };
  auto fy = [&](double y) { return top + (1.0 - (y - ymin) / (ymax - ymin)) * (h - top - bottom); };

  std::string s = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif">)"
      "\n<rect width=\"{}\" height=\"{}\" fill=\"white\"/>\n",
      w, h, w, h);
  s += fmt::format(R"(<text x="{}" y="24" font-size="16" text-anchor="middle">{}</text>)"
                   "\n",
                   w / 2, title);
  // Axes, ticks and labels.
  s += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="black"/>)"
                   R"(<line x1="{0}" y1="{3}" x2="{0}" y2="{1}" stroke="black"/>)"
                   "\n",
                   left, h - bottom, w - right, top);
  for (int i = 0; i <= 4; ++i) {
    const double y = ymin + (ymax - ymin) * i / 4.0;
    s += fmt::format(R"(<text x="{}" y="{:.1f}" font-size="11" text-anchor="end">{:.3g}</text>)"
                     R"(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#ddd"/>)"
                     "\n",
                     left - 6, fy(y) + 4, y, left, fy(y), w - right, fy(y));
  }
  for (auto* g : pts) {
    s += fmt::format(R"(<text x="{:.1f}" y="{}" font-size="9" text-anchor="middle">{:g}</text>)",
                     fx(g->x), h - bottom + 14, g->x);
  }
  s += fmt::format(R"(<text x="{}" y="{}" font-size="12" text-anchor="middle">{}</text>)"
                   "\n",
                   w / 2, h - 12, log_x ? "x (log scale)" : "x");
  // The 95% band, then the mean line and points.
  std::string band, line;
  for (auto* g : pts) {
    const MeanCi& m = Pick(*g, metric);
    band += fmt::format("{:.1f},{:.1f} ", fx(g->x), fy(m.mean + m.ci95));
  }
  for (auto it = pts.rbegin(); it != pts.rend(); ++it) {
    const MeanCi& m = Pick(**it, metric);
    band += fmt::format("{:.1f},{:.1f} ", fx((*it)->x), fy(m.mean - m.ci95));
  }
  for (auto* g : pts) line += fmt::format("{:.1f},{:.1f} ", fx(g->x), fy(Pick(*g, metric).mean));
  s += fmt::format(R"(<polygon points="{}" fill="#3c8dc1" fill-opacity="0.2" stroke="none"/>)"
                   "\n",
                   band);
  s += fmt::format(R"(<polyline points="{}" fill="none" stroke="#3c8dc1" stroke-width="2"/>)"
                   "\n",
                   line);
  for (auto* g : pts) {
    s += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2.5" fill="#3c8dc1"/>)", fx(g->x),
                     fy(Pick(*g, metric).mean));
  }
  s += "\n</svg>\n";
  return s;
}

}  // namespace srmt::env
