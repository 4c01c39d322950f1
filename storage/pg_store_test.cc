#include "storage/pg_store.h"

#include <thread>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "storage/migrations.h"
#include "storage/mission_json.h"
#include "storage/testing/sample_mission.h"
#include "storage/testing/status_testing.h"
#include "storage/testing/test_cluster.h"

namespace simcov::storage {
namespace {

using ::simcov::storage::testing::ExecSql;
using ::simcov::storage::testing::MakeSampleMission;
using ::simcov::storage::testing::SampleShape;
using ::simcov::storage::testing::TestCluster;

constexpr const char* kTables[] = {
    "studies",          "missions",       "mission_objects", "mission_drones",
    "mission_messages", "role_intervals", "captures",        "trajectories"};

constexpr const char* kHostile = "'; DROP TABLE missions; --";

std::unique_ptr<PgStore> Connect(const std::string& conninfo,
                                 PgStoreOptions options = {}) {
  options.conninfo = conninfo;
  absl::StatusOr<std::unique_ptr<PgStore>> store =
      PgStore::Connect(std::move(options));
  EXPECT_TRUE(store.ok()) << store.status();
  return store.ok() ? std::move(*store) : nullptr;
}

int64_t Count(const std::string& conninfo, const std::string& table) {
  absl::StatusOr<std::string> n =
      ExecSql(conninfo, absl::StrCat("SELECT count(*) FROM ", table));
  EXPECT_TRUE(n.ok()) << n.status();
  return n.ok() ? std::stoll(*n) : -1;
}

// Each test gets a fresh, empty, migrated database on the binary's cluster.
class PgStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    conninfo_ = TestCluster::Get().NewDatabase();
    store_ = Connect(conninfo_);
    ASSERT_NE(store_, nullptr);
    SIMCOV_ASSERT_OK(store_->Migrate());
  }

  MissionRecord Small(uint64_t seed) {
    SampleShape shape;
    shape.timelines = false;
    return MakeSampleMission(seed, shape);
  }

  std::string conninfo_;
  std::unique_ptr<PgStore> store_;
};

TEST(PgStoreMigrations, FromEmptyAndReapplied) {
  const std::string conninfo = TestCluster::Get().NewDatabase();
  std::unique_ptr<PgStore> store = Connect(conninfo);
  ASSERT_NE(store, nullptr);
  ASSERT_EQ(*store->SchemaVersion(), 0);
  EXPECT_EQ(*ExecSql(conninfo, "SELECT to_regclass('missions') IS NULL"), "t");

  SIMCOV_ASSERT_OK(store->Migrate());
  const int newest = static_cast<int>(EmbeddedMigrations().size());
  ASSERT_GE(newest, 1);
  EXPECT_EQ(*store->SchemaVersion(), newest);
  for (const char* table : kTables)
    EXPECT_EQ(Count(conninfo, table), 0) << table;

  SIMCOV_ASSERT_OK(store->Migrate());
  SIMCOV_ASSERT_OK(Connect(conninfo)->Migrate());
  EXPECT_EQ(Count(conninfo, "schema_migrations"), newest);
  EXPECT_EQ(*ExecSql(conninfo,
                     "SELECT name FROM schema_migrations "
                     "WHERE version = 1"),
            "0001_initial");
}

TEST(PgStoreMigrations, MigrateToStopsAtTheVersionAskedFor) {
  const std::string conninfo = TestCluster::Get().NewDatabase();
  std::unique_ptr<PgStore> store = Connect(conninfo);
  ASSERT_NE(store, nullptr);
  SIMCOV_ASSERT_OK(store->MigrateTo(1));
  EXPECT_EQ(*store->SchemaVersion(), 1);
  EXPECT_EQ(*ExecSql(conninfo, "SELECT to_regclass('missions') IS NULL"), "f");
  SIMCOV_ASSERT_OK(store->Migrate());
  const int newest = static_cast<int>(EmbeddedMigrations().size());
  EXPECT_EQ(*store->SchemaVersion(), newest);
  SIMCOV_ASSERT_OK(store->MigrateTo(1));  // never back
  EXPECT_EQ(*store->SchemaVersion(), newest);
  for (int bad : {0, newest + 1}) {
    absl::Status s = store->MigrateTo(bad);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(s.message().find(absl::StrCat("got ", bad)), std::string::npos)
        << s;
  }
}

TEST(PgStoreMigrations, ConcurrentMigratorsApplyEachMigrationOnce) {
  const std::string conninfo = TestCluster::Get().NewDatabase();
  constexpr int kProcesses = 4;
  std::vector<std::unique_ptr<PgStore>> stores;
  for (int i = 0; i < kProcesses; ++i) stores.push_back(Connect(conninfo));
  std::vector<absl::Status> results(kProcesses);
  std::vector<std::thread> threads;
  for (int i = 0; i < kProcesses; ++i) {
    threads.emplace_back([&, i] { results[i] = stores[i]->Migrate(); });
  }
  for (std::thread& t : threads) t.join();
  for (const absl::Status& s : results) EXPECT_TRUE(s.ok()) << s;
  EXPECT_EQ(Count(conninfo, "schema_migrations"),
            static_cast<int64_t>(EmbeddedMigrations().size()));
}

TEST(PgStoreMigrations, RefusesAChangedOrNewerSchema) {
  const std::string conninfo = TestCluster::Get().NewDatabase();
  std::unique_ptr<PgStore> store = Connect(conninfo);
  SIMCOV_ASSERT_OK(store->Migrate());

  ASSERT_TRUE(ExecSql(conninfo,
                      "UPDATE schema_migrations SET checksum = "
                      "'0000000000000000' WHERE version = 1")
                  .ok());
  absl::Status changed = store->Migrate();
  EXPECT_EQ(changed.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(changed.message().find("0001_initial"), std::string::npos)
      << changed;

  ASSERT_TRUE(ExecSql(conninfo,
                      "DELETE FROM schema_migrations; INSERT INTO "
                      "schema_migrations VALUES (999, '0999_future', 'x')")
                  .ok());
  absl::Status newer = store->Migrate();
  EXPECT_EQ(newer.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(newer.message().find("schema version 999"), std::string::npos)
      << newer;
}

// Migration 3 over a database of version 2 holding missions of every old
// status: the new columns take their defaults, the old rows still read and
// validate, 'incomplete_coverage' is accepted and an unknown status still
// refused.
TEST(PgStoreMigrations, TruthAndSafetyColumnsOverOldRows) {
  const std::string conninfo = TestCluster::Get().NewDatabase();
  std::unique_ptr<PgStore> store = Connect(conninfo);
  ASSERT_NE(store, nullptr);
  SIMCOV_ASSERT_OK(store->MigrateTo(2));
  ASSERT_EQ(*store->SchemaVersion(), 2);
  EXPECT_EQ(*ExecSql(conninfo,
                     "SELECT count(*) FROM information_schema.columns WHERE "
                     "table_name = 'missions' AND column_name = 'collision_s'"),
            "0");
  // Version 2's columns only, as simcov wrote them then.
  ASSERT_TRUE(
      ExecSql(conninfo,
              "INSERT INTO missions (uid, scenario, scenario_hash, "
              "software_version, config, variant, k, drones, seed, status, "
              "started_at, ended_at, completed, mission_time_s, "
              "coverage_fraction, mean_delta_px_per_m, messages_sent, "
              "messages_delivered, messages_dropped, collisions, "
              "separation_violations, wall_time_s, sim_speed_factor) "
              "SELECT ('00000000-0000-4000-8000-00000000000' || i)::uuid, "
              "'A', 'h', '0.1.0', '{}', 'AD', 2, 4, i, s, "
              "'2026-12-01T08:00:00Z', '2026-12-01T08:00:05Z', "
              "s = 'completed', 100 + i, 0.5, 300.5, 10, 9, 1, i, 2 * i, 5, "
              "20 FROM unnest(ARRAY['completed', 'time_limit', 'failed', "
              "'interrupted']) WITH ORDINALITY AS t(s, i)")
          .ok());
  absl::StatusOr<std::string> early = ExecSql(
      conninfo,
      "UPDATE missions SET status = 'incomplete_coverage' WHERE id = 2");
  EXPECT_FALSE(early.ok()) << "version 2 knows no 'incomplete_coverage'";
  EXPECT_NE(early.status().message().find("missions_status_check"),
            std::string::npos)
      << early.status();

  SIMCOV_ASSERT_OK(store->Migrate());
  EXPECT_EQ(*store->SchemaVersion(), 3);
  EXPECT_EQ(*ExecSql(conninfo,
                     "SELECT name FROM schema_migrations WHERE version = 3"),
            "0003_truth_and_safety");
  const MissionStatus old_statuses[] = {
      MissionStatus::kCompleted, MissionStatus::kTimeLimit,
      MissionStatus::kFailed, MissionStatus::kInterrupted};
  for (int64_t id = 1; id <= 4; ++id) {
    absl::StatusOr<MissionRecord> r = store->GetMission(id);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->status, old_statuses[id - 1]) << id;
    EXPECT_EQ(r->collisions, id);
    EXPECT_EQ(r->separation_violations, 2 * id);
    EXPECT_EQ(r->mean_delta_px_per_m, 300.5);
    EXPECT_FALSE(r->planned_delta_px_per_m.has_value()) << id;
    EXPECT_FALSE(r->agents_done_at_s.has_value()) << id;
    EXPECT_EQ(r->collision_s, 0) << id;
    EXPECT_EQ(r->object_distance_violations, 0) << id;
    EXPECT_TRUE(Validate(*r).ok()) << Validate(*r);
  }
  absl::StatusOr<MissionPage> page = store->ListMissions(MissionFilter{});
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->total, 4);
  EXPECT_EQ(page->missions[0].collision_s, 0);
  EXPECT_FALSE(page->missions[0].agents_done_at_s.has_value());

  // The new status, through the store and as plain SQL; a bad one refused.
  MissionRecord incomplete = MakeSampleMission(6);
  ASSERT_EQ(incomplete.status, MissionStatus::kIncompleteCoverage);
  absl::StatusOr<SaveResult> saved = store->SaveMission(incomplete);
  ASSERT_TRUE(saved.ok()) << saved.status();
  EXPECT_EQ(store->GetMission(saved->id)->status,
            MissionStatus::kIncompleteCoverage);
  EXPECT_TRUE(ExecSql(conninfo,
                      "UPDATE missions SET status = 'incomplete_coverage', "
                      "completed = false WHERE id = 2")
                  .ok());
  absl::StatusOr<std::string> bad =
      ExecSql(conninfo, "UPDATE missions SET status = 'done' WHERE id = 1");
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("missions_status_check"),
            std::string::npos)
      << bad.status();
  for (const char* column :
       {"collision_s", "object_distance_violations", "agents_done_at_s"}) {
    absl::StatusOr<std::string> negative = ExecSql(
        conninfo,
        absl::StrCat("UPDATE missions SET ", column, " = -1 WHERE id = 1"));
    EXPECT_FALSE(negative.ok()) << column;
  }
}

TEST_F(PgStoreTest, MissionRoundTripsExactly) {
  for (uint64_t seed : {0, 1, 6}) {
    MissionRecord record = MakeSampleMission(seed);
    record.seed = 18446744073709551615ull - seed;
    record.study = "round-trip";
    record.run_index = static_cast<int>(seed);
    record.mean_delta_px_per_m =
        seed == 6 ? std::nullopt : record.mean_delta_px_per_m;
    // Seed 6 ended with incomplete coverage (agents done); nothing else
    // unset.
    record.planned_delta_px_per_m =
        seed == 6 ? std::nullopt : record.planned_delta_px_per_m;
    record.collisions = static_cast<int64_t>(seed) + 1;
    record.collision_s = 0.1 * (static_cast<double>(seed) + 1) / 3;
    record.object_distance_violations = 1000000007LL * seed;
    record.config_json = R"({"note":"quotes \" and \\ and ünïcode","x":[1,2]})";
    absl::StatusOr<SaveResult> saved = store_->SaveMission(record);
    ASSERT_TRUE(saved.ok()) << saved.status();
    EXPECT_TRUE(saved->inserted);
    absl::StatusOr<MissionRecord> back = store_->GetMission(saved->id);
    ASSERT_TRUE(back.ok()) << back.status();
    record.id = saved->id;
    EXPECT_TRUE(*back == record) << "seed " << seed;
    EXPECT_EQ(ToJson(*back).dump(), ToJson(record).dump());
    if (seed == 6) {
      EXPECT_EQ(back->status, MissionStatus::kIncompleteCoverage);
      EXPECT_TRUE(back->agents_done_at_s.has_value());
      EXPECT_FALSE(back->planned_delta_px_per_m.has_value());
    }
  }
  EXPECT_EQ(Count(conninfo_, "trajectories"), 3 * 8 * 600);
}

TEST_F(PgStoreTest, SavingTheSameUidTwiceStoresOnce) {
  const MissionRecord record = MakeSampleMission(3);
  absl::StatusOr<SaveResult> first = store_->SaveMission(record);
  absl::StatusOr<SaveResult> second = store_->SaveMission(record);
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_TRUE(first->inserted);
  EXPECT_FALSE(second->inserted);
  EXPECT_EQ(first->id, second->id);
  EXPECT_EQ(Count(conninfo_, "missions"), 1);
  EXPECT_EQ(Count(conninfo_, "trajectories"), 8 * 600);
}

TEST_F(PgStoreTest, GetUnknownIdIsNotFound) {
  EXPECT_EQ(store_->GetMission(12345).status().code(),
            absl::StatusCode::kNotFound);
}

// A failure after any write step rolls the whole mission back.
class PgStoreAtomicityTest : public PgStoreTest,
                             public ::testing::WithParamInterface<const char*> {
};

TEST_P(PgStoreAtomicityTest, FailureAfterStepLeavesNothing) {
  const std::string failing_step = GetParam();
  PgStoreOptions options;
  std::vector<std::string> steps;
  options.after_write_step = [&](absl::string_view step) {
    steps.emplace_back(step);
    if (step == failing_step) {
      return absl::AbortedError(absl::StrCat("injected after ", step));
    }
    return absl::OkStatus();
  };
  std::unique_ptr<PgStore> faulty = Connect(conninfo_, options);
  MissionRecord record = MakeSampleMission(5);
  record.study = "atomic";
  const absl::Status s = faulty->SaveMission(record).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kAborted) << s;
  EXPECT_EQ(steps.back(), failing_step);
  for (const char* table : kTables) {
    EXPECT_EQ(Count(conninfo_, table), 0) << table << " after " << failing_step;
  }
  // The connection was left clean: the same call fails the same way again
  // (not with "current transaction is aborted"), and another store saves it.
  EXPECT_EQ(faulty->SaveMission(record).status().code(),
            absl::StatusCode::kAborted);
  absl::StatusOr<SaveResult> retried = store_->SaveMission(record);
  ASSERT_TRUE(retried.ok()) << retried.status();
  EXPECT_TRUE(retried->inserted);
  EXPECT_EQ(Count(conninfo_, "missions"), 1);
}

INSTANTIATE_TEST_SUITE_P(EveryStep, PgStoreAtomicityTest,
                         ::testing::Values("mission", "objects", "drones",
                                           "messages", "role_intervals",
                                           "captures", "trajectories"));

TEST_F(PgStoreTest, ConstraintViolationInTheLastRowsRollsBack) {
  MissionRecord record = MakeSampleMission(7);
  record.study = "violations";
  // The very last trajectory sample repeats (drone, t_s) of an earlier one:
  // the primary key rejects it at the end of the COPY.
  TrajectorySample duplicate = record.trajectories.front();
  duplicate.x_m += 1;
  record.trajectories.push_back(duplicate);
  ASSERT_TRUE(Validate(record).ok());
  const absl::Status s = store_->SaveMission(record).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_NE(s.message().find("trajectories"), std::string::npos) << s;
  for (const char* table : kTables)
    EXPECT_EQ(Count(conninfo_, table), 0) << table;
}

TEST_F(PgStoreTest, HostileFilterValuesAreJustValues) {
  for (uint64_t seed = 0; seed < 4; ++seed) {
    ASSERT_TRUE(store_->SaveMission(Small(seed)).ok());
  }
  MissionRecord hostile = Small(10);
  hostile.scenario = kHostile;
  hostile.study = kHostile;
  ASSERT_TRUE(store_->SaveMission(hostile).ok());

  MissionFilter by_scenario;
  by_scenario.scenario = "A' OR '1'='1";
  absl::StatusOr<MissionPage> none = store_->ListMissions(by_scenario);
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_EQ(none->total, 0);

  MissionFilter exact;
  exact.scenario = kHostile;
  exact.study = kHostile;
  absl::StatusOr<MissionPage> page = store_->ListMissions(exact);
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->total, 1);
  EXPECT_EQ(page->missions[0].scenario, kHostile);
  EXPECT_EQ(page->missions[0].study, kHostile);

  absl::StatusOr<StudySummary> summary = store_->SummariseStudy(kHostile);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->cells.size(), 1u);
  absl::StatusOr<bool> has = store_->HasRun(
      kHostile, RunKey{.scenario = "x'; --", .variant = Variant::kAD});
  ASSERT_TRUE(has.ok()) << has.status();
  EXPECT_FALSE(*has);

  EXPECT_EQ(Count(conninfo_, "missions"), 5);
}

TEST_F(PgStoreTest, ListMissionsFiltersPagesAndCounts) {
  // 24 missions: variants cycle with the seed, k and m vary.
  for (uint64_t seed = 0; seed < 24; ++seed) {
    SampleShape shape;
    shape.timelines = false;
    shape.k = 1 + static_cast<int>(seed % 3);
    shape.drones = 2 + 2 * static_cast<int>(seed % 4);
    MissionRecord r = MakeSampleMission(seed, shape);
    if (seed < 8) r.study = "s1";
    r.collisions = static_cast<int64_t>(seed % 5);
    r.collision_s = 0.25 * static_cast<double>(seed % 5);
    r.separation_violations = static_cast<int64_t>(seed + 1);
    r.object_distance_violations = static_cast<int64_t>(2 * seed + 1);
    r.planned_delta_px_per_m = 400.0 + static_cast<double>(seed) / 3;
    ASSERT_TRUE(store_->SaveMission(r).ok());
  }
  auto list = [&](const MissionFilter& f) {
    absl::StatusOr<MissionPage> page = store_->ListMissions(f);
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? *page : MissionPage{};
  };
  MissionFilter all;
  all.limit = 10;
  MissionPage first = list(all);
  EXPECT_EQ(first.total, 24);
  ASSERT_EQ(first.missions.size(), 10u);
  for (size_t i = 1; i < first.missions.size(); ++i) {
    EXPECT_GT(first.missions[i - 1].id, first.missions[i].id);  // newest first
  }
  all.offset = 20;
  EXPECT_EQ(list(all).missions.size(), 4u);

  MissionFilter f;
  f.variant = Variant::kSB;  // seeds 2, 6, 10, 14, 18, 22
  EXPECT_EQ(list(f).total, 6);
  f.k = 3;  // seed % 3 == 2: 2, 14
  EXPECT_EQ(list(f).total, 2);
  f.drones = 6;  // seed % 4 == 2: 2, 14 both
  EXPECT_EQ(list(f).total, 2);
  f.scenario = "A";  // even seeds: both
  EXPECT_EQ(list(f).total, 2);
  f.study = "s1";  // seeds < 8: 2
  MissionPage one = list(f);
  ASSERT_EQ(one.total, 1);
  EXPECT_EQ(one.missions[0].seed, 2u);
  EXPECT_EQ(one.missions[0].variant, Variant::kSB);
  EXPECT_EQ(one.missions[0].k, 3);
  EXPECT_EQ(one.missions[0].drones, 6);
  EXPECT_EQ(one.missions[0].collisions, 2);
  EXPECT_EQ(one.missions[0].collision_s, 0.5);
  EXPECT_EQ(one.missions[0].separation_violations, 3);
  EXPECT_EQ(one.missions[0].object_distance_violations, 5);
  EXPECT_EQ(one.missions[0].planned_delta_px_per_m, 400.0 + 2.0 / 3);
  const MissionRecord two = MakeSampleMission(2);  // completed, seed % 3 != 0
  EXPECT_EQ(one.missions[0].status, MissionStatus::kCompleted);
  EXPECT_EQ(one.missions[0].mean_delta_px_per_m, two.mean_delta_px_per_m);
  ASSERT_TRUE(two.agents_done_at_s.has_value());
  EXPECT_EQ(one.missions[0].agents_done_at_s, two.agents_done_at_s);

  // Sample missions start 977 s apart with the seed.
  MissionFilter since;
  since.since = MakeSampleMission(20).started_at;
  EXPECT_EQ(list(since).total, 4);

  MissionFilter bad;
  bad.limit = 0;
  EXPECT_EQ(store_->ListMissions(bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(PgStoreTest, ListMissionsPagesByCursorLikeByOffset) {
  // 23 missions, every third in study "s1"; pages of 5 walked by offset and
  // by cursor, older and back newer, with and without a filter.
  for (uint64_t seed = 0; seed < 23; ++seed) {
    SampleShape shape;
    shape.timelines = false;
    MissionRecord r = MakeSampleMission(seed, shape);
    if (seed % 3 == 0) r.study = "s1";
    ASSERT_TRUE(store_->SaveMission(r).ok());
  }
  auto list = [&](const MissionFilter& f) {
    absl::StatusOr<MissionPage> page = store_->ListMissions(f);
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? *page : MissionPage{};
  };
  auto ids = [](const MissionPage& p) {
    std::vector<int64_t> out;
    for (const MissionSummary& m : p.missions) out.push_back(m.id);
    return out;
  };
  for (const std::optional<std::string>& study :
       {std::optional<std::string>(), std::optional<std::string>("s1")}) {
    SCOPED_TRACE(study.value_or("all"));
    MissionFilter by_offset;
    by_offset.study = study;
    by_offset.limit = 5;
    const int64_t total = list(by_offset).total;
    EXPECT_EQ(total, study ? 8 : 23);
    std::vector<std::vector<int64_t>> pages;
    for (by_offset.offset = 0; by_offset.offset < total;
         by_offset.offset += 5) {
      MissionPage p = list(by_offset);
      EXPECT_EQ(p.newer, by_offset.offset);
      pages.push_back(ids(p));
    }
    // Older, by cursor: the same pages, each knowing its offset.
    MissionFilter by_cursor;
    by_cursor.study = study;
    by_cursor.limit = 5;
    MissionPage p = list(by_cursor);
    for (size_t i = 0; i < pages.size(); ++i) {
      ASSERT_EQ(ids(p), pages[i]) << "page " << i;
      EXPECT_EQ(p.total, total);
      EXPECT_EQ(p.newer, static_cast<int64_t>(5 * i));
      by_cursor.before_id = p.missions.back().id;
      p = list(by_cursor);
    }
    EXPECT_TRUE(p.missions.empty());
    EXPECT_EQ(p.newer, total);
    // Newer, by cursor, from the last page back to the first.
    by_cursor.before_id.reset();
    by_cursor.after_id = 0;  // the oldest page: newer than nothing
    p = list(by_cursor);
    EXPECT_EQ(ids(p).size(), 5u);
    EXPECT_EQ(p.newer, total - 5);
    by_cursor.after_id = pages.back().front();
    for (size_t i = pages.size() - 1; i-- > 0;) {
      p = list(by_cursor);
      ASSERT_EQ(ids(p), pages[i]) << "page " << i;
      EXPECT_EQ(p.newer, static_cast<int64_t>(5 * i));
      by_cursor.after_id = p.missions.front().id;
    }
    p = list(by_cursor);
    EXPECT_TRUE(p.missions.empty());
    EXPECT_EQ(p.newer, 0);
  }

  MissionFilter both;
  both.before_id = 5;
  both.after_id = 1;
  EXPECT_EQ(store_->ListMissions(both).status().code(),
            absl::StatusCode::kInvalidArgument);
  MissionFilter with_offset;
  with_offset.before_id = 5;
  with_offset.offset = 5;
  absl::Status s = store_->ListMissions(with_offset).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("offset"), std::string::npos) << s;
  MissionFilter zero;
  zero.before_id = 0;
  EXPECT_EQ(store_->ListMissions(zero).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(PgStoreTest, StudySummaryAndResume) {
  // Cell (A, AD, k=2, m=8): mission times t0..t2; two more runs that did
  // not complete (time limit, incomplete coverage). Safety per run:
  const int64_t collisions[] = {0, 2, 0, 1, 0};
  const double collision_s[] = {0, 1.25, 0, 0.5, 0};
  const int64_t separation[] = {1, 0, 3, 0, 0};
  const int64_t object_distance[] = {0, 0, 2, 5, 4};
  std::vector<double> times;
  for (int run = 0; run < 5; ++run) {
    MissionRecord r = Small(static_cast<uint64_t>(4 * run));  // A, AD
    r.uid = NewUuid();
    r.study = "paper";
    r.run_index = run;
    r.agents_done_at_s.reset();
    if (run == 3) {
      r.status = MissionStatus::kTimeLimit;
      r.completed = false;
    } else if (run == 4) {
      r.status = MissionStatus::kIncompleteCoverage;
      r.completed = false;
      r.agents_done_at_s = r.mission_time_s;
    } else {
      times.push_back(r.mission_time_s);
    }
    r.collisions = collisions[run];
    r.collision_s = collision_s[run];
    r.separation_violations = separation[run];
    r.object_distance_violations = object_distance[run];
    SIMCOV_ASSERT_OK(store_->SaveMission(r).status());
  }
  MissionRecord ob = Small(1);  // B, OB
  ob.study = "paper";
  ob.run_index = 0;
  ASSERT_TRUE(store_->SaveMission(ob).ok());

  absl::StatusOr<StudySummary> summary = store_->SummariseStudy("paper");
  ASSERT_TRUE(summary.ok()) << summary.status();
  ASSERT_EQ(summary->cells.size(), 2u);
  const StudyCell& ad = summary->cells[0];
  EXPECT_EQ(ad.scenario, "A");
  EXPECT_EQ(ad.variant, Variant::kAD);
  EXPECT_EQ(ad.runs, 5);
  EXPECT_EQ(ad.completed, 3);
  EXPECT_EQ(ad.time_limit, 1);
  EXPECT_EQ(ad.incomplete_coverage, 1);
  EXPECT_EQ(ad.failed, 0);
  EXPECT_EQ(ad.interrupted, 0);
  // Safety over all five runs, whatever their end.
  EXPECT_EQ(ad.with_collision, 2);
  EXPECT_EQ(ad.collisions, 3);
  EXPECT_EQ(ad.collision_s, 1.75);
  EXPECT_EQ(ad.separation_violations, 4);
  EXPECT_EQ(ad.object_distance_violations, 11);
  const double mean = (times[0] + times[1] + times[2]) / 3;
  double var = 0;
  for (double t : times) var += (t - mean) * (t - mean);
  EXPECT_NEAR(ad.mission_time_s.mean, mean, 1e-9);
  EXPECT_NEAR(ad.mission_time_s.stddev, std::sqrt(var / 2), 1e-9);
  EXPECT_EQ(ad.mission_time_s.n, 3);
  EXPECT_EQ(summary->cells[1].scenario, "B");
  EXPECT_EQ(summary->cells[1].mission_time_s.stddev, 0);  // n = 1
  EXPECT_EQ(summary->cells[1].runs, 1);
  EXPECT_EQ(summary->cells[1].with_collision, 0);
  ASSERT_EQ(summary->delta_by_variant.size(), 2u);
  EXPECT_EQ(summary->delta_by_variant[0].variant, Variant::kAD);
  EXPECT_EQ(summary->delta_by_variant[1].variant, Variant::kOB);

  RunKey key{.scenario = "A",
             .variant = Variant::kAD,
             .k = 2,
             .drones = 8,
             .run_index = 2};
  EXPECT_TRUE(*store_->HasRun("paper", key));
  key.run_index = 5;
  EXPECT_FALSE(*store_->HasRun("paper", key));
  key.run_index = 2;
  EXPECT_FALSE(*store_->HasRun("other", key));

  absl::StatusOr<std::vector<StudyInfo>> studies = store_->ListStudies();
  ASSERT_TRUE(studies.ok()) << studies.status();
  ASSERT_EQ(studies->size(), 1u);
  EXPECT_EQ((*studies)[0].missions, 6);
  EXPECT_EQ((*studies)[0].completed, 4);
  EXPECT_EQ(store_->SummariseStudy("nope").status().code(),
            absl::StatusCode::kNotFound);
}

TEST_F(PgStoreTest, UnreadableRowsNameColumnAndValue) {
  absl::StatusOr<SaveResult> saved = store_->SaveMission(MakeSampleMission(2));
  ASSERT_TRUE(saved.ok()) << saved.status();
  const std::string id = absl::StrCat(saved->id);

  ASSERT_TRUE(ExecSql(conninfo_,
                      "UPDATE missions SET mean_delta_px_per_m = "
                      "'NaN' WHERE id = " +
                          id)
                  .ok());
  absl::Status nan = store_->GetMission(saved->id).status();
  EXPECT_EQ(nan.code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(nan.message().find("missions.mean_delta_px_per_m of mission " + id +
                               " holds 'NaN'"),
            std::string::npos)
      << nan;

  ASSERT_TRUE(ExecSql(conninfo_,
                      "UPDATE trajectories SET yaw_rad = "
                      "'-Infinity' WHERE ord = 17")
                  .ok());
  ASSERT_TRUE(ExecSql(conninfo_,
                      "UPDATE missions SET mean_delta_px_per_m = "
                      "300 WHERE id = " +
                          id)
                  .ok());
  absl::Status inf = store_->GetMission(saved->id).status();
  EXPECT_NE(inf.message().find("trajectories.yaw_rad"), std::string::npos)
      << inf;
  EXPECT_NE(inf.message().find("-Infinity"), std::string::npos) << inf;

  ASSERT_TRUE(
      ExecSql(conninfo_,
              "UPDATE missions SET collision_s = 'NaN' WHERE id = " + id)
          .ok());
  absl::Status contact = store_->GetMission(saved->id).status();
  EXPECT_EQ(contact.code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(contact.message().find("missions.collision_s of mission " + id +
                                   " holds 'NaN'"),
            std::string::npos)
      << contact;
  ASSERT_TRUE(
      ExecSql(conninfo_, "UPDATE missions SET collision_s = 0 WHERE id = " + id)
          .ok());

  // A status this build does not know (a newer writer, say).
  ASSERT_TRUE(ExecSql(conninfo_,
                      "ALTER TABLE missions DROP CONSTRAINT "
                      "missions_status_check; UPDATE missions SET status = "
                      "'aborted' WHERE id = " +
                          id)
                  .ok());
  absl::Status unknown = store_->GetMission(saved->id).status();
  EXPECT_EQ(unknown.code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(unknown.message().find(
                "missions.status of mission " + id +
                " holds 'aborted': unknown status 'aborted' (known: "
                "completed, time_limit, incomplete_coverage, failed, "
                "interrupted)"),
            std::string::npos)
      << unknown;
  ASSERT_TRUE(
      ExecSql(conninfo_,
              "UPDATE missions SET status = 'completed' WHERE id = " + id)
          .ok());

  // A variant this build does not know (a newer writer, say).
  ASSERT_TRUE(ExecSql(conninfo_,
                      "ALTER TABLE missions DROP CONSTRAINT "
                      "missions_variant_check; UPDATE missions SET variant = "
                      "'XX' WHERE id = " +
                          id)
                  .ok());
  absl::Status variant = store_->ListMissions(MissionFilter{}).status();
  EXPECT_EQ(variant.code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(variant.message().find("missions.variant holds 'XX'"),
            std::string::npos)
      << variant;
}

TEST_F(PgStoreTest, ReconnectsAfterTheServerDropsTheConnection) {
  ASSERT_TRUE(store_->SaveMission(Small(1)).ok());
  ASSERT_TRUE(ExecSql(conninfo_,
                      "SELECT pg_terminate_backend(pid) FROM pg_stat_activity "
                      "WHERE datname = current_database() AND "
                      "pid <> pg_backend_pid()")
                  .ok());
  // The first call finds the connection gone; the next one reconnects.
  absl::StatusOr<MissionPage> lost = store_->ListMissions(MissionFilter{});
  if (!lost.ok()) {
    EXPECT_EQ(lost.status().code(), absl::StatusCode::kUnavailable)
        << lost.status();
  }
  absl::StatusOr<MissionPage> page = store_->ListMissions(MissionFilter{});
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_EQ(page->total, 1);
}

TEST(PgStoreConnect, UnreachableServerIsUnavailable) {
  PgStoreOptions options;
  options.conninfo = "host=/nonexistent/simcov port=5432 dbname=x";
  absl::StatusOr<std::unique_ptr<PgStore>> store = PgStore::Connect(options);
  EXPECT_EQ(store.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(store.status().message().find("host=/nonexistent/simcov"),
            std::string::npos)
      << store.status();
  options.conninfo = "host='unterminated";
  EXPECT_EQ(PgStore::Connect(options).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace simcov::storage
