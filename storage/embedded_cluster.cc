#include "storage/embedded_cluster.h"

#include <fcntl.h>
#include <libpq-fe.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"

namespace simcov::storage {
namespace {

namespace fs = std::filesystem;

// sun_path holds 108 bytes including the terminating NUL.
constexpr size_t kMaxSocketPath = 107;

std::string ErrnoText(int err) { return std::strerror(err); }

absl::Status ErrnoError(absl::string_view what, const std::string& path,
                        int err) {
  return absl::InternalError(
      absl::StrCat(what, " ", path, ": ", ErrnoText(err)));
}

std::string Hash16(absl::string_view text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return absl::StrFormat("%016x", h);
}

bool RunningAsRoot() { return geteuid() == 0; }

struct UserIds {
  uid_t uid;
  gid_t gid;
};

absl::StatusOr<UserIds> LookUpUser(const std::string& name) {
  std::vector<char> buf(16384);
  passwd pw{};
  passwd* found = nullptr;
  const int err = getpwnam_r(name.c_str(), &pw, buf.data(), buf.size(), &found);
  if (err != 0 || found == nullptr) {
    return absl::FailedPreconditionError(absl::StrCat(
        "OS user '", name,
        "' does not exist; it runs the embedded PostgreSQL when simcov runs "
        "as root (Debian's postgresql package creates it)"));
  }
  return UserIds{pw.pw_uid, pw.pw_gid};
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs argv (as the server user when we are root) with "/" as working
// directory, stdin from /dev/null and every other descriptor closed.
absl::StatusOr<CommandResult> RunCommand(std::vector<std::string> argv,
                                         const std::string& server_user) {
  if (RunningAsRoot()) {
    argv.insert(argv.begin(), {"runuser", "-u", server_user, "--"});
  }
  char tmpl[] = "/tmp/simcov-cmd-XXXXXX";
  const int out_fd = mkostemp(tmpl, O_CLOEXEC);
  if (out_fd < 0) return ErrnoError("cannot create", tmpl, errno);
  unlink(tmpl);
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(out_fd);
    return ErrnoError("cannot fork for", argv[0], errno);
  }
  if (pid == 0) {
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, 0);
    dup2(out_fd, 1);
    dup2(out_fd, 2);
    close_range(3, ~0U, 0);
    if (chdir("/") != 0) _exit(126);
    execvp(args[0], args.data());
    _exit(127);
  }
  int wstatus = 0;
  while (waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
  }
  CommandResult result;
  result.exit_code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  lseek(out_fd, 0, SEEK_SET);
  char chunk[4096];
  ssize_t n;
  while ((n = read(out_fd, chunk, sizeof(chunk))) > 0) {
    result.output.append(chunk, static_cast<size_t>(n));
  }
  close(out_fd);
  if (result.exit_code == 127) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot run ", absl::StrJoin(argv, " "), ": ",
                     absl::StripTrailingAsciiWhitespace(result.output)));
  }
  return result;
}

std::string Tail(const std::string& text, size_t lines) {
  std::vector<absl::string_view> all =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(text), '\n');
  if (all.size() > lines) all.erase(all.begin(), all.end() - lines);
  return absl::StrJoin(all, "\n");
}

std::string ReadFileOrEmpty(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Makes `dir` (mode 0700) owned by the server user when we are root.
absl::Status MakePrivateDir(const std::string& dir, const std::string& user) {
  if (mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    return ErrnoError("cannot create", dir, errno);
  }
  if (RunningAsRoot()) {
    absl::StatusOr<UserIds> ids = LookUpUser(user);
    if (!ids.ok()) return ids.status();
    if (chown(dir.c_str(), ids->uid, ids->gid) != 0) {
      return ErrnoError("cannot hand to the server user", dir, errno);
    }
  }
  if (chmod(dir.c_str(), 0700) != 0)
    return ErrnoError("cannot chmod", dir, errno);
  return absl::OkStatus();
}

// Holds an exclusive flock on a file for its lifetime.
class FileLock {
 public:
  static absl::StatusOr<FileLock> Acquire(const std::string& path) {
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return ErrnoError("cannot open lock file", path, errno);
    while (flock(fd, LOCK_EX) != 0) {
      if (errno != EINTR) {
        const int err = errno;
        close(fd);
        return ErrnoError("cannot lock", path, err);
      }
    }
    return FileLock(fd);
  }
  FileLock(FileLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  FileLock& operator=(FileLock&&) = delete;
  ~FileLock() {
    if (fd_ >= 0) close(fd_);  // closing releases the lock
  }

 private:
  explicit FileLock(int fd) : fd_(fd) {}
  int fd_;
};

std::string QuoteConnValue(absl::string_view v) {
  std::string out = "'";
  for (char c : v) {
    if (c == '\'' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  out.push_back('\'');
  return out;
}

std::string PercentEncode(absl::string_view v) {
  std::string out;
  for (unsigned char c : v) {
    if (absl::ascii_isalnum(c) || c == '-' || c == '.' || c == '_' ||
        c == '~') {
      out.push_back(static_cast<char>(c));
    } else {
      absl::StrAppendFormat(&out, "%%%02X", c);
    }
  }
  return out;
}

}  // namespace

absl::Status ClusterOptions::Validate() const {
  if (var_dir.empty()) {
    return absl::InvalidArgumentError("var_dir must not be empty");
  }
  if (database.empty() ||
      !std::all_of(database.begin(), database.end(), [](char c) {
        return absl::ascii_islower(c) || absl::ascii_isdigit(c) || c == '_';
      })) {
    return absl::InvalidArgumentError(
        absl::StrCat("database must be lowercase letters, digits and _, got '",
                     database, "'"));
  }
  if (port < 1 || port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("port must be in 1..65535, got ", port));
  }
  if (start_timeout_s < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("start_timeout_s must be >= 1, got ", start_timeout_s));
  }
  if (server_user.empty()) {
    return absl::InvalidArgumentError("server_user must not be empty");
  }
  return absl::OkStatus();
}

EmbeddedCluster::EmbeddedCluster(ClusterOptions options)
    : options_(std::move(options)) {}

absl::StatusOr<EmbeddedCluster::Layout> EmbeddedCluster::ResolveLayout(
    bool create) {
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  std::error_code ec;
  const fs::path var = fs::weakly_canonical(fs::absolute(options_.var_dir), ec);
  if (ec) {
    return absl::InvalidArgumentError(absl::StrCat(
        "var_dir '", options_.var_dir, "' cannot be resolved: ", ec.message()));
  }
  if (create && !fs::exists(var)) {
    fs::create_directories(var, ec);
    if (ec) {
      return absl::InternalError(
          absl::StrCat("cannot create ", var.string(), ": ", ec.message()));
    }
    // Reachable by the server user: it must traverse var/ to reach pg/.
    chmod(var.c_str(), 0755);
  }
  const fs::path link = var / "pg";
  Layout layout;
  if (fs::is_symlink(link)) {
    layout.cluster_dir = fs::read_symlink(link).string();
  } else {
    layout.cluster_dir = link.string();
    if (create && !fs::exists(link)) {
      if (absl::Status s =
              MakePrivateDir(layout.cluster_dir, options_.server_user);
          !s.ok()) {
        return s;
      }
      if (RunningAsRoot()) {
        absl::StatusOr<CommandResult> probe = RunCommand(
            {"test", "-w", layout.cluster_dir, "-a", "-x", layout.cluster_dir},
            options_.server_user);
        if (!probe.ok()) return probe.status();
        if (probe->exit_code != 0) {
          // An ancestor of var/ is closed to the server user: keep the
          // cluster where it can reach it, and point var/pg there.
          fs::remove(link, ec);
          const fs::path home =
              fs::path("/var/lib/simcov/clusters") / Hash16(var.string());
          fs::create_directories(home.parent_path(), ec);
          if (ec) {
            return absl::InternalError(absl::StrCat("cannot create ",
                                                    home.parent_path().string(),
                                                    ": ", ec.message()));
          }
          if (absl::Status s =
                  MakePrivateDir(home.string(), options_.server_user);
              !s.ok()) {
            return s;
          }
          fs::create_directory_symlink(home, link, ec);
          if (ec) {
            return absl::InternalError(
                absl::StrCat("cannot link ", link.string(), " to ",
                             home.string(), ": ", ec.message()));
          }
          layout.cluster_dir = home.string();
        }
      }
    }
  }
  layout.data_dir = (fs::path(layout.cluster_dir) / "data").string();
  layout.log_file = (fs::path(layout.cluster_dir) / "server.log").string();
  layout.socket_dir = (fs::path(layout.cluster_dir) / "run").string();
  const std::string socket_name = absl::StrCat("/.s.PGSQL.", options_.port);
  if (layout.socket_dir.size() + socket_name.size() > kMaxSocketPath) {
    layout.socket_dir =
        absl::StrCat("/tmp/simcov-pg-", Hash16(layout.cluster_dir));
  }
  if (create) {
    if (absl::Status s =
            MakePrivateDir(layout.socket_dir, options_.server_user);
        !s.ok()) {
      return s;
    }
  }
  return layout;
}

std::string EmbeddedCluster::ConnInfoFor(const Layout& layout,
                                         const std::string& db) const {
  return absl::StrCat("host=", QuoteConnValue(layout.socket_dir),
                      " port=", options_.port, " dbname=", db,
                      " user=postgres");
}

bool EmbeddedCluster::Running(const Layout& layout) const {
  const std::string conninfo =
      absl::StrCat(ConnInfoFor(layout, "postgres"), " connect_timeout=5");
  return PQping(conninfo.c_str()) == PQPING_OK;
}

absl::Status EmbeddedCluster::InitDb(const Layout& layout) {
  std::vector<std::string> argv = {absl::StrCat(options_.bin_dir, "/initdb"),
                                   "-D",
                                   layout.data_dir,
                                   "-U",
                                   "postgres",
                                   "-A",
                                   "trust",
                                   "-E",
                                   "UTF8",
                                   "--no-locale"};
  if (!options_.durable) argv.push_back("--no-sync");
  absl::StatusOr<CommandResult> run = RunCommand(argv, options_.server_user);
  if (!run.ok()) return run.status();
  if (run->exit_code != 0) {
    return absl::InternalError(absl::StrCat("initdb of ", layout.data_dir,
                                            " failed (exit ", run->exit_code,
                                            "):\n", Tail(run->output, 15)));
  }
  std::string conf = absl::StrCat(
      "\n# simcov embedded cluster: unix socket only.\n"
      "listen_addresses = ''\n"
      "port = ",
      options_.port, "\n", "unix_socket_directories = '",
      absl::StrReplaceAll(layout.socket_dir, {{"'", "''"}}), "'\n",
      "unix_socket_permissions = 0700\n");
  if (!options_.durable) {
    absl::StrAppend(&conf,
                    "fsync = off\nsynchronous_commit = off\n"
                    "full_page_writes = off\n");
  }
  const std::string path = layout.data_dir + "/postgresql.conf";
  std::ofstream out(path, std::ios::app);
  out << conf;
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("cannot append to ", path));
  return absl::OkStatus();
}

absl::Status EmbeddedCluster::CreateDatabase(const Layout& layout) {
  const std::string conninfo = ConnInfoFor(layout, "postgres");
  PGconn* conn = PQconnectdb(conninfo.c_str());
  absl::Status status;
  if (PQstatus(conn) != CONNECTION_OK) {
    status = absl::UnavailableError(absl::StrCat(
        "cannot connect to the embedded cluster at ", layout.socket_dir, ": ",
        absl::StripTrailingAsciiWhitespace(PQerrorMessage(conn))));
    PQfinish(conn);
    return status;
  }
  const char* values[] = {options_.database.c_str()};
  PGresult* res =
      PQexecParams(conn, "SELECT 1 FROM pg_database WHERE datname = $1", 1,
                   nullptr, values, nullptr, nullptr, 0);
  if (PQresultStatus(res) != PGRES_TUPLES_OK) {
    status = absl::InternalError(
        absl::StrCat("cannot list databases: ",
                     absl::StripTrailingAsciiWhitespace(PQerrorMessage(conn))));
  } else if (PQntuples(res) == 0) {
    // An identifier cannot be a parameter; it is escaped (and Validate()
    // allows only [a-z0-9_]).
    char* ident = PQescapeIdentifier(conn, options_.database.c_str(),
                                     options_.database.size());
    const std::string sql = absl::StrCat("CREATE DATABASE ", ident);
    PQfreemem(ident);
    PGresult* created = PQexec(conn, sql.c_str());
    if (PQresultStatus(created) != PGRES_COMMAND_OK) {
      status = absl::InternalError(absl::StrCat(
          "cannot create database ", options_.database, ": ",
          absl::StripTrailingAsciiWhitespace(PQerrorMessage(conn))));
    }
    PQclear(created);
  }
  PQclear(res);
  PQfinish(conn);
  return status;
}

absl::Status EmbeddedCluster::Start() {
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  std::error_code ec;
  if (!fs::exists(options_.var_dir)) {
    fs::create_directories(options_.var_dir, ec);
    if (ec) {
      return absl::InternalError(
          absl::StrCat("cannot create ", options_.var_dir, ": ", ec.message()));
    }
    // Reachable by the server user: it must traverse var/ to reach pg/.
    chmod(options_.var_dir.c_str(), 0755);
  }
  absl::StatusOr<FileLock> lock =
      FileLock::Acquire((fs::path(options_.var_dir) / "pg.lock").string());
  if (!lock.ok()) return lock.status();
  absl::StatusOr<Layout> layout = ResolveLayout(/*create=*/true);
  if (!layout.ok()) return layout.status();
  if (!fs::exists(fs::path(layout->data_dir) / "PG_VERSION")) {
    if (absl::Status s = InitDb(*layout); !s.ok()) return s;
  }
  if (!Running(*layout)) {
    absl::StatusOr<CommandResult> run =
        RunCommand({absl::StrCat(options_.bin_dir, "/pg_ctl"), "-D",
                    layout->data_dir, "-l", layout->log_file, "-w", "-t",
                    absl::StrCat(options_.start_timeout_s), "-s", "start"},
                   options_.server_user);
    if (!run.ok()) return run.status();
    if (run->exit_code != 0 || !Running(*layout)) {
      return absl::UnavailableError(
          absl::StrCat("the embedded PostgreSQL in ", layout->data_dir,
                       " did not start (pg_ctl exit ", run->exit_code,
                       "): ", absl::StripTrailingAsciiWhitespace(run->output),
                       "\n", layout->log_file, ":\n",
                       Tail(ReadFileOrEmpty(layout->log_file), 15)));
    }
  }
  return CreateDatabase(*layout);
}

absl::Status EmbeddedCluster::Stop() {
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  if (!fs::exists(options_.var_dir)) return absl::OkStatus();
  absl::StatusOr<FileLock> lock =
      FileLock::Acquire((fs::path(options_.var_dir) / "pg.lock").string());
  if (!lock.ok()) return lock.status();
  absl::StatusOr<Layout> layout = ResolveLayout(/*create=*/false);
  if (!layout.ok()) return layout.status();
  const fs::path pid_file = fs::path(layout->data_dir) / "postmaster.pid";
  if (!fs::exists(pid_file)) return absl::OkStatus();
  absl::StatusOr<CommandResult> run =
      RunCommand({absl::StrCat(options_.bin_dir, "/pg_ctl"), "-D",
                  layout->data_dir, "-m", "fast", "-w", "-t",
                  absl::StrCat(options_.start_timeout_s), "-s", "stop"},
                 options_.server_user);
  if (!run.ok()) return run.status();
  if (run->exit_code != 0 && fs::exists(pid_file)) {
    return absl::InternalError(absl::StrCat(
        "pg_ctl stop of ", layout->data_dir, " failed (exit ", run->exit_code,
        "): ", absl::StripTrailingAsciiWhitespace(run->output)));
  }
  return absl::OkStatus();
}

absl::StatusOr<ClusterState> EmbeddedCluster::State() {
  absl::StatusOr<Layout> layout = ResolveLayout(/*create=*/false);
  if (!layout.ok()) return layout.status();
  ClusterState state;
  state.cluster_dir = layout->cluster_dir;
  state.data_dir = layout->data_dir;
  state.socket_dir = layout->socket_dir;
  state.log_file = layout->log_file;
  state.initialized = fs::exists(fs::path(layout->data_dir) / "PG_VERSION");
  state.running = state.initialized && Running(*layout);
  if (state.running) {
    std::ifstream pid_file(fs::path(layout->data_dir) / "postmaster.pid");
    int pid = 0;
    if (pid_file >> pid) state.pid = pid;
  }
  return state;
}

absl::StatusOr<std::string> EmbeddedCluster::ConnInfo() {
  absl::StatusOr<Layout> layout = ResolveLayout(/*create=*/false);
  if (!layout.ok()) return layout.status();
  return ConnInfoFor(*layout, options_.database);
}

absl::StatusOr<std::string> EmbeddedCluster::Url() {
  absl::StatusOr<Layout> layout = ResolveLayout(/*create=*/false);
  if (!layout.ok()) return layout.status();
  return absl::StrCat("postgresql:///", options_.database,
                      "?host=", PercentEncode(layout->socket_dir),
                      "&port=", options_.port, "&user=postgres");
}

}  // namespace simcov::storage
