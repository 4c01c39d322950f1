// The dashboard's HTTP server (cpp-httplib): the JSON API of core/api.h
// under /api/ and /healthz, and the embedded page (web/) everywhere else.
// Read-only against the database: it connects with
// default_transaction_read_only=on and never migrates.
#ifndef SIMCOV_SERVICES_DASHBOARD_SERVER_H_
#define SIMCOV_SERVICES_DASHBOARD_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "services/dashboard/core/options.h"
#include "services/dashboard/core/store_pool.h"

namespace simcov::dashboard {

// Opens read-only PostgreSQL stores on `conninfo`; UNAVAILABLE when the
// server cannot be reached or holds no simcov schema yet.
StorePool::Opener PgStoreOpener(std::string conninfo);

class DashboardServer {
 public:
  // REQUIRES: options.Validate() is OK (db may be empty when `opener` does
  // not use it).
  DashboardServer(const DashboardOptions& options, StorePool::Opener opener);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  // Binds options.listen; returns the bound port (the OS's pick for 0).
  absl::StatusOr<int> Bind();
  // Serves requests until Stop(). REQUIRES: Bind() succeeded.
  absl::Status Serve();
  // Makes Serve() return; callable from any thread.
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What simcov-dashboard and `simcov dashboard` run: binds, prints
// "listening on HOST:PORT" on stdout, serves until SIGTERM or SIGINT.
// Returns the exit code (0 after a clean stop, 1 when it could not start).
int RunDashboard(const DashboardOptions& options, StorePool::Opener opener);

// Health check for containers: GET http://ADDRESS/healthz; 0 when it
// answers 200 within `timeout_ms`, 1 otherwise (the reason on stderr).
int ProbeDashboard(const std::string& address, int timeout_ms);

}  // namespace simcov::dashboard

#endif  // SIMCOV_SERVICES_DASHBOARD_SERVER_H_
