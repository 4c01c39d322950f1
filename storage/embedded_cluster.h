// A private PostgreSQL cluster under var/, the default database of simcov
// when no --db / SIMCOV_DB is given. It listens only on a unix socket of its
// own (listen_addresses = ''), trusts that socket (the socket directory is
// 0700, so only its owner and root can reach it), and is run by the
// `postgres` OS user through runuser when simcov runs as root (PostgreSQL
// refuses to run as root).
//
// Layout of <var_dir>/pg (owned by the server user, mode 0700):
//   data/        the cluster (initdb once)
//   run/         the unix socket
//   server.log   the server's log
// When the server user cannot reach <var_dir> (a checkout under a 0700 home
// directory), the cluster lives in /var/lib/simcov/clusters/<hash> and
// <var_dir>/pg is a symlink to it. When the socket path would pass the
// 107-byte limit of unix sockets, the socket goes to /tmp/simcov-pg-<hash>.
#ifndef SIMCOV_STORAGE_EMBEDDED_CLUSTER_H_
#define SIMCOV_STORAGE_EMBEDDED_CLUSTER_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace simcov::storage {

struct ClusterOptions {
  // Directory that holds pg/ (and, for the CLI, spool/); created if missing.
  std::string var_dir;
  // PostgreSQL server binaries (initdb, pg_ctl); Debian 12's by default.
  std::string bin_dir = "/usr/lib/postgresql/15/bin";
  // Database created on first start.
  std::string database = "simcov";
  // Number in the socket file's name (.s.PGSQL.<port>); no TCP port opens.
  int port = 5432;
  // fsync on. Tests turn it off: a crash may then lose their throwaway data.
  bool durable = true;
  // OS user that runs the server when simcov runs as root.
  std::string server_user = "postgres";
  // Seconds pg_ctl waits for the server to accept connections.
  int start_timeout_s = 60;

  absl::Status Validate() const;
};

struct ClusterState {
  bool initialized = false;  // initdb has run
  bool running = false;      // the server accepts connections
  std::optional<int> pid;    // postmaster pid while running
  std::string cluster_dir;   // resolved <var_dir>/pg
  std::string data_dir;      // cluster_dir/data
  std::string socket_dir;    // where the socket is
  std::string log_file;      // server log
};

class EmbeddedCluster {
 public:
  explicit EmbeddedCluster(ClusterOptions options);

  // Initialises the cluster once, starts it unless it runs, and creates the
  // database unless it exists. Idempotent; safe against other processes
  // starting the same cluster at once (a lock file in var_dir).
  absl::Status Start();

  // Fast shutdown (open transactions roll back). OK when not running.
  absl::Status Stop();

  absl::StatusOr<ClusterState> State();

  // libpq connection string of the database (host is the socket directory).
  absl::StatusOr<std::string> ConnInfo();
  // The same as a postgresql:// URL, e.g. for psql.
  absl::StatusOr<std::string> Url();

  const ClusterOptions& options() const { return options_; }

 private:
  struct Layout {
    std::string cluster_dir, data_dir, socket_dir, log_file;
  };
  // Works out (and with `create`, makes) the directories, owned by the
  // server user.
  absl::StatusOr<Layout> ResolveLayout(bool create);
  absl::Status InitDb(const Layout& layout);
  absl::Status CreateDatabase(const Layout& layout);
  bool Running(const Layout& layout) const;
  std::string ConnInfoFor(const Layout& layout, const std::string& db) const;

  ClusterOptions options_;
};

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_EMBEDDED_CLUSTER_H_
