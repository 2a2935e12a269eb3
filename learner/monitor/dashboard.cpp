// Dashboard: cpp-httplib serving the compiled-in page and the state as JSON.
#include "learner/monitor/dashboard.hpp"

#include <httplib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "learner/monitor/web_assets.hpp"

namespace srmt::monitor {
namespace {

std::string PointJson(const CurveSample& c) {
  nlohmann::json p = {{"wall_s", c.wall_s}};
  for (const auto& [k, v] : c.values) p[k] = FiniteOrNull(v);
  return DumpJson(p);
}

bool IsLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host == "[::1]";
}

// The host part of a Host header ("127.0.0.1:8080" -> "127.0.0.1", "[::1]:80" -> "[::1]").
std::string HostOf(const std::string& header) {
  if (!header.empty() && header[0] == '[') return header.substr(0, header.find(']') + 1);
  return header.substr(0, header.find(':'));
}

}  // namespace

DashboardState::DashboardState() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  server_id_ = std::to_string(getpid()) + "-" +
               std::to_string(std::chrono::duration_cast<std::chrono::microseconds>(now).count());
}

void DashboardState::Publish(const Snapshot& snapshot, const std::vector<CurveSample>& curve) {
  std::string s = DumpJson(SnapshotJson(snapshot));
  size_t have;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    have = curve_.size();
  }
  std::vector<std::string> points;  // serialised outside the lock
  for (size_t i = have; i < curve.size(); ++i) points.push_back(PointJson(curve[i]));
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& p : points) curve_.push_back(std::move(p));
  snapshot_ = std::move(s);
}

std::string DashboardState::State(size_t since, size_t max_points) const {
  std::vector<std::string> points;
  std::string snapshot;
  size_t total, from;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    total = curve_.size();
    from = std::min(since, total);
    const size_t to = from + std::min(max_points, total - from);
    points.assign(curve_.begin() + from, curve_.begin() + to);
    snapshot = snapshot_;
  }
  std::string body = "{\"server_id\":\"" + server_id_ + "\",\"snapshot\":" + snapshot +
                     ",\"curve_total\":" + std::to_string(total) +
                     ",\"curve_from\":" + std::to_string(from) + ",\"curve\":[";
  for (size_t i = 0; i < points.size(); ++i) {
    if (i > 0) body += ',';
    body += points[i];
  }
  body += "]}";
  return body;
}

Dashboard::Dashboard(const std::string& bind, int port)
    : server_(std::make_unique<httplib::Server>()), bind_(bind) {
  if (port < 0 || port > 65535) {
    throw std::invalid_argument("--http " + std::to_string(port) + ": not a port (0..65535)");
  }
  if (IsLoopback(bind)) {
    server_->set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
      if (IsLoopback(HostOf(req.get_header_value("Host")))) {
        return httplib::Server::HandlerResponse::Unhandled;
      }
      res.status = 403;
      res.set_content(
          "srmt_monitor serves this machine only (Host must be 127.0.0.1 or "
          "localhost; --http-bind to serve others)",
          "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    });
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
    res.set_content(state_.State(since), "application/json");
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
