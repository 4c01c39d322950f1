#include "services/dashboard/core/options.h"

#include <charconv>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace simcov::dashboard {

absl::Status DashboardOptions::Validate() const {
  std::string host;
  int port = 0;
  if (absl::Status s = ParseHostPort(listen, &host, &port); !s.ok()) return s;
  if (db.empty()) {
    return absl::InvalidArgumentError(
        "--db must name the mission database (a libpq conninfo or "
        "postgresql:// URL), got ''");
  }
  if (db_connections < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--db-connections must be >= 1, got ", db_connections));
  }
  if (threads < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--threads must be >= 1, got ", threads));
  }
  static constexpr const char* kLevels[] = {"trace", "debug", "info",
                                            "warn",  "error", "off"};
  for (const char* level : kLevels) {
    if (log_level == level) return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "--log-level must be trace, debug, info, warn, error or off, got '",
      log_level, "'"));
}

absl::Status ParseHostPort(const std::string& address, std::string* host,
                           int* port) {
  auto bad = [&] {
    return absl::InvalidArgumentError(
        absl::StrCat("--listen must be HOST:PORT with PORT in 0..65535, got '",
                     address, "'"));
  };
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0) return bad();
  std::string h = address.substr(0, colon);
  if (h.front() == '[') {
    if (h.size() < 3 || h.back() != ']') return bad();
    h = h.substr(1, h.size() - 2);
  } else if (h.find(':') != std::string::npos) {
    return bad();  // IPv6 needs brackets
  }
  const std::string p = address.substr(colon + 1);
  int value = -1;
  auto [ptr, ec] = std::from_chars(p.data(), p.data() + p.size(), value);
  if (p.empty() || ec != std::errc() || ptr != p.data() + p.size() ||
      value < 0 || value > 65535) {
    return bad();
  }
  *host = h;
  *port = value;
  return absl::OkStatus();
}

std::string ReadOnlyConninfo(const std::string& conninfo) {
  if (absl::StrContains(conninfo, "options")) return conninfo;
  if (absl::StartsWith(conninfo, "postgresql://") ||
      absl::StartsWith(conninfo, "postgres://")) {
    const char* sep = absl::StrContains(conninfo, "?") ? "&" : "?";
    return absl::StrCat(conninfo, sep,
                        "options=-c%20default_transaction_read_only%3Don");
  }
  return absl::StrCat(conninfo, conninfo.empty() ? "" : " ",
                      "options='-c default_transaction_read_only=on'");
}

}  // namespace simcov::dashboard
