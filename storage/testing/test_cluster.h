// A throwaway PostgreSQL cluster for tests: one per test binary, in a fresh
// temporary directory, unix socket only, fsync off; stopped and deleted when
// the binary exits.
#ifndef SIMCOV_STORAGE_TESTING_TEST_CLUSTER_H_
#define SIMCOV_STORAGE_TESTING_TEST_CLUSTER_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "storage/embedded_cluster.h"

namespace simcov::storage::testing {

class TestCluster {
 public:
  // The binary's cluster, started on first use; aborts the binary with the
  // reason when PostgreSQL cannot start (a test without it cannot pass).
  static TestCluster& Get();

  // A new empty database on the cluster; returns its conninfo.
  std::string NewDatabase();

  EmbeddedCluster& cluster() { return cluster_; }
  const std::string& dir() const { return dir_; }

  ~TestCluster();

 private:
  explicit TestCluster(std::string dir);

  std::string dir_;
  EmbeddedCluster cluster_;
  int databases_ = 0;
};

// Runs SQL text on the database of `conninfo` (test set-up only: corrupting
// rows, dropping constraints). Returns the first column of the first row,
// or "" when there is none.
absl::StatusOr<std::string> ExecSql(const std::string& conninfo,
                                    const std::string& sql);

}  // namespace simcov::storage::testing

#endif  // SIMCOV_STORAGE_TESTING_TEST_CLUSTER_H_
