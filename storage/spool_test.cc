#include "storage/spool.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "storage/mission_json.h"
#include "storage/open_store.h"
#include "storage/pg_store.h"
#include "storage/testing/sample_mission.h"
#include "storage/testing/status_testing.h"
#include "storage/testing/test_cluster.h"

namespace simcov::storage {
namespace {

namespace fs = std::filesystem;
using ::simcov::storage::testing::MakeSampleMission;
using ::simcov::storage::testing::TestCluster;

// The commands' var/ is the test cluster's directory, so the spool sits in
// <dir>/spool; the database is reached through --db.
class SpoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    TestCluster& tc = TestCluster::Get();
    SIMCOV_ASSERT_OK(tc.cluster().Start());
    setenv(kVarDirEnvVar, tc.dir().c_str(), /*overwrite=*/1);
    fs::remove_all(SpoolDir());
    conninfo_ = tc.NewDatabase();
  }

  // The one mission `store` holds (a failed assertion when it holds
  // another number of them).
  static absl::StatusOr<MissionRecord> OnlyMission(Store& store) {
    absl::StatusOr<MissionPage> page = store.ListMissions(MissionFilter{});
    if (!page.ok()) return page.status();
    if (page->total != 1) {
      return absl::FailedPreconditionError(
          absl::StrCat("expected 1 stored mission, got ", page->total));
    }
    return store.GetMission(page->missions[0].id);
  }

  int64_t StoredCount() {
    absl::StatusOr<std::unique_ptr<Store>> store =
        OpenStore(conninfo_, OpenOptions{.flush_spool = false});
    EXPECT_TRUE(store.ok()) << store.status();
    if (!store.ok()) return -1;
    absl::StatusOr<MissionPage> page = (*store)->ListMissions(MissionFilter{});
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? page->total : -1;
  }

  std::string conninfo_;
};

TEST_F(SpoolTest, DatabaseDownThenUpStoresTheMissionOnce) {
  EmbeddedCluster& cluster = TestCluster::Get().cluster();
  const MissionRecord record = MakeSampleMission(21);
  SIMCOV_ASSERT_OK(cluster.Stop());

  // The mission ends while the database is down: it goes to the spool.
  absl::StatusOr<SaveOutcome> outcome = SaveOrSpool(conninfo_, record);
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  EXPECT_FALSE(outcome->mission_id.has_value());
  EXPECT_EQ(outcome->store_error.code(), absl::StatusCode::kUnavailable)
      << outcome->store_error;
  const std::string expected_file = SpoolDir() + "/" + record.uid + ".json";
  EXPECT_EQ(outcome->spool_path, expected_file);
  ASSERT_EQ(SpooledFiles(SpoolDir()), std::vector<std::string>{expected_file});

  // The next command that reaches the database stores it and clears the file.
  SIMCOV_ASSERT_OK(cluster.Start());
  absl::StatusOr<std::unique_ptr<Store>> store = OpenStore(conninfo_);
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_TRUE(SpooledFiles(SpoolDir()).empty());
  absl::StatusOr<MissionRecord> back = OnlyMission(**store);
  ASSERT_TRUE(back.ok()) << back.status();
  MissionRecord expected = record;
  expected.id = back->id;
  EXPECT_TRUE(*back == expected);

  // A second flush finds nothing to do.
  absl::StatusOr<FlushReport> again = FlushSpool(**store, SpoolDir());
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->stored, 0);
  EXPECT_EQ(again->already_stored, 0);
  EXPECT_EQ(StoredCount(), 1);
}

TEST_F(SpoolTest, InterruptedFlushDoesNotStoreTwice) {
  const MissionRecord record = MakeSampleMission(22);
  // A flush that stored the mission but died before deleting its file.
  ASSERT_TRUE(SaveOrSpool(conninfo_, record).ok());
  ASSERT_TRUE(SpoolMission(record, SpoolDir()).ok());
  absl::StatusOr<std::unique_ptr<Store>> store =
      OpenStore(conninfo_, OpenOptions{.flush_spool = false});
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<FlushReport> report = FlushSpool(**store, SpoolDir());
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->stored, 0);
  EXPECT_EQ(report->already_stored, 1);
  EXPECT_TRUE(SpooledFiles(SpoolDir()).empty());
  EXPECT_EQ(StoredCount(), 1);
}

// A mission spooled by an older simcov, before planned_delta_px_per_m,
// agents_done_at_s, collision_s and object_distance_violations existed, is
// stored by the flush with their defaults.
TEST_F(SpoolTest, OldFormatFileIsStoredWithDefaults) {
  fs::create_directories(SpoolDir());
  const std::string uid = "3f0b6c1e-8d2a-4c55-9e7b-0a1d2c3e4f50";
  std::ofstream(SpoolDir() + "/" + uid + ".json")
      << ::simcov::storage::testing::OldFormatMissionJson();
  absl::StatusOr<std::unique_ptr<Store>> store =
      OpenStore(conninfo_, OpenOptions{.flush_spool = false});
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<FlushReport> report = FlushSpool(**store, SpoolDir());
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->stored, 1);
  EXPECT_TRUE(report->rejected.empty())
      << (report->rejected.empty() ? "" : report->rejected[0]);
  EXPECT_TRUE(SpooledFiles(SpoolDir()).empty());
  absl::StatusOr<MissionRecord> back = OnlyMission(**store);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->uid, uid);
  EXPECT_EQ(back->collisions, 1);
  EXPECT_EQ(back->separation_violations, 3);
  EXPECT_EQ(back->collision_s, 0);
  EXPECT_EQ(back->object_distance_violations, 0);
  EXPECT_FALSE(back->planned_delta_px_per_m.has_value());
  EXPECT_FALSE(back->agents_done_at_s.has_value());
}

TEST_F(SpoolTest, UnreadableFilesAreSetAsideWithTheReason) {
  fs::create_directories(SpoolDir());
  std::ofstream(SpoolDir() + "/broken.json") << "{not json";
  MissionRecord bad = MakeSampleMission(23);
  nlohmann::json j = ToJson(bad);
  j["variant"] = "QQ";
  std::ofstream(SpoolDir() + "/" + bad.uid + ".json") << j.dump();
  ASSERT_TRUE(SpoolMission(MakeSampleMission(24), SpoolDir()).ok());

  absl::StatusOr<std::unique_ptr<Store>> store =
      OpenStore(conninfo_, OpenOptions{.flush_spool = false});
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<FlushReport> report = FlushSpool(**store, SpoolDir());
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->stored, 1);
  ASSERT_EQ(report->rejected.size(), 2u);
  const std::string reasons = report->rejected[0] + "\n" + report->rejected[1];
  EXPECT_NE(reasons.find(bad.uid + ".json: variant: unknown variant 'QQ'"),
            std::string::npos)
      << reasons;
  EXPECT_NE(reasons.find("broken.json: not JSON"), std::string::npos)
      << reasons;
  EXPECT_TRUE(SpooledFiles(SpoolDir()).empty());
  EXPECT_TRUE(fs::exists(SpoolDir() + "/rejected/broken.json"));
}

TEST_F(SpoolTest, InvalidRecordIsNeitherStoredNorSpooledButKept) {
  MissionRecord bad = MakeSampleMission(25);
  bad.k = 0;
  absl::StatusOr<SaveOutcome> outcome = SaveOrSpool(conninfo_, bad);
  EXPECT_EQ(outcome.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(SpooledFiles(SpoolDir()).empty());
  EXPECT_EQ(StoredCount(), 0);
  // Nothing lost: the record waits under rejected/, and the error names the
  // field and the file.
  const fs::path kept = fs::path(SpoolDir()) / "rejected" / (bad.uid + ".json");
  EXPECT_TRUE(fs::exists(kept));
  EXPECT_NE(outcome.status().message().find("k"), std::string::npos);
  EXPECT_NE(outcome.status().message().find(kept.string()), std::string::npos)
      << outcome.status().message();
}

}  // namespace
}  // namespace simcov::storage
