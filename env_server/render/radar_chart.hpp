// An SVG radar chart of per-method scores in [0, 1] on several axes, drawn as pogema-benchmark's
// LMAPF chart (and the SRMT paper's Figure 6): axes evenly spaced from east, counter-clockwise,
// 0..100 with rings every 20, one closed line per method, a legend.
#pragma once

#include <map>
#include <span>
#include <string>

namespace srmt::env {

// value[axis][method]; a method without a value on an axis is drawn at 0 there and marked
// "(n/a)" in the legend's tooltip. `dashed` methods are drawn dashed (centralised planners).
std::string RenderRadarChart(std::span<const std::string> axes,
                             std::span<const std::string> methods,
                             const std::map<std::string, std::map<std::string, double>>& value,
                             const std::string& title, std::span<const std::string> dashed = {});

}  // namespace srmt::env
