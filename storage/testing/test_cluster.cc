#include "storage/testing/test_cluster.h"

#include <libpq-fe.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace simcov::storage::testing {
namespace {

std::string MakeTempDir() {
  char tmpl[] = "/tmp/simcov-pgtest-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) {
    std::perror("mkdtemp");
    std::abort();
  }
  // The server user must reach the cluster below it.
  chmod(tmpl, 0755);
  return tmpl;
}

ClusterOptions TestOptions(const std::string& dir) {
  ClusterOptions options;
  options.var_dir = dir;
  options.database = "simcov_test";
  options.durable = false;
  return options;
}

}  // namespace

TestCluster::TestCluster(std::string dir)
    : dir_(std::move(dir)), cluster_(TestOptions(dir_)) {}

TestCluster& TestCluster::Get() {
  static TestCluster* cluster = [] {
    auto* c = new TestCluster(MakeTempDir());
    if (absl::Status s = c->cluster_.Start(); !s.ok()) {
      std::fprintf(stderr, "cannot start the test PostgreSQL cluster: %s\n",
                   s.ToString().c_str());
      std::abort();
    }
    // Stop the server and delete its files when the binary exits.
    std::atexit([] { delete cluster; });
    return c;
  }();
  return *cluster;
}

TestCluster::~TestCluster() {
  if (absl::Status s = cluster_.Stop(); !s.ok()) {
    std::fprintf(stderr, "stopping the test cluster: %s\n",
                 s.ToString().c_str());
  }
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

std::string TestCluster::NewDatabase() {
  absl::StatusOr<std::string> base = cluster_.ConnInfo();
  if (!base.ok()) {
    std::fprintf(stderr, "%s\n", base.status().ToString().c_str());
    std::abort();
  }
  const std::string name = absl::StrCat("t", getpid(), "_", ++databases_);
  absl::StatusOr<std::string> created = ExecSql(
      *base, absl::StrCat("CREATE DATABASE ", name, " STRATEGY FILE_COPY"));
  if (!created.ok()) {
    std::fprintf(stderr, "%s\n", created.status().ToString().c_str());
    std::abort();
  }
  // Later keywords win in a libpq connection string.
  return absl::StrCat(*base, " dbname=", name);
}

absl::StatusOr<std::string> ExecSql(const std::string& conninfo,
                                    const std::string& sql) {
  PGconn* conn = PQconnectdb(conninfo.c_str());
  if (PQstatus(conn) != CONNECTION_OK) {
    absl::Status s =
        absl::UnavailableError(absl::StrCat("connect: ", PQerrorMessage(conn)));
    PQfinish(conn);
    return s;
  }
  PGresult* res = PQexec(conn, sql.c_str());
  absl::StatusOr<std::string> out;
  const ExecStatusType status = PQresultStatus(res);
  if (status == PGRES_TUPLES_OK) {
    out = PQntuples(res) > 0 ? std::string(PQgetvalue(res, 0, 0)) : "";
  } else if (status == PGRES_COMMAND_OK) {
    out = std::string();
  } else {
    out = absl::InternalError(absl::StrCat(
        sql, ": ", absl::StripTrailingAsciiWhitespace(PQerrorMessage(conn))));
  }
  PQclear(res);
  PQfinish(conn);
  return out;
}

}  // namespace simcov::storage::testing
