// The radar chart writer.
#include "env_server/render/radar_chart.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "env_server/render/svg_text.hpp"

namespace srmt::env {
namespace {

constexpr const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
                                    "#000000", "#aa3377", "#4477aa", "#228833"};

}  // namespace

std::string RenderRadarChart(std::span<const std::string> axes,
                             std::span<const std::string> methods,
                             const std::map<std::string, std::map<std::string, double>>& value,
                             const std::string& title, std::span<const std::string> dashed) {
  const double width = 760, legend_rows = std::ceil(double(methods.size()) / 4.0);
  const double top = 60 + 22 * legend_rows, radius = 230;
  const double cx = width / 2, cy = top + radius + 60, height = cy + radius + 70;
  const size_t k = axes.size();
  auto point = [&](size_t axis, double v) {
    const double a = 2.0 * std::numbers::pi * double(axis) / double(std::max<size_t>(1, k));
    return std::pair{cx + radius * v * std::cos(a), cy - radius * v * std::sin(a)};
  };
  std::string s = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" )"
      R"(font-family="sans-serif" font-size="13">)"
      "\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      R"(<text x="{2}" y="28" text-anchor="middle" font-size="17">{3}</text>)"
      "\n",
      width, height, cx, EscapeXml(title));
  // Rings and their labels (x100), spokes and axis names.
  for (int ring = 1; ring <= 5; ++ring) {
    const double v = ring / 5.0;
    std::string pts;
    for (size_t a = 0; a <= 96; ++a) {
      const double t = 2.0 * std::numbers::pi * double(a) / 96.0;
      pts += fmt::format("{:.1f},{:.1f} ", cx + radius * v * std::cos(t),
                         cy - radius * v * std::sin(t));
    }
    s += fmt::format(R"(<polyline points="{}" fill="none" stroke="#ccc"/>)", pts) + "\n";
    const double t = std::numbers::pi / 6;
    s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" fill="#888" font-size="11">{}</text>)",
                     cx + radius * v * std::cos(t) + 3, cy - radius * v * std::sin(t), ring * 20) +
         "\n";
  }
  for (size_t a = 0; a < k; ++a) {
    const auto [x, y] = point(a, 1.0);
    s += fmt::format(R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#ccc"/>)", cx,
                     cy, x, y) +
         "\n";
    const auto [lx, ly] = point(a, 1.13);
    const char* anchor = std::abs(lx - cx) < 5 ? "middle" : (lx > cx ? "start" : "end");
    s += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" text-anchor="{}" font-weight="bold">{}</text>)",
                     lx, ly + 4, anchor, EscapeXml(axes[a])) +
         "\n";
  }
  // One closed line per method, and its legend entry.
  for (size_t m = 0; m < methods.size(); ++m) {
    const std::string& method = methods[m];
    const char* colour = kColours[m % std::size(kColours)];
    const bool dash = std::find(dashed.begin(), dashed.end(), method) != dashed.end();
    std::string pts, marks, missing;
    for (size_t a = 0; a <= k; ++a) {
      const size_t axis = a % k;
      double v = 0.0;
      auto it = value.find(axes[axis]);
      if (it != value.end() && it->second.count(method)) {
        v = std::clamp(it->second.at(method), 0.0, 1.0);
      } else if (a < k) {
        missing += (missing.empty() ? "" : ", ") + axes[axis];
      }
      const auto [x, y] = point(axis, v);
      pts += fmt::format("{:.1f},{:.1f} ", x, y);
      if (a < k) {
        marks += fmt::format(
            R"(<circle cx="{:.1f}" cy="{:.1f}" r="3" fill="{}"><title>{} {}: {:.1f}</title></circle>)",
            x, y, colour, EscapeXml(method), EscapeXml(axes[axis]), 100 * v);
      }
    }
    s +=
        fmt::format(
            R"(<g><title>{}{}</title><polyline points="{}" fill="none" stroke="{}" stroke-width="2"{}/>{}</g>)",
            EscapeXml(method), missing.empty() ? "" : " (n/a: " + EscapeXml(missing) + ")", pts,
            colour, dash ? R"( stroke-dasharray="6,4")" : "", marks) +
        "\n";
    const double lx = 40 + double(m % 4) * 175, ly = 52 + 22 * double(m / 4);
    s += fmt::format(
        R"(<line x1="{:.0f}" y1="{:.0f}" x2="{:.0f}" y2="{:.0f}" stroke="{}" stroke-width="3"{}/>)",
        lx, ly, lx + 24, ly, colour, dash ? R"( stroke-dasharray="6,4")" : "");
    s += fmt::format(R"(<text x="{:.0f}" y="{:.0f}">{}</text>)", lx + 30, ly + 4,
                     EscapeXml(method)) +
         "\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace srmt::env
