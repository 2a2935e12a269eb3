// The dashboard's page, script and vendored chart library, compiled into srmt_monitor from
// learner/monitor/web/ (by web/embed.cmake), so the monitor serves them with nothing installed.
#pragma once

#include <string_view>
#include <vector>

namespace srmt::monitor {

struct WebAsset {
  std::string_view path;          // URL path, e.g. "/index.html"
  std::string_view content_type;  // e.g. "text/html; charset=utf-8"
  std::string_view body;
};

const std::vector<WebAsset>& WebAssets();

}  // namespace srmt::monitor
