#include "storage/embedded_cluster.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "storage/pg_store.h"
#include "storage/testing/sample_mission.h"
#include "storage/testing/status_testing.h"
#include "storage/testing/test_cluster.h"

namespace simcov::storage {
namespace {

namespace fs = std::filesystem;
using ::simcov::storage::testing::ExecSql;
using ::simcov::storage::testing::MakeSampleMission;
using ::simcov::storage::testing::TestCluster;

TEST(EmbeddedCluster, RunsOnAPrivateUnixSocketOnly) {
  EmbeddedCluster& cluster = TestCluster::Get().cluster();
  absl::StatusOr<ClusterState> state = cluster.State();
  ASSERT_TRUE(state.ok()) << state.status();
  EXPECT_TRUE(state->initialized);
  EXPECT_TRUE(state->running);
  ASSERT_TRUE(state->pid.has_value());
  EXPECT_GT(*state->pid, 1);
  EXPECT_EQ(state->cluster_dir, TestCluster::Get().dir() + "/pg");
  EXPECT_EQ(state->socket_dir, state->cluster_dir + "/run");
  EXPECT_TRUE(fs::exists(state->socket_dir + "/.s.PGSQL.5432"));

  struct stat st {};
  ASSERT_EQ(stat(state->socket_dir.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  if (geteuid() == 0) {
    // The server refuses root: the postgres user owns what it writes.
    struct stat data {};
    ASSERT_EQ(stat(state->data_dir.c_str(), &data), 0);
    EXPECT_NE(data.st_uid, 0u);
    EXPECT_EQ(data.st_uid, st.st_uid);
  }

  const std::string conninfo = *cluster.ConnInfo();
  EXPECT_EQ(*ExecSql(conninfo, "SHOW listen_addresses"), "");
  EXPECT_EQ(*ExecSql(conninfo, "SELECT current_database()"), "simcov_test");
  const std::string url = *cluster.Url();
  EXPECT_TRUE(absl::StartsWith(url, "postgresql:///simcov_test?host=%2Ftmp%2F"))
      << url;
  EXPECT_EQ(*ExecSql(url, "SELECT 42"), "42");
}

TEST(EmbeddedCluster, StartIsIdempotentAndDataSurvivesARestart) {
  EmbeddedCluster& cluster = TestCluster::Get().cluster();
  const int pid = *cluster.State()->pid;
  SIMCOV_ASSERT_OK(cluster.Start());
  EXPECT_EQ(*cluster.State()->pid, pid);  // reused, not restarted

  PgStoreOptions options;
  options.conninfo = TestCluster::Get().NewDatabase();
  std::unique_ptr<PgStore> store = *PgStore::Connect(options);
  SIMCOV_ASSERT_OK(store->Migrate());
  const MissionRecord record = MakeSampleMission(11);
  absl::StatusOr<SaveResult> saved = store->SaveMission(record);
  ASSERT_TRUE(saved.ok()) << saved.status();

  SIMCOV_ASSERT_OK(cluster.Stop());
  EXPECT_FALSE(cluster.State()->running);
  EXPECT_TRUE(cluster.State()->initialized);
  SIMCOV_ASSERT_OK(cluster.Stop());  // stopping a stopped cluster is fine
  SIMCOV_ASSERT_OK(cluster.Start());
  EXPECT_TRUE(cluster.State()->running);

  absl::StatusOr<MissionRecord> back = store->GetMission(saved->id);
  if (!back.ok()) back = store->GetMission(saved->id);  // after reconnecting
  ASSERT_TRUE(back.ok()) << back.status();
  MissionRecord expected = record;
  expected.id = saved->id;
  EXPECT_TRUE(*back == expected);
}

TEST(EmbeddedCluster, LongPathsMoveTheSocketToTmp) {
  const std::string deep =
      TestCluster::Get().dir() + "/" + std::string(90, 'd') + "/var";
  ClusterOptions options;
  options.var_dir = deep;
  EmbeddedCluster cluster(options);
  absl::StatusOr<std::string> conninfo = cluster.ConnInfo();
  ASSERT_TRUE(conninfo.ok()) << conninfo.status();
  EXPECT_TRUE(absl::StrContains(*conninfo, "host='/tmp/simcov-pg-"))
      << *conninfo;
  EXPECT_FALSE(cluster.State()->initialized);
  EXPECT_FALSE(cluster.State()->running);
}

TEST(EmbeddedCluster, RejectsBadOptions) {
  ClusterOptions options;
  options.var_dir = "/tmp/x";
  options.database = "simcov; DROP";
  EXPECT_EQ(EmbeddedCluster(options).Start().code(),
            absl::StatusCode::kInvalidArgument);
  options.database = "simcov";
  options.var_dir = "";
  EXPECT_EQ(EmbeddedCluster(options).Start().code(),
            absl::StatusCode::kInvalidArgument);
}

// Root with a checkout the postgres user cannot enter (e.g. under /root):
// the cluster moves to /var/lib/simcov and var/pg points there.
TEST(EmbeddedCluster, ClosedVarDirFallsBackForThePostgresUser) {
  if (geteuid() != 0) GTEST_SKIP() << "only root hands the cluster to postgres";
  const fs::path closed = fs::path(TestCluster::Get().dir()) / "closed";
  fs::create_directories(closed);
  ASSERT_EQ(chmod(closed.c_str(), 0700), 0);
  ClusterOptions options;
  options.var_dir = (closed / "var").string();
  options.durable = false;
  EmbeddedCluster cluster(options);
  const absl::Status started = cluster.Start();
  const fs::path link = closed / "var" / "pg";
  const std::string target =
      fs::is_symlink(link) ? fs::read_symlink(link).string() : "";
  EXPECT_TRUE(started.ok()) << started;
  EXPECT_TRUE(absl::StartsWith(target, "/var/lib/simcov/clusters/")) << target;
  if (started.ok()) {
    EXPECT_EQ(*ExecSql(*cluster.ConnInfo(), "SELECT 1"), "1");
  }
  SIMCOV_EXPECT_OK(cluster.Stop());
  if (!target.empty()) fs::remove_all(target);
}

}  // namespace
}  // namespace simcov::storage
