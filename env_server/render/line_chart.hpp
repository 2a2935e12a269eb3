// SVG line charts: several labelled series (each with an optional band, e.g. a 95% CI), axis
// titles, ticks at round values with short labels (250, 1.5k, 2M, 0.05), a legend, and each
// axis linear or logarithmic as fits the data. The one chart writer of evaluation plots
// (metric_plot), learning curves (srmt_train's run folder, srmt_monitor) and srmt_plot.
#pragma once

#include <limits>
#include <span>
#include <string>
#include <vector>

namespace srmt::env {

struct ChartSeries {
  std::string label;      // in the legend; empty: not listed
  std::vector<double> x;  // in increasing order
  std::vector<double> y;  // NaN: a gap (the point is skipped)
  // Optional band around y (both or neither, same length as x).
  std::vector<double> low, high;
  bool dashed = false;  // e.g. a baseline
};

enum class ChartAxis { kAuto, kLinear, kLog };

struct ChartOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  // kAuto: logarithmic when every value is positive and they span more than 30x.
  ChartAxis x_axis = ChartAxis::kAuto;
  ChartAxis y_axis = ChartAxis::kLinear;
  // Fixed y range (e.g. 0..1 for rates); NaN: from the data (0 included on linear axes when
  // the data are all of one sign and near it).
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
};

// Throws std::invalid_argument when no series has a finite point, or a series' lengths differ.
std::string RenderLineChart(std::span<const ChartSeries> series, const ChartOptions& options);

// A short tick label: 3, 250, 1.5k, 20k, 1.2M, 0.05, 2.5e-05.
std::string TickLabel(double v);

// Round tick values covering [lo, hi]: 1-2-5 steps on a linear axis, powers of ten (and 2, 5
// between them when there are few decades) on a log one.
std::vector<double> Ticks(double lo, double hi, bool log_axis);

}  // namespace srmt::env
