#include "services/dashboard/core/api.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "storage/mission_json.h"
#include "storage/testing/sample_mission.h"

namespace simcov::dashboard {
namespace {

using nlohmann::json;
using storage::MissionRecord;

// An in-memory store over sample records; `down` makes every call fail the
// way PgStore does when PostgreSQL is unreachable.
class FakeStore final : public storage::Store {
 public:
  struct State {
    std::mutex mutex;
    std::vector<MissionRecord> missions;  // ids 1..n
    bool down = false;
    std::optional<storage::MissionFilter> last_filter;
  };
  explicit FakeStore(std::shared_ptr<State> state) : state_(std::move(state)) {}

  absl::Status Migrate() override { return absl::OkStatus(); }
  absl::StatusOr<storage::SaveResult> SaveMission(
      const MissionRecord&) override {
    return absl::PermissionDeniedError("read-only");
  }
  absl::StatusOr<MissionRecord> GetMission(int64_t id) override {
    std::lock_guard lock(state_->mutex);
    if (state_->down) return Down();
    if (id < 1 || id > static_cast<int64_t>(state_->missions.size())) {
      return absl::NotFoundError("no mission");
    }
    return state_->missions[id - 1];
  }
  absl::StatusOr<storage::MissionPage> ListMissions(
      const storage::MissionFilter& f) override {
    std::lock_guard lock(state_->mutex);
    if (state_->down) return Down();
    state_->last_filter = f;
    // PgStore's semantics: newest first, keyset cursors, the page's offset.
    storage::MissionPage page;
    std::vector<const MissionRecord*> matching;  // newest first
    for (auto it = state_->missions.rbegin(); it != state_->missions.rend();
         ++it) {
      const MissionRecord& r = *it;
      if ((f.scenario && r.scenario != *f.scenario) ||
          (f.variant && r.variant != *f.variant) || (f.k && r.k != *f.k) ||
          (f.drones && r.drones != *f.drones) ||
          (f.study && r.study != *f.study)) {
        continue;
      }
      matching.push_back(&r);
    }
    page.total = static_cast<int64_t>(matching.size());
    size_t first = static_cast<size_t>(f.offset);
    if (f.before_id) {
      first = 0;
      while (first < matching.size() && matching[first]->id >= *f.before_id) {
        ++first;
      }
    } else if (f.after_id) {
      size_t newer = 0;
      while (newer < matching.size() && matching[newer]->id > *f.after_id) {
        ++newer;
      }
      first = newer > static_cast<size_t>(f.limit)
                  ? newer - static_cast<size_t>(f.limit)
                  : 0;
    }
    page.newer = static_cast<int64_t>(first);
    for (size_t i = first; i < matching.size() &&
                           static_cast<int>(page.missions.size()) < f.limit &&
                           (!f.after_id || matching[i]->id > *f.after_id);
         ++i) {
      const MissionRecord& r = *matching[i];
      storage::MissionSummary s;
      s.id = r.id;
      s.uid = r.uid;
      s.scenario = r.scenario;
      s.variant = r.variant;
      s.k = r.k;
      s.drones = r.drones;
      s.seed = r.seed;
      s.status = r.status;
      s.completed = r.completed;
      s.mission_time_s = r.mission_time_s;
      s.coverage_fraction = r.coverage_fraction;
      s.mean_delta_px_per_m = r.mean_delta_px_per_m;
      s.planned_delta_px_per_m = r.planned_delta_px_per_m;
      s.agents_done_at_s = r.agents_done_at_s;
      s.study = r.study;
      s.run_index = r.run_index;
      s.started_at = r.started_at;
      s.wall_time_s = r.wall_time_s;
      s.collisions = r.collisions;
      s.collision_s = r.collision_s;
      s.separation_violations = r.separation_violations;
      s.object_distance_violations = r.object_distance_violations;
      page.missions.push_back(s);
    }
    return page;
  }
  absl::StatusOr<std::vector<storage::StudyInfo>> ListStudies() override {
    std::lock_guard lock(state_->mutex);
    if (state_->down) return Down();
    return std::vector<storage::StudyInfo>{{"paper", {}, 3, 2}};
  }
  absl::StatusOr<storage::StudySummary> SummariseStudy(
      const std::string& name) override {
    std::lock_guard lock(state_->mutex);
    if (state_->down) return Down();
    if (name != "paper") return absl::NotFoundError("no study");
    storage::StudySummary s;
    s.name = name;
    storage::StudyCell cell;
    cell.scenario = "A";
    cell.variant = storage::Variant::kSB;
    cell.k = 2;
    cell.drones = 4;
    cell.runs = 3;
    cell.completed = 2;
    cell.incomplete_coverage = 1;
    cell.with_collision = 1;
    cell.collisions = 2;
    cell.collision_s = 0.75;
    cell.separation_violations = 3;
    cell.object_distance_violations = 4;
    cell.mission_time_s = {2, 410.5, 12.25};
    cell.mean_delta_px_per_m = {2, 300, 4};
    s.cells.push_back(cell);
    s.delta_by_variant.push_back({storage::Variant::kSB, {2, 300, 4}});
    return s;
  }
  absl::StatusOr<bool> HasRun(const std::string&,
                              const storage::RunKey&) override {
    return false;
  }

 private:
  static absl::Status Down() {
    return absl::UnavailableError(
        "cannot connect to PostgreSQL at host=/nowhere");
  }
  std::shared_ptr<State> state_;
};

class ApiTest : public ::testing::Test {
 protected:
  ApiTest()
      : state_(std::make_shared<FakeStore::State>()),
        pool_(
            [this]() -> absl::StatusOr<std::unique_ptr<storage::Store>> {
              if (refuse_connections_) {
                return absl::UnavailableError("connection refused");
              }
              return std::make_unique<FakeStore>(state_);
            },
            2),
        api_(pool_) {
    storage::testing::SampleShape shape;
    shape.drones = 3;
    shape.duration_s = 60;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      MissionRecord r = storage::testing::MakeSampleMission(seed, shape);
      r.id = static_cast<int64_t>(seed);
      state_->missions.push_back(r);
    }
  }

  ApiResponse Get(const std::string& path, QueryParams params = {}) {
    return api_.Get(path, params);
  }

  std::shared_ptr<FakeStore::State> state_;
  bool refuse_connections_ = false;
  StorePool pool_;
  Api api_;
};

TEST_F(ApiTest, ListsMissionsNewestFirstWithTotal) {
  ApiResponse r = Get("/api/missions");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.body["total"], 5);
  EXPECT_EQ(r.body["offset"], 0);
  EXPECT_EQ(r.body["limit"], 50);
  ASSERT_EQ(r.body["missions"].size(), 5u);
  EXPECT_EQ(r.body["missions"][0]["id"], 5);
  EXPECT_EQ(r.body["missions"][0]["variant"], "OB");  // seed 5 % 4 = 1
  EXPECT_EQ(r.body["missions"][0]["uid"], state_->missions[4].uid);
}

TEST_F(ApiTest, ListRowsCarryStatusResolutionsAndSafety) {
  MissionRecord& r = state_->missions[2];  // seed 3: time limit
  r.collisions = 3;
  r.collision_s = 1.25;
  r.separation_violations = 4;
  r.object_distance_violations = 6;
  r.planned_delta_px_per_m = 412.5;
  ApiResponse response = Get("/api/missions");
  ASSERT_EQ(response.status, 200) << response.body;
  const json& row = response.body["missions"][2];  // newest first: 5, 4, 3
  ASSERT_EQ(row["id"], 3);
  EXPECT_EQ(row["status"], "time_limit");
  EXPECT_EQ(row["completed"], false);
  EXPECT_EQ(row["collisions"], 3);
  EXPECT_EQ(row["collision_s"], 1.25);
  EXPECT_EQ(row["separation_violations"], 4);
  EXPECT_EQ(row["object_distance_violations"], 6);
  EXPECT_EQ(row["planned_delta_px_per_m"], 412.5);
  EXPECT_EQ(row["mean_delta_px_per_m"], *r.mean_delta_px_per_m);
  EXPECT_TRUE(row["agents_done_at_s"].is_null());
  // The same keys as `simcov missions list --json`.
  const json keys = storage::ToJson(storage::MissionSummary{});
  for (const auto& [key, value] : keys.items()) {
    EXPECT_TRUE(row.contains(key)) << key;
  }
}

TEST_F(ApiTest, PassesEveryFilterToTheStore) {
  ApiResponse r = Get("/api/missions", {{"scenario", "B"},
                                        {"variant", "SB"},
                                        {"k", "2"},
                                        {"drones", "3"},
                                        {"study", "paper"},
                                        {"since", "2026-12-01"},
                                        {"limit", "7"},
                                        {"offset", "14"}});
  ASSERT_EQ(r.status, 200) << r.body;
  ASSERT_TRUE(state_->last_filter.has_value());
  const storage::MissionFilter& f = *state_->last_filter;
  EXPECT_EQ(f.scenario, "B");
  EXPECT_EQ(f.variant, storage::Variant::kSB);
  EXPECT_EQ(f.k, 2);
  EXPECT_EQ(f.drones, 3);
  EXPECT_EQ(f.study, "paper");
  ASSERT_TRUE(f.since.has_value());
  EXPECT_EQ(storage::FormatTimestamp(*f.since), "2026-12-01T00:00:00.000000Z");
  EXPECT_EQ(f.limit, 7);
  EXPECT_EQ(f.offset, 14);
  EXPECT_EQ(r.body["limit"], 7);
  EXPECT_EQ(r.body["offset"], 14);
}

TEST_F(ApiTest, FilterNarrowsAndPages) {
  ApiResponse r = Get("/api/missions", {{"scenario", "A"}});  // even seeds
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.body["total"], 2);
  ASSERT_EQ(r.body["missions"].size(), 2u);
  EXPECT_EQ(r.body["missions"][0]["id"], 4);
  EXPECT_EQ(r.body["missions"][1]["id"], 2);
  r = Get("/api/missions", {{"limit", "2"}, {"offset", "2"}});
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.body["total"], 5);
  ASSERT_EQ(r.body["missions"].size(), 2u);
  EXPECT_EQ(r.body["missions"][0]["id"], 3);
}

TEST_F(ApiTest, PagesByCursorBothWays) {
  // Ids 5..1, pages of 2: [5 4] [3 2] [1].
  ApiResponse first = Get("/api/missions", {{"limit", "2"}});
  ASSERT_EQ(first.status, 200) << first.body;
  EXPECT_EQ(first.body["offset"], 0);
  EXPECT_EQ(first.body["next_before"], 4);
  EXPECT_TRUE(first.body["prev_after"].is_null());

  ApiResponse second = Get("/api/missions", {{"limit", "2"}, {"before", "4"}});
  ASSERT_EQ(second.status, 200) << second.body;
  ASSERT_TRUE(state_->last_filter.has_value());
  EXPECT_EQ(state_->last_filter->before_id, 4);
  EXPECT_FALSE(state_->last_filter->after_id.has_value());
  ASSERT_EQ(second.body["missions"].size(), 2u);
  EXPECT_EQ(second.body["missions"][0]["id"], 3);
  EXPECT_EQ(second.body["missions"][1]["id"], 2);
  EXPECT_EQ(second.body["offset"], 2);
  EXPECT_EQ(second.body["total"], 5);
  EXPECT_EQ(second.body["next_before"], 2);
  EXPECT_EQ(second.body["prev_after"], 3);

  ApiResponse last = Get("/api/missions", {{"limit", "2"}, {"before", "2"}});
  ASSERT_EQ(last.status, 200) << last.body;
  ASSERT_EQ(last.body["missions"].size(), 1u);
  EXPECT_EQ(last.body["missions"][0]["id"], 1);
  EXPECT_EQ(last.body["offset"], 4);
  EXPECT_TRUE(last.body["next_before"].is_null());
  EXPECT_EQ(last.body["prev_after"], 1);

  ApiResponse back = Get("/api/missions", {{"limit", "2"}, {"after", "1"}});
  ASSERT_EQ(back.status, 200) << back.body;
  EXPECT_EQ(state_->last_filter->after_id, 1);
  ASSERT_EQ(back.body["missions"].size(), 2u);
  EXPECT_EQ(back.body["missions"][0]["id"], 3);  // newest first, as always
  EXPECT_EQ(back.body["missions"][1]["id"], 2);
  EXPECT_EQ(back.body["offset"], 2);
  EXPECT_EQ(back.body["prev_after"], 3);

  // Past the oldest: empty, with a way back to what was there.
  ApiResponse beyond = Get("/api/missions", {{"limit", "2"}, {"before", "1"}});
  ASSERT_EQ(beyond.status, 200) << beyond.body;
  EXPECT_TRUE(beyond.body["missions"].empty());
  EXPECT_TRUE(beyond.body["next_before"].is_null());
  EXPECT_EQ(beyond.body["prev_after"], 0);

  // Offset pages carry cursors too, so a client can switch to them.
  ApiResponse by_offset =
      Get("/api/missions", {{"limit", "2"}, {"offset", "2"}});
  ASSERT_EQ(by_offset.status, 200) << by_offset.body;
  EXPECT_EQ(by_offset.body["next_before"], 2);
  EXPECT_EQ(by_offset.body["prev_after"], 3);
}

TEST_F(ApiTest, CursorsCannotBeCombined) {
  ApiResponse both = Get("/api/missions", {{"before", "4"}, {"after", "1"}});
  EXPECT_EQ(both.status, 400) << both.body;
  EXPECT_EQ(both.body["parameter"], "after");
  ApiResponse with_offset =
      Get("/api/missions", {{"before", "4"}, {"offset", "10"}});
  EXPECT_EQ(with_offset.status, 400) << with_offset.body;
  EXPECT_EQ(with_offset.body["parameter"], "offset");
  EXPECT_NE(with_offset.body["error"].get<std::string>().find("'before'"),
            std::string::npos);
  ApiResponse after_offset =
      Get("/api/missions", {{"after", "4"}, {"offset", "10"}});
  EXPECT_EQ(after_offset.status, 400) << after_offset.body;
  EXPECT_EQ(after_offset.body["parameter"], "offset");
  EXPECT_FALSE(state_->last_filter.has_value()) << "the store was queried";
  // offset=0 (or blank) is no offset.
  EXPECT_EQ(Get("/api/missions", {{"before", "4"}, {"offset", "0"}}).status,
            200);
  EXPECT_EQ(Get("/api/missions", {{"after", ""}, {"before", "4"}}).status, 200);
}

TEST_F(ApiTest, BlankParametersMeanNoFilter) {
  ApiResponse r = Get("/api/missions", {{"scenario", ""},
                                        {"variant", ""},
                                        {"k", ""},
                                        {"drones", ""},
                                        {"study", ""},
                                        {"limit", ""},
                                        {"offset", ""},
                                        {"before", ""},
                                        {"after", ""}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.body["total"], 5);
}

struct BadParam {
  std::string name, value;
};

class BadParameterTest : public ApiTest,
                         public ::testing::WithParamInterface<BadParam> {};

TEST_P(BadParameterTest, Is400NamingTheParameter) {
  const BadParam& p = GetParam();
  ApiResponse r = Get("/api/missions", {{p.name, p.value}});
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(r.body["code"], "INVALID_ARGUMENT");
  EXPECT_EQ(r.body["parameter"], p.name);
  const std::string message = r.body["error"];
  EXPECT_NE(message.find("'" + p.name + "'"), std::string::npos) << message;
  EXPECT_FALSE(state_->last_filter.has_value()) << "the store was queried";
}

INSTANTIATE_TEST_SUITE_P(
    EveryParameter, BadParameterTest,
    ::testing::Values(BadParam{"variant", "XX"}, BadParam{"variant", "ad"},
                      BadParam{"k", "0"}, BadParam{"k", "two"},
                      BadParam{"k", "2.5"}, BadParam{"k", " 2"},
                      BadParam{"drones", "-1"},
                      BadParam{"drones", "99999999999"}, BadParam{"limit", "0"},
                      BadParam{"limit", "1001"}, BadParam{"offset", "-1"},
                      BadParam{"offset", "1e3"}, BadParam{"since", "yesterday"},
                      BadParam{"since", "2026-13-45"}, BadParam{"sort", "id"},
                      BadParam{"varient", "AD"}, BadParam{"before", "0"},
                      BadParam{"before", "-5"}, BadParam{"before", "x"},
                      BadParam{"before", "9223372036854775808"},
                      BadParam{"after", "-1"}, BadParam{"after", "1.5"},
                      BadParam{"after_id", "3"}));

TEST_F(ApiTest, RepeatedParameterIs400) {
  ApiResponse r = Get("/api/missions", {{"k", "1"}, {"k", "2"}});
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.body["parameter"], "k");
}

TEST_F(ApiTest, MissionDetailHasTheFullRecordPlusMapData) {
  MissionRecord& stored = state_->missions[1];
  json config = json::parse(stored.config_json);
  config["tick_s"] = 0.5;
  config["scene"] = {{"size_x_m", 240},
                     {"size_y_m", 200},
                     {"objects",
                      {{{"id", "block-1"},
                        {"footprint_m", {{0, 0}, {10, 0}, {10, 5}}},
                        {"height_m", 12}}}},
                     {"obstacles", json::array()}};
  stored.config_json = config.dump();
  stored.captures[0].tick = 21;  // t = 10.5 s, between samples 10 and 11
  ApiResponse r = Get("/api/missions/2");
  ASSERT_EQ(r.status, 200) << r.body.dump().substr(0, 300);

  // Everything `missions show --json` has, unchanged.
  json full = storage::ToJson(stored, storage::JsonDetail::kFull);
  for (const auto& [key, value] : full.items()) {
    if (key == "captures") continue;
    EXPECT_EQ(r.body[key], value) << key;
  }
  // Among them the end, both resolutions and the safety figures.
  for (const char* key :
       {"status", "mean_delta_px_per_m", "planned_delta_px_per_m",
        "agents_done_at_s", "collisions", "collision_s",
        "separation_violations", "object_distance_violations"}) {
    EXPECT_TRUE(r.body.contains(key)) << key;
  }
  EXPECT_EQ(r.body["collisions"], 2);  // seed 2
  EXPECT_EQ(r.body["collision_s"], stored.collision_s);
  EXPECT_GT(stored.collision_s, 0);
  EXPECT_EQ(r.body["object_distance_violations"], 2);
  EXPECT_EQ(r.body["agents_done_at_s"], *stored.agents_done_at_s);
  EXPECT_EQ(r.body["scene"]["size_y_m"], 200);
  EXPECT_EQ(r.body["scene"]["objects"][0]["id"], "block-1");
  EXPECT_EQ(r.body["tick_s"], 0.5);

  // Team positions at t = 10.5 s: halfway between the samples at 10 and 11.
  const json& capture = r.body["captures"][0];
  EXPECT_EQ(capture["tick"], 21);
  ASSERT_EQ(capture["positions_at_capture"].size(),
            stored.captures[0].drone_ids.size());
  const json& p = capture["positions_at_capture"][0];
  const int drone = stored.captures[0].drone_ids[0];
  EXPECT_EQ(p["drone_id"], drone);
  const storage::TrajectorySample *a = nullptr, *b = nullptr;
  for (const auto& s : stored.trajectories) {
    if (s.drone_id == drone && s.t_s == 10) a = &s;
    if (s.drone_id == drone && s.t_s == 11) b = &s;
  }
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(p["x_m"].get<double>(), (a->x_m + b->x_m) / 2, 1e-9);
  EXPECT_NEAR(p["y_m"].get<double>(), (a->y_m + b->y_m) / 2, 1e-9);
}

TEST_F(ApiTest, MissionWithoutSceneHasNullSceneAndDefaultTick) {
  ApiResponse r = Get("/api/missions/1");
  ASSERT_EQ(r.status, 200);
  EXPECT_TRUE(r.body["scene"].is_null());
  EXPECT_EQ(r.body["tick_s"], 0.05);
}

TEST_F(ApiTest, BadMissionIdIs400AndUnknownIs404) {
  for (const char* id : {"abc", "0", "-3", "1.5", "12x"}) {
    ApiResponse r = Get(std::string("/api/missions/") + id);
    EXPECT_EQ(r.status, 400) << id;
    EXPECT_EQ(r.body["parameter"], "id") << id;
  }
  ApiResponse r = Get("/api/missions/999");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.body["code"], "NOT_FOUND");
  EXPECT_EQ(r.body["error"], "no mission 999");
  r = Get("/api/missions/1", {{"detail", "all"}});
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.body["parameter"], "detail");
}

TEST_F(ApiTest, StudiesAndSummary) {
  ApiResponse r = Get("/api/studies");
  ASSERT_EQ(r.status, 200);
  ASSERT_EQ(r.body["studies"].size(), 1u);
  EXPECT_EQ(r.body["studies"][0]["name"], "paper");
  EXPECT_EQ(r.body["studies"][0]["missions"], 3);
  EXPECT_EQ(r.body["studies"][0]["completed"], 2);

  r = Get("/api/studies/paper/summary");
  ASSERT_EQ(r.status, 200);
  const json& cell = r.body["cells"][0];
  EXPECT_EQ(cell["variant"], "SB");
  EXPECT_EQ(cell["k"], 2);
  EXPECT_EQ(cell["drones"], 4);
  EXPECT_EQ(cell["runs"], 3);
  EXPECT_EQ(cell["mission_time_s"]["mean"], 410.5);
  EXPECT_EQ(cell["mission_time_s"]["stddev"], 12.25);
  EXPECT_EQ(cell["mission_time_s"]["n"], 2);
  EXPECT_EQ(cell["completed"], 2);
  EXPECT_EQ(cell["time_limit"], 0);
  EXPECT_EQ(cell["incomplete_coverage"], 1);
  EXPECT_EQ(cell["failed"], 0);
  EXPECT_EQ(cell["interrupted"], 0);
  EXPECT_EQ(cell["missions_with_collision"], 1);
  EXPECT_EQ(cell["collisions"], 2);
  EXPECT_EQ(cell["collision_s"], 0.75);
  EXPECT_EQ(cell["separation_violations"], 3);
  EXPECT_EQ(cell["object_distance_violations"], 4);
  EXPECT_EQ(r.body["delta_by_variant"][0]["variant"], "SB");
  EXPECT_EQ(r.body["delta_by_variant"][0]["mean_delta_px_per_m"]["mean"], 300);

  r = Get("/api/studies/nope/summary");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.body["error"], "no study 'nope'");
  r = Get("/api/studies", {{"limit", "3"}});
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.body["parameter"], "limit");
}

TEST_F(ApiTest, UnknownPathIs404) {
  for (const char* path :
       {"/api/mission", "/api/studies/x", "/api/", "/api/studies//summary"}) {
    EXPECT_EQ(Get(path).status, 404) << path;
  }
}

TEST_F(ApiTest, DatabaseDownIs503ForEveryEndpointAndRecovers) {
  state_->down = true;
  for (const char* path : {"/api/missions", "/api/missions/1", "/api/studies",
                           "/api/studies/paper/summary"}) {
    ApiResponse r = Get(path);
    EXPECT_EQ(r.status, 503) << path;
    EXPECT_EQ(r.body["code"], "UNAVAILABLE") << path;
  }
  ApiResponse health = Get("/healthz");
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(health.body["database"], "down");
  // Parameters are still checked first.
  EXPECT_EQ(Get("/api/missions", {{"k", "x"}}).status, 400);

  state_->down = false;
  EXPECT_EQ(Get("/api/missions").status, 200);
  EXPECT_EQ(Get("/healthz").body["database"], "up");
}

TEST_F(ApiTest, CannotConnectIs503ThenConnectsOnTheNextRequest) {
  refuse_connections_ = true;
  ApiResponse r = Get("/api/missions");
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(r.body["error"], "connection refused");
  EXPECT_EQ(pool_.open_connections(), 0);
  refuse_connections_ = false;
  EXPECT_EQ(Get("/api/missions").status, 200);
  EXPECT_EQ(pool_.open_connections(), 1);
}

TEST(InterpolatePositionTest, LinearBetweenSamplesClampedAtEnds) {
  std::vector<storage::TrajectorySample> samples = {{1, 0, 0, 0, 10, 3.0},
                                                    {2, 0, 50, 50, 0, 0},
                                                    {1, 2, 4, -2, 20, -3.0},
                                                    {1, 4, 4, -2, 20, 0}};
  auto p = InterpolatePosition(samples, 1, 0.5);
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->x_m, 1);
  EXPECT_DOUBLE_EQ(p->y_m, -0.5);
  EXPECT_DOUBLE_EQ(p->z_m, 12.5);
  // Yaw from 3.0 to -3.0 rad goes the short way, through pi.
  EXPECT_GT(std::abs(p->yaw_rad), 3.0);
  p = InterpolatePosition(samples, 1, -1);
  EXPECT_DOUBLE_EQ(p->x_m, 0);
  p = InterpolatePosition(samples, 1, 100);
  EXPECT_DOUBLE_EQ(p->x_m, 4);
  p = InterpolatePosition(samples, 1, 2);
  EXPECT_DOUBLE_EQ(p->z_m, 20);
  EXPECT_FALSE(InterpolatePosition(samples, 3, 1));
}

TEST(HttpStatusForTest, MapsStoreErrors) {
  EXPECT_EQ(HttpStatusFor(absl::OkStatus()), 200);
  EXPECT_EQ(HttpStatusFor(absl::InvalidArgumentError("")), 400);
  EXPECT_EQ(HttpStatusFor(absl::NotFoundError("")), 404);
  EXPECT_EQ(HttpStatusFor(absl::UnavailableError("")), 503);
  EXPECT_EQ(HttpStatusFor(absl::FailedPreconditionError("")), 503);
  EXPECT_EQ(HttpStatusFor(absl::DataLossError("")), 500);
}

}  // namespace
}  // namespace simcov::dashboard
