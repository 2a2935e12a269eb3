// Dashboard: one Boost.Beast event loop serving the compiled-in page and the state as JSON.
// cpp-httplib, used before, gave each connection a thread and its read timeout per read, so
// eight clients trickling headers took every thread (docs/bad-input.md).
#include "learner/monitor/dashboard.hpp"

#include <unistd.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string_view>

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

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Reply = http::response<http::string_body>;

Reply Plain(int status, std::string_view text) {
  Reply r(http::int_to_status(unsigned(status)), 11);
  r.set(http::field::content_type, "text/plain");
  r.body().assign(text);
  r.prepare_payload();
  return r;
}

// The raw value of `key` in a query string ("since=5&x=1"), if present.
std::optional<std::string_view> QueryValue(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const size_t eq = pair.find('=');
    if (pair.substr(0, eq) == key) {
      return eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1);
    }
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

// One client connection: request heads read under a deadline and a size bound, each answered
// by `route`, kept alive while the client asks. Lives on the server's one thread.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, const DashboardLimits& limits, int& open,
          const std::function<Reply(const http::request<http::empty_body>&)>& route)
      : stream_(std::move(socket)),
        buffer_(limits.max_header_bytes + 1024),
        limits_(limits),
        open_(open),
        route_(route) {
    ++open_;
  }
  ~Session() { --open_; }

  void Start() { ReadHead(); }

 private:
  void ReadHead() {
    parser_.emplace();
    parser_->header_limit(uint32_t(limits_.max_header_bytes));
    parser_->body_limit(0);
    // The whole head within the deadline, not per read: a client trickling a header line at
    // a time is closed when it runs out.
    stream_.expires_after(limits_.request_timeout);
    http::async_read_header(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, size_t) { self->OnHead(ec); });
  }

  void OnHead(beast::error_code ec) {
    if (ec == http::error::header_limit || ec == http::error::buffer_overflow) {
      return Answer(Plain(431, "request headers too large"), false);
    }
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted || ec == asio::error::connection_reset) {
      return Close();
    }
    // body_limit(0): a Content-Length above 0 is refused as the head is parsed.
    if (ec == http::error::body_limit) {
      return Answer(Plain(413, "request bodies are not accepted"), false);
    }
    if (ec) return Answer(Plain(400, "malformed request"), false);
    const http::request<http::empty_body>& req = parser_->get();
    // A body is never read: answered, then the connection closed (what follows is not ours).
    if (parser_->chunked() || (parser_->content_length() && *parser_->content_length() > 0)) {
      return Answer(Plain(413, "request bodies are not accepted"), false);
    }
    Reply reply = route_(req);
    reply.version(req.version());
    const bool keep = req.keep_alive();
    if (req.method() == http::verb::head) {
      const size_t n = reply.body().size();
      reply.body().clear();
      reply.content_length(n);
    }
    Answer(std::move(reply), keep);
  }

  void Answer(Reply reply, bool keep_alive) {
    reply_ = std::move(reply);
    reply_.keep_alive(keep_alive);
    stream_.expires_after(limits_.write_timeout);
    http::async_write(stream_, reply_,
                      [self = shared_from_this(), keep_alive](beast::error_code ec, size_t) {
                        if (ec || !keep_alive) return self->Close();
                        self->ReadHead();
                      });
  }

  void Close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.close();
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
  Reply reply_;
  const DashboardLimits& limits_;
  int& open_;
  const std::function<Reply(const http::request<http::empty_body>&)>& route_;
};

}  // namespace

struct Dashboard::Server {
  explicit Server(DashboardLimits l) : limits(l) {}

  void Accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec == asio::error::operation_aborted) return;  // closed: the server stops
      if (!ec) {
        if (open >= limits.max_connections) {
          refused.fetch_add(1);
          beast::error_code ignored;
          socket.close(ignored);
        } else {
          std::make_shared<Session>(std::move(socket), limits, open, route)->Start();
        }
      }
      Accept();
    });
  }

  // Declared before `io`, so that they outlive it: destroying the io context destroys the
  // sessions still queued in it, which use them.
  DashboardLimits limits;
  std::function<Reply(const http::request<http::empty_body>&)> route;
  int open = 0;  // sessions alive (the io thread only)
  std::atomic<int64_t> refused{0};
  asio::io_context io{1};
  tcp::acceptor acceptor{io};  // after `io`, which it needs until it is gone
};

Dashboard::Dashboard(const std::string& bind, int port, DashboardLimits limits)
    : server_(std::make_unique<Server>(limits)), bind_(bind) {
  if (port < 0 || port > 65535) {
    throw std::invalid_argument("--http " + std::to_string(port) + ": not a port (0..65535)");
  }
  if (limits.max_connections < 1 || limits.max_header_bytes < 256 ||
      limits.request_timeout.count() <= 0 || limits.write_timeout.count() <= 0) {
    throw std::invalid_argument(
        "dashboard limits: connections >= 1, headers >= 256 bytes, "
        "timeouts > 0");
  }
  const bool loopback_only = IsLoopback(bind);
  std::vector<std::pair<std::string, const WebAsset*>> assets;
  for (const WebAsset& a : WebAssets()) {
    assets.emplace_back(std::string(a.path), &a);
    if (a.path == "/index.html") assets.emplace_back("/", &a);
  }
  server_->route = [this, loopback_only,
                    assets](const http::request<http::empty_body>& req) -> Reply {
    if (loopback_only && !IsLoopback(HostOf(std::string(req[http::field::host])))) {
      return Plain(403,
                   "srmt_monitor serves this machine only (Host must be 127.0.0.1 or "
                   "localhost; --http-bind to serve others)");
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      Reply r = Plain(405, "GET or HEAD only");
      r.set(http::field::allow, "GET, HEAD");
      return r;
    }
    const std::string_view target = req.target();
    const std::string_view path = target.substr(0, target.find('?'));
    const std::string_view query =
        target.find('?') == std::string_view::npos ? "" : target.substr(target.find('?') + 1);
    if (path == "/api/state") {
      size_t since = 0;
      if (const auto value = QueryValue(query, "since")) {
        const auto [end, err] =
            std::from_chars(value->data(), value->data() + value->size(), since);
        if (err != std::errc() || end != value->data() + value->size() || value->empty()) {
          return Plain(400, "since: not a count");
        }
      }
      Reply r(http::status::ok, 11);
      r.set(http::field::content_type, "application/json");
      r.set(http::field::cache_control, "no-store");
      r.body() = state_.State(since);
      r.prepare_payload();
      return r;
    }
    for (const auto& [p, a] : assets) {
      if (p != path) continue;
      Reply r(http::status::ok, 11);
      r.set(http::field::content_type, a->content_type);
      r.set(http::field::cache_control, "no-cache");
      r.body().assign(a->body);
      r.prepare_payload();
      return r;
    }
    return Plain(404, "not found");
  };

  const std::string listen_on = bind + ":" + std::to_string(port);
  auto fail = [&](const std::string& why) {
    return std::runtime_error("--http: cannot listen on " + listen_on + " (" + why +
                              "; in use, or not an address of this machine?)");
  };
  beast::error_code ec;
  std::string host = bind;
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  tcp::resolver resolver(server_->io);
  const auto endpoints = resolver.resolve(
      host, std::to_string(port), tcp::resolver::passive | tcp::resolver::numeric_service, ec);
  if (ec || endpoints.empty()) throw fail(ec ? ec.message() : "no address");
  const tcp::endpoint at = endpoints.begin()->endpoint();
  tcp::acceptor& acceptor = server_->acceptor;
  // SO_REUSEADDR only (not SO_REUSEPORT, with which a second monitor would bind the same
  // port and silently share its connections).
  if (acceptor.open(at.protocol(), ec); ec) throw fail(ec.message());
  if (acceptor.set_option(asio::socket_base::reuse_address(true), ec); ec) throw fail(ec.message());
  if (acceptor.bind(at, ec); ec) throw fail(ec.message());
  if (acceptor.listen(asio::socket_base::max_listen_connections, ec); ec) throw fail(ec.message());
  port_ = acceptor.local_endpoint().port();
  server_->Accept();
  thread_ = std::thread([this] { server_->io.run(); });
}

Dashboard::~Dashboard() {
  asio::post(server_->io, [this] {
    beast::error_code ignored;
    server_->acceptor.close(ignored);
    server_->io.stop();
  });
  if (thread_.joinable()) thread_.join();
}

int64_t Dashboard::refused_connections() const { return server_->refused.load(); }

std::string Dashboard::url() const {
  const std::string host = bind_ == "0.0.0.0" ? "127.0.0.1" : bind_;
  return "http://" + host + ":" + std::to_string(port_) + "/";
}

}  // namespace srmt::monitor
