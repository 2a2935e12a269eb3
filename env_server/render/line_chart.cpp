// RenderLineChart: plot area, grid and ticks, bands, lines, legend.
#include "env_server/render/line_chart.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "env_server/render/svg_text.hpp"

namespace srmt::env {
namespace {

constexpr double kWidth = 720, kHeight = 440, kLeft = 78, kRight = 24, kTop = 44, kBottom = 58;
// A palette readable in print and by most colour-blind readers (Okabe-Ito).
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#000000", "#F0E442"};

bool WantLog(ChartAxis axis, double lo, double hi) {
  if (axis == ChartAxis::kLog) return true;
  if (axis == ChartAxis::kLinear) return false;
  return lo > 0 && hi / lo > 30.0;
}

struct Scale {
  double lo, hi;
  bool log;
  double a, b;  // pixel range
  double operator()(double v) const {
    const double t = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                         : (v - lo) / (hi - lo);
    return a + t * (b - a);
  }
};

}  // namespace

std::string TickLabel(double v) {
  const double a = std::abs(v);
  if (a == 0) return "0";
  auto trim = [](std::string s) {
    if (s.find('.') != std::string::npos) {
      while (s.back() == '0') s.pop_back();
      if (s.back() == '.') s.pop_back();
    }
    return s;
  };
  if (a >= 1e9) return trim(fmt::format("{:.2f}", v / 1e9)) + "G";
  if (a >= 1e6) return trim(fmt::format("{:.2f}", v / 1e6)) + "M";
  if (a >= 1e4) return trim(fmt::format("{:.2f}", v / 1e3)) + "k";
  if (a >= 1) return trim(fmt::format("{:.2f}", v));
  if (a >= 1e-3) return trim(fmt::format("{:.4f}", v));
  return fmt::format("{:.1e}", v);
}

std::vector<double> Ticks(double lo, double hi, bool log_axis) {
  std::vector<double> out;
  if (!(hi > lo)) return {lo};
  if (log_axis) {
    const int d0 = int(std::floor(std::log10(lo))), d1 = int(std::ceil(std::log10(hi)));
    const bool fine = d1 - d0 <= 3;
    for (int d = d0; d <= d1; ++d) {
      for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
        const double v = m * std::pow(10.0, d);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push_back(v);
      }
    }
    if (out.size() < 2) out = {lo, hi};
    return out;
  }
  const double raw = (hi - lo) / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1) {
    // Through 12 significant digits, so 3 x 0.2 is 0.6 and not 0.6000000000000001.
    out.push_back(k == 0 ? 0.0 : std::stod(fmt::format("{:.12g}", k * step)));
  }
  return out;
}

namespace {

// The ranges and scales of a chart: the finite points of every series (and bands), widened
// as the options and an empty range ask.
struct ChartFrame {
  double xlo, xhi, ylo, yhi;
  bool log_x, log_y;
  Scale sx, sy;
};

ChartFrame FrameOf(std::span<const ChartSeries> series, const ChartOptions& options) {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const ChartSeries& s : series) {
    if (s.y.size() != s.x.size() || (!s.low.empty() && s.low.size() != s.x.size()) ||
        s.low.size() != s.high.size()) {
      throw std::invalid_argument(
          fmt::format("chart: series '{}' has x, y and band of different "
                      "lengths",
                      s.label));
    }
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      const double lo = s.low.empty() ? s.y[i] : s.low[i], hi = s.high.empty() ? s.y[i] : s.high[i];
      ylo = std::min({ylo, s.y[i], lo});
      yhi = std::max({yhi, s.y[i], hi});
    }
  }
  if (!std::isfinite(xlo)) throw std::invalid_argument("chart: no finite point to draw");
  const bool log_x = WantLog(options.x_axis, xlo, xhi);
  bool log_y = WantLog(options.y_axis, ylo, yhi);
  if (!std::isnan(options.y_min)) ylo = options.y_min;
  if (!std::isnan(options.y_max)) yhi = options.y_max;
  if (log_y && ylo <= 0) log_y = false;
  if (!log_y && std::isnan(options.y_min)) {
    // Rates and counts read best from zero when the data sit near it.
    if (ylo > 0 && ylo < 0.5 * yhi) ylo = 0;
    if (yhi < 0 && yhi > 0.5 * ylo) yhi = 0;
  }
  if (xhi <= xlo) {
    xlo -= log_x ? xlo / 2 : 1;
    xhi += log_x ? xhi : 1;
  }
  if (yhi <= ylo) {
    const double pad = ylo == 0 ? 1.0 : std::abs(ylo) * 0.1;
    ylo -= log_y ? 0 : pad;
    yhi += pad;
  }
  if (!log_y && std::isnan(options.y_max)) yhi += (yhi - ylo) * 0.04;  // room above the top line
  return {xlo,
          xhi,
          ylo,
          yhi,
          log_x,
          log_y,
          Scale{xlo, xhi, log_x, kLeft, kWidth - kRight},
          Scale{ylo, yhi, log_y, kHeight - kBottom, kTop}};
}

// The SVG's head, title, grid, ticks, plot frame and axis titles.
void AppendAxes(std::string& s, const ChartFrame& f, const ChartOptions& options) {
  const auto& [xlo, xhi, ylo, yhi, log_x, log_y, sx, sy] = f;
  s = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" )"
      R"(font-family="sans-serif">)"
      "\n<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
      kWidth, kHeight);
  s += fmt::format(R"(<text x="{}" y="26" font-size="16" text-anchor="middle">{}</text>)"
                   "\n",
                   kWidth / 2, EscapeXml(options.title));
  // Grid and ticks.
  for (double v : Ticks(ylo, yhi, log_y)) {
    const double y = sy(v);
    s += fmt::format(R"(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#e3e3e3"/>)"
                     R"(<text x="{}" y="{:.1f}" font-size="12" text-anchor="end">{}</text>)"
                     "\n",
                     kLeft, y, kWidth - kRight, y, kLeft - 6, y + 4, TickLabel(v));
  }
  const auto xticks = Ticks(xlo, xhi, log_x);
  // At most ~10 labels: every k-th tick when they would crowd.
  const size_t every = std::max<size_t>(1, (xticks.size() + 9) / 10);
  for (size_t i = 0; i < xticks.size(); ++i) {
    const double x = sx(xticks[i]);
    s += fmt::format(R"(<line x1="{0:.1f}" y1="{1}" x2="{0:.1f}" y2="{2}" stroke="#e3e3e3"/>)", x,
                     kTop, kHeight - kBottom);
    if (i % every == 0) {
      s += fmt::format(R"(<text x="{:.1f}" y="{}" font-size="12" text-anchor="middle">{}</text>)",
                       x, kHeight - kBottom + 16, TickLabel(xticks[i]));
    }
    s += "\n";
  }
  s += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black"/>)"
                   "\n",
                   kLeft, kTop, kWidth - kLeft - kRight, kHeight - kTop - kBottom);
  s += fmt::format(R"(<text x="{}" y="{}" font-size="13" text-anchor="middle">{}{}</text>)"
                   "\n",
                   (kLeft + kWidth - kRight) / 2, kHeight - 14, EscapeXml(options.x_label),
                   log_x ? " (log scale)" : "");
  s += fmt::format(
      R"svg(<text x="18" y="{0}" font-size="13" text-anchor="middle" transform="rotate(-90 18 {0})">{1}{2}</text>)svg"
      "\n",
      (kTop + kHeight - kBottom) / 2, EscapeXml(options.y_label), log_y ? " (log scale)" : "");
}

// Every series' band, then its line and markers.
void AppendSeries(std::string& s, std::span<const ChartSeries> series, const ChartFrame& f) {
  const double ylo = f.ylo, yhi = f.yhi;
  const bool log_y = f.log_y;
  const Scale &sx = f.sx, &sy = f.sy;
  // Bands under the lines, then the lines.
  const size_t nc = sizeof(kColours) / sizeof(kColours[0]);
  for (size_t k = 0; k < series.size(); ++k) {
    const ChartSeries& c = series[k];
    if (c.low.empty()) continue;
    std::string pts;
    for (size_t i = 0; i < c.x.size(); ++i) {
      if (std::isfinite(c.high[i]))
        pts += fmt::format("{:.1f},{:.1f} ", sx(c.x[i]), sy(std::clamp(c.high[i], ylo, yhi)));
    }
    for (size_t i = c.x.size(); i-- > 0;) {
      if (std::isfinite(c.low[i])) {
        const double lo = log_y ? std::max(c.low[i], ylo) : std::clamp(c.low[i], ylo, yhi);
        pts += fmt::format("{:.1f},{:.1f} ", sx(c.x[i]), sy(lo));
      }
    }
    s += fmt::format(R"(<polygon points="{}" fill="{}" fill-opacity="0.18" stroke="none"/>)"
                     "\n",
                     pts, kColours[k % nc]);
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const ChartSeries& c = series[k];
    std::string pts;
    int n = 0;
    for (size_t i = 0; i < c.x.size(); ++i) {
      if (!std::isfinite(c.y[i]) || (log_y && c.y[i] <= 0)) continue;
      pts += fmt::format("{:.1f},{:.1f} ", sx(c.x[i]), sy(std::clamp(c.y[i], ylo, yhi)));
      ++n;
    }
    if (n == 0) continue;
    s += fmt::format(R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="2"{}/>)"
                     "\n",
                     pts, kColours[k % nc], c.dashed ? R"( stroke-dasharray="6 4")" : "");
    // Markers where points are few enough to tell apart (and a lone point needs one).
    if (n <= 80) {
      for (size_t i = 0; i < c.x.size(); ++i) {
        if (!std::isfinite(c.y[i]) || (log_y && c.y[i] <= 0)) continue;
        s += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2.5" fill="{}"/>)", sx(c.x[i]),
                         sy(std::clamp(c.y[i], ylo, yhi)), kColours[k % nc]);
      }
      s += "\n";
    }
  }
}

// The legend of the labelled series, top right inside the plot.
void AppendLegend(std::string& s, std::span<const ChartSeries> series) {
  const size_t nc = sizeof(kColours) / sizeof(kColours[0]);
  std::vector<size_t> listed;
  for (size_t k = 0; k < series.size(); ++k) {
    if (!series[k].label.empty()) listed.push_back(k);
  }
  if (!listed.empty()) {
    size_t longest = 0;
    for (size_t k : listed) longest = std::max(longest, series[k].label.size());
    const double lw = 40 + 7.2 * double(longest), lh = 8 + 18 * double(listed.size());
    const double lx = kWidth - kRight - lw - 8, ly = kTop + 8;
    s += fmt::format(
        R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="white" fill-opacity="0.85" stroke="#999"/>)"
        "\n",
        lx, ly, lw, lh);
    for (size_t j = 0; j < listed.size(); ++j) {
      const ChartSeries& c = series[listed[j]];
      const double y = ly + 16 + 18 * double(j);
      s += fmt::format(
          R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="2"{}/>)"
          R"(<text x="{:.1f}" y="{:.1f}" font-size="12">{}</text>)"
          "\n",
          lx + 8, y - 4, lx + 30, y - 4, kColours[listed[j] % nc],
          c.dashed ? R"( stroke-dasharray="6 4")" : "", lx + 36, y, EscapeXml(c.label));
    }
  }
}

}  // namespace

std::string RenderLineChart(std::span<const ChartSeries> series, const ChartOptions& options) {
  const ChartFrame frame = FrameOf(series, options);
  std::string s;
  AppendAxes(s, frame, options);
  AppendSeries(s, series, frame);
  AppendLegend(s, series);
  s += "</svg>\n";
  return s;
}

}  // namespace srmt::env
