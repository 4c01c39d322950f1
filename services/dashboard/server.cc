// The only file that includes httplib.h (it is large; one translation unit
// keeps builds quick).
#include "services/dashboard/server.h"

#include <httplib.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "services/dashboard/core/api.h"
#include "services/dashboard/web_assets.h"
#include "spdlog/spdlog.h"
#include "storage/pg_store.h"

namespace simcov::dashboard {

StorePool::Opener PgStoreOpener(std::string conninfo) {
  return [conninfo = ReadOnlyConninfo(
              conninfo)]() -> absl::StatusOr<std::unique_ptr<storage::Store>> {
    storage::PgStoreOptions options;
    options.conninfo = conninfo;
    options.connect_timeout_s = 3;
    absl::StatusOr<std::unique_ptr<storage::PgStore>> store =
        storage::PgStore::Connect(std::move(options));
    if (!store.ok()) return store.status();
    absl::StatusOr<int> version = (*store)->SchemaVersion();
    if (!version.ok()) return version.status();
    if (*version < 1) {
      return absl::UnavailableError(absl::StrCat(
          "the database at ", (*store)->Describe(),
          " holds no simcov schema yet; any simcov command that stores "
          "missions creates it"));
    }
    return std::unique_ptr<storage::Store>(std::move(*store));
  };
}

// Requests one keep-alive connection may carry before the server closes it.
constexpr size_t kKeepAliveMaxRequests = 1000;
// Connections the kernel queues for accept().
constexpr int kListenBacklog = 128;

struct DashboardServer::Impl {
  Impl(const DashboardOptions& o, StorePool::Opener opener)
      : options(o), pool(std::move(opener), o.db_connections), api(pool) {}

  void Route() {
    const int threads = options.threads;
    server.new_task_queue = [threads] {
      return new httplib::ThreadPool(static_cast<size_t>(threads));
    };
    // Answers go out in more than one write (headers, body); without
    // TCP_NODELAY, Nagle's algorithm and the client's delayed ACK add
    // about 40 ms to every keep-alive request.
    server.set_tcp_nodelay(true);
    // httplib closes a keep-alive connection after 5 requests by default;
    // the reconnects cost a handshake each and, with httplib's listen
    // backlog of 5, a burst of them can wait a 1 s SYN retransmission.
    server.set_keep_alive_max_count(kKeepAliveMaxRequests);
    // Remember the listening socket, to deepen its backlog after binding.
    server.set_socket_options([this](socket_t sock) {
      httplib::default_socket_options(sock);
      listen_socket = sock;
    });
    server.Get(R"(/.*)", [this](const httplib::Request& req,
                                httplib::Response& res) { Handle(req, res); });
    auto not_allowed = [](const httplib::Request& req, httplib::Response& res) {
      res.status = 405;
      res.set_header("Allow", "GET, HEAD");
      res.set_content(
          nlohmann::json{{"error", absl::StrCat("method ", req.method,
                                                " not allowed: the dashboard "
                                                "is read-only")},
                         {"code", "METHOD_NOT_ALLOWED"}}
              .dump(),
          "application/json");
    };
    server.Post(R"(/.*)", not_allowed);
    server.Put(R"(/.*)", not_allowed);
    server.Patch(R"(/.*)", not_allowed);
    server.Delete(R"(/.*)", not_allowed);
    server.set_exception_handler([](const httplib::Request& req,
                                    httplib::Response& res,
                                    std::exception_ptr ep) {
      std::string what = "unknown exception";
      try {
        std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      spdlog::error("GET {}: {}", req.path, what);
      res.status = 500;
      res.set_content(
          nlohmann::json{{"error", what}, {"code", "INTERNAL"}}.dump(),
          "application/json");
    });
    server.set_logger(
        [](const httplib::Request& req, const httplib::Response& res) {
          spdlog::debug("{} {} -> {}", req.method, req.target, res.status);
        });
  }

  void Handle(const httplib::Request& req, httplib::Response& res) {
    if (req.path == "/healthz" || absl::StartsWith(req.path, "/api/")) {
      ApiResponse r = api.Get(req.path, req.params);
      if (r.status >= 500) {
        spdlog::warn("GET {}: {} {}", req.target, r.status,
                     r.body.value("error", std::string()));
      }
      res.status = r.status;
      res.set_header("Cache-Control", "no-store");
      res.set_content(
          r.body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
          "application/json");
      return;
    }
    const WebAsset* asset = FindWebAsset(req.path);
    if (asset == nullptr) {
      res.status = 404;
      res.set_content(absl::StrCat("no page ", req.path, "\n"),
                      "text/plain; charset=utf-8");
      return;
    }
    res.set_content(std::string(asset->data), std::string(asset->content_type));
  }

  DashboardOptions options;
  StorePool pool;
  Api api;
  httplib::Server server;
  std::atomic<bool> stop_requested = false;  // Stop() was called
  socket_t listen_socket = INVALID_SOCKET;   // set by Bind()
  std::atomic<bool> serving = false;         // inside Serve()
};

DashboardServer::DashboardServer(const DashboardOptions& options,
                                 StorePool::Opener opener)
    : impl_(std::make_unique<Impl>(options, std::move(opener))) {
  impl_->Route();
}

DashboardServer::~DashboardServer() { Stop(); }

absl::StatusOr<int> DashboardServer::Bind() {
  std::string host;
  int port = 0;
  if (absl::Status s = ParseHostPort(impl_->options.listen, &host, &port);
      !s.ok()) {
    return s;
  }
  int bound = -1;
  if (port == 0) {
    bound = impl_->server.bind_to_any_port(host);
  } else if (impl_->server.bind_to_port(host, port)) {
    bound = port;
  }
  if (bound < 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", impl_->options.listen,
                     " (address in use or not local)"));
  }
  // httplib listens with a backlog of 5: a sixth connection arriving at once
  // (a browser opens six) would wait for a 1 s SYN retransmission. Listening
  // again on the bound socket only changes the backlog.
  if (impl_->listen_socket != INVALID_SOCKET &&
      ::listen(impl_->listen_socket, kListenBacklog) != 0) {
    spdlog::warn("cannot raise the listen backlog to {}: {}", kListenBacklog,
                 std::strerror(errno));
  }
  return bound;
}

absl::Status DashboardServer::Serve() {
  impl_->serving = true;
  // A Stop() that came first wins: httplib's stop() does nothing before its
  // accept loop runs, so it must not start after one.
  const bool ok = impl_->stop_requested || impl_->server.listen_after_bind();
  impl_->serving = false;
  if (!ok) {
    return absl::InternalError(
        absl::StrCat("serving on ", impl_->options.listen, " failed"));
  }
  return absl::OkStatus();
}

void DashboardServer::Stop() {
  if (!impl_) return;
  impl_->stop_requested = true;
  // Serve() may be between its check and httplib's accept loop.
  while (impl_->serving && !impl_->server.is_running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->server.stop();
}

int RunDashboard(const DashboardOptions& options, StorePool::Opener opener) {
  if (absl::Status s = options.Validate(); !s.ok()) {
    spdlog::error("{}", std::string(s.message()));
    return 1;
  }
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  // Signals go to one watcher thread (blocked everywhere else, including the
  // request threads started later, which inherit the mask).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  DashboardServer server(options, std::move(opener));
  absl::StatusOr<int> port = server.Bind();
  if (!port.ok()) {
    spdlog::error("{}", std::string(port.status().message()));
    return 1;
  }
  std::string host;
  int ignored = 0;
  (void)ParseHostPort(options.listen, &host, &ignored);
  const std::string shown = absl::StrContains(host, ":")
                                ? absl::StrCat("[", host, "]:", *port)
                                : absl::StrCat(host, ":", *port);
  std::printf("listening on %s\n", shown.c_str());
  std::fflush(stdout);

  std::thread watcher([&server, signals] {
    int signo = 0;
    sigwait(&signals, &signo);
    spdlog::info("signal {}: stopping", signo);
    server.Stop();
  });
  absl::Status served = server.Serve();
  // Wakes the watcher when Serve() ended on its own.
  pthread_kill(watcher.native_handle(), SIGTERM);
  watcher.join();
  if (!served.ok()) {
    spdlog::error("{}", std::string(served.message()));
    return 1;
  }
  return 0;
}

int ProbeDashboard(const std::string& address, int timeout_ms) {
  std::string host;
  int port = 0;
  if (absl::Status s = ParseHostPort(address, &host, &port); !s.ok()) {
    std::fprintf(stderr, "%s\n", std::string(s.message()).c_str());
    return 1;
  }
  httplib::Client client(host, port);
  const auto timeout = std::chrono::milliseconds(timeout_ms);
  client.set_connection_timeout(timeout);
  client.set_read_timeout(timeout);
  httplib::Result r = client.Get("/healthz");
  if (!r) {
    std::fprintf(stderr, "no answer from %s: %s\n", address.c_str(),
                 httplib::to_string(r.error()).c_str());
    return 1;
  }
  if (r->status != 200) {
    std::fprintf(stderr, "%s answered %d\n", address.c_str(), r->status);
    return 1;
  }
  std::printf("%s\n", r->body.c_str());
  return 0;
}

}  // namespace simcov::dashboard
