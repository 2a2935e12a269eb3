// Learning curves as SVG line plots: one metric (loss, KL, CSR, ...) against agent-steps.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace srmt::monitor {

// `points`: (x, y) pairs in order of x; NaN y values are skipped. Throws
// std::invalid_argument when no point is finite.
std::string RenderCurve(const std::vector<std::pair<double, double>>& points,
                        const std::string& title, const std::string& x_label,
                        const std::string& y_label);

}  // namespace srmt::monitor
