// Dashboard: cpp-httplib serving the compiled-in page and the state as JSON.
#include "learner/monitor/dashboard.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "learner/monitor/web_assets.hpp"

namespace srmt::monitor {
namespace {

nlohmann::json PointJson(const CurveSample& c) {
  nlohmann::json p = {{"wall_s", c.wall_s}};
  for (const auto& [k, v] : c.values)
    p[k] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  return p;
}

}  // namespace

void DashboardState::Publish(const Snapshot& snapshot, const std::vector<CurveSample>& curve) {
  nlohmann::json s = SnapshotJson(snapshot);
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t i = curve_.size(); i < curve.size(); ++i) curve_.push_back(PointJson(curve[i]));
  snapshot_ = std::move(s);
}

nlohmann::json DashboardState::State(size_t since) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const size_t from = std::min(since, curve_.size());
  nlohmann::json points = nlohmann::json::array();
  for (size_t i = from; i < curve_.size(); ++i) points.push_back(curve_[i]);
  return {{"snapshot", snapshot_},
          {"curve_total", curve_.size()},
          {"curve_from", from},
          {"curve", std::move(points)}};
}

Dashboard::Dashboard(const std::string& bind, int port)
    : server_(std::make_unique<httplib::Server>()), bind_(bind) {
  if (port < 0 || port > 65535) {
    throw std::invalid_argument("--http " + std::to_string(port) + ": not a port (0..65535)");
  }
  for (const WebAsset& a : WebAssets()) {
    const std::string path(a.path);
    auto serve = [a](const httplib::Request&, httplib::Response& res) {
      res.set_content(a.body.data(), a.body.size(), std::string(a.content_type).c_str());
      res.set_header("Cache-Control", "no-cache");
    };
    server_->Get(path, serve);
    if (path == "/index.html") server_->Get("/", serve);
  }
  server_->Get("/api/state", [this](const httplib::Request& req, httplib::Response& res) {
    size_t since = 0;
    if (req.has_param("since")) {
      try {
        since = std::stoull(req.get_param_value("since"));
      } catch (const std::exception&) {
        res.status = 400;
        res.set_content("since: not a count", "text/plain");
        return;
      }
    }
    res.set_content(state_.State(since).dump(), "application/json");
    res.set_header("Cache-Control", "no-store");
  });
  // SO_REUSEADDR only: cpp-httplib's default adds SO_REUSEPORT, with which a second monitor
  // would bind the same port and silently share its connections.
  server_->set_socket_options([](int sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  port_ =
      port == 0 ? server_->bind_to_any_port(bind) : (server_->bind_to_port(bind, port) ? port : -1);
  if (port_ <= 0) {
    throw std::runtime_error("--http: cannot listen on " + bind + ":" + std::to_string(port) +
                             " (in use, or not an address of this machine?)");
  }
  auto ended = std::make_shared<std::atomic<bool>>(false);
  thread_ = std::thread([this, ended] {
    server_->listen_after_bind();
    ended->store(true);
  });
  // stop() before the loop runs would be lost (the loop would then never end): wait for it.
  while (!server_->is_running() && !ended->load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (ended->load()) {
    thread_.join();
    throw std::runtime_error("--http: the server on " + bind + ":" + std::to_string(port_) +
                             " stopped at once");
  }
}

Dashboard::~Dashboard() {
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string Dashboard::url() const {
  const std::string host = bind_ == "0.0.0.0" ? "127.0.0.1" : bind_;
  return "http://" + host + ":" + std::to_string(port_) + "/";
}

}  // namespace srmt::monitor
