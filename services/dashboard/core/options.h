// Options of the dashboard server and the helpers that check them.
#ifndef SIMCOV_SERVICES_DASHBOARD_CORE_OPTIONS_H_
#define SIMCOV_SERVICES_DASHBOARD_CORE_OPTIONS_H_

#include <string>

#include "absl/status/status.h"

namespace simcov::dashboard {

struct DashboardOptions {
  // HOST:PORT to listen on; port 0 = any free port (printed at start).
  std::string listen = "127.0.0.1:8080";
  // libpq connection string or postgresql:// URL of the mission database.
  std::string db;
  // Database connections shared by the request threads, >= 1.
  int db_connections = 4;
  // Request threads (each keeps one client connection while it is alive),
  // >= 1.
  int threads = 32;
  // trace|debug|info|warn|error|off (logs go to stderr; requests at debug).
  std::string log_level = "info";

  absl::Status Validate() const;
};

// Splits "HOST:PORT" ("[::1]:8080" for IPv6); PORT in 0..65535. The error
// names the value: "--listen must be HOST:PORT, got 'x'".
absl::Status ParseHostPort(const std::string& address, std::string* host,
                           int* port);

// `conninfo` with the session made read-only
// (default_transaction_read_only=on), in whichever of the two libpq forms
// it is written: key=value words get an options='...' word, a
// postgresql:// URL an options= query parameter. A conninfo that already
// sets options is returned unchanged.
std::string ReadOnlyConninfo(const std::string& conninfo);

}  // namespace simcov::dashboard

#endif  // SIMCOV_SERVICES_DASHBOARD_CORE_OPTIONS_H_
